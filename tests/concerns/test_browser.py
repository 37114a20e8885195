"""The HTML report in a real browser: headless Chromium opens ``index.html`` of a small report and looks at it.

Chromium is driven through the DevTools protocol over a pipe (``--remote-debugging-pipe``:
JSON messages separated by NUL bytes on file descriptors 3 and 4), so no driver and no
network port are needed.  Checks: the page renders (a screenshot that is not blank and shows
the verdict badges' colours; saved as ``data/screenshot.png`` of the report, the CI artefact),
every link and image resolves inside the report folder (no external address), no element or
text is wider than the viewport at a phone's and a desktop's width, the contents sidebar stays
on screen while the report scrolls, the equations are laid out as MathML, and the print
stylesheet hides the sidebar and keeps figures whole.

Without Chromium (``.ci/run`` installs Debian's ``chromium`` when it can) the browser tests are
skipped with the reason; the static link checks still run.
"""

from __future__ import annotations

import base64
import json
import os
import re
import select
import shutil
import subprocess
import tempfile
import time
from html.parser import HTMLParser

import numpy as np
import pytest

from smib_analysis.config import ReportConfig
from smib_analysis.report import build as B

pytestmark = pytest.mark.slow

_SMALL = ReportConfig(t_end=3.0, cases=("2",), controllers=("backstepping_like",),
                      paper_controllers=("backstepping_like",), compare_measurements=(), limits="off",
                      sweeps=False, studies_controllers=("open_loop", "backstepping_like"), studies_draws=2,
                      studies_grid=3, workers=2)
_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars",
          "--remote-debugging-pipe")
#: the background of a "holds"/"supported" badge (report/style.py: .b-ok) and of a "fails" one (.b-bad)
_OK_RGB, _BAD_RGB = (0xD9, 0xF2, 0xDF), (0xFA, 0xDB, 0xDD)


def _chromium():
    for name in (os.environ.get("SMIB_CHROMIUM"), "chromium", "chromium-browser", "google-chrome", "chrome"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


class Chromium:
    """A headless Chromium with one page, driven over the DevTools pipe."""

    def __init__(self, exe, timeout=60.0):
        self.timeout, self.id, self.buf, self.events = timeout, 0, b"", []
        self.profile = tempfile.mkdtemp(prefix="smib-chromium-")
        to_chrome, from_chrome = os.pipe(), os.pipe()

        def fds():   # the child reads commands on fd 3 and writes answers on fd 4
            a, b = os.dup(to_chrome[0]), os.dup(from_chrome[1])
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen([exe, *_FLAGS, f"--user-data-dir={self.profile}", "about:blank"],
                                     preexec_fn=fds, close_fds=False, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_chrome[0])
        os.close(from_chrome[1])
        self.w, self.r = to_chrome[1], from_chrome[0]
        try:
            page = next(t for t in self.call("Target.getTargets")["targetInfos"] if t["type"] == "page")
            self.session = self.call("Target.attachToTarget", targetId=page["targetId"], flatten=True)["sessionId"]
            self.page("Page.enable")
        except BaseException:
            self.close()
            raise

    def _message(self):
        deadline = time.monotonic() + self.timeout
        while b"\0" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.r], [], [], left)[0]:
                raise TimeoutError("Chromium did not answer")
            chunk = os.read(self.r, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the pipe")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, session=None, **params):
        self.id += 1
        msg = {"id": self.id, "method": method, "params": params, **({"sessionId": session} if session else {})}
        os.write(self.w, json.dumps(msg).encode() + b"\0")
        while True:
            m = self._message()
            if m.get("id") == self.id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def page(self, method, **params):
        return self.call(method, session=self.session, **params)

    def wait_event(self, name):
        while True:
            for k, m in enumerate(self.events):
                if m.get("method") == name:
                    del self.events[: k + 1]
                    return m
            self.events.append(self._message())

    def open(self, path, width, height=900):
        """Load a file at a viewport of ``width`` x ``height`` CSS pixels and wait for its load event."""
        self.page("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                  mobile=False)
        self.events.clear()
        self.page("Page.navigate", url="file://" + os.path.abspath(path))
        self.wait_event("Page.loadEventFired")

    def js(self, expression):
        r = self.page("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(r["exceptionDetails"])
        return r["result"].get("value")

    def screenshot(self, path):
        with open(path, "wb") as f:
            f.write(base64.b64decode(self.page("Page.captureScreenshot", format="png")["data"]))
        return path

    def close(self):
        try:
            self.call("Browser.close")
        except Exception:
            pass
        try:
            self.proc.wait(15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(5)
        for fd in (self.w, self.r):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """A small report (every section, the studies on a 3 x 3 grid) and the data files it wrote."""
    folder = B.build_report(_SMALL, tmp_path_factory.mktemp("browser") / "report", quiet=True).folder
    return folder, sorted(os.listdir(os.path.join(folder, "data")))


@pytest.fixture(scope="module")
def browser():
    exe = _chromium()
    if exe is None:
        pytest.skip("no Chromium on PATH (.ci/run installs Debian's chromium with apt-get where it can)")
    if os.name != "posix":
        pytest.skip("the DevTools pipe needs file descriptors 3 and 4 (POSIX)")
    b = Chromium(exe)
    yield b
    b.close()


# ------------------------------------------------------------------ static: links and images
class _Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for k in ("href", "src"):
            if a.get(k) is not None:
                self.refs.append((tag, k, a[k]))


def test_every_link_and_image_resolves_inside_the_folder(report):
    folder, data_files = report
    text = open(os.path.join(folder, "index.html"), encoding="utf-8").read()
    p = _Refs()
    p.feed(text)
    assert len(p.refs) > 50
    external = [r for r in p.refs if re.match(r"^([a-z][a-z0-9+.-]*:|//)", r[2], re.I)]
    assert not external, external[:5]
    assert "<script" not in text.lower() and "@import" not in text and "url(" not in text
    anchors = [r for _, _, r in p.refs if r.startswith("#")]
    assert anchors and not [a for a in anchors if a[1:] not in p.ids]
    files = [r for _, _, r in p.refs if not r.startswith("#")]
    assert not [f for f in files if not os.path.isfile(os.path.join(folder, f))]
    assert any(t == "img" for t, _, _ in p.refs)
    # every data file written is linked from the page (tables, traces, studies, claims, simulations)
    linked = {f for f in files if f.startswith("data/")}
    # (but data/timings.json, the one file that differs between builds: not committed, so never linked)
    assert sorted(set(f"data/{f}" for f in data_files) - linked - {B.TIMINGS}) == []


# ------------------------------------------------------------------ in the browser
def _colour_fraction(img, rgb, tol=6):
    return float(np.mean(np.all(np.abs(img[..., :3].astype(int) - np.array(rgb)) <= tol, axis=-1)))


def test_first_screen_renders_and_is_saved_as_the_ci_artefact(report, browser):
    from PIL import Image

    folder, _ = report
    browser.open(os.path.join(folder, "index.html"), 1280, 900)
    shot = browser.screenshot(os.path.join(folder, "data", "screenshot.png"))
    img = np.asarray(Image.open(shot).convert("RGB"))
    assert img.shape[:2] == (900, 1280)
    white = float(np.mean(np.all(img > 245, axis=-1)))
    assert 0.3 < white < 0.98                       # text on a white page, not blank
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50
    assert _colour_fraction(img, _OK_RGB) > 1e-4      # the verdict matrix's badges are on the first screen
    assert _colour_fraction(img, _BAD_RGB) > 1e-4
    print(f"screenshot: {shot}")


def test_images_load_and_equations_are_laid_out_as_mathml(report, browser):
    folder, _ = report
    browser.open(os.path.join(folder, "index.html"), 1280)
    imgs = browser.js("[...document.images].map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])")
    assert imgs and all(ok and w > 0 for _, ok, w in imgs), [i for i in imgs if not (i[1] and i[2])]
    maths = browser.js("[...document.querySelectorAll('#model math')].map(m => { const r = m.getBoundingClientRect();"
                       " return [r.width, r.height, getComputedStyle(m.querySelector('mfrac') || m).display]; })")
    assert len(maths) >= 5
    assert all(w > 20 and h > 10 for w, h, _ in maths)
    assert any(d == "math" or d == "block math" for _, _, d in maths)   # mfrac laid out by the MathML engine
    errata = browser.js("document.querySelectorAll('#table-errata math').length")
    assert errata > 50


_PROBE = r"""(() => {
  const W = document.documentElement.clientWidth;
  const clipped = el => { for (let a = el.parentElement; a && a !== document.body; a = a.parentElement)
      if (getComputedStyle(a).overflowX !== 'visible') return true; return false; };
  const name = el => el.tagName.toLowerCase() + (el.id ? '#' + el.id : '');
  const wide = [];
  for (const el of document.body.querySelectorAll('*')) {
    const r = el.getBoundingClientRect();
    if ((r.width || r.height) && (r.right > W + 1 || r.left < -1) && !clipped(el))
      wide.push(name(el) + ' ' + Math.round(r.left) + '..' + Math.round(r.right));
  }
  const tw = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let n = tw.nextNode(); n; n = tw.nextNode()) {
    if (!n.data.trim() || clipped(n)) continue;
    const rg = document.createRange(); rg.selectNodeContents(n); const r = rg.getBoundingClientRect();
    if (r.right > W + 1) wide.push('text in ' + name(n.parentElement) + ': ' + n.data.slice(0, 40));
  }
  return {W: W, scroll: document.documentElement.scrollWidth, wide: wide.slice(0, 10)};
})()"""


@pytest.mark.parametrize("width", [390, 1280])
def test_no_element_wider_than_the_viewport(report, browser, width):
    folder, _ = report
    browser.open(os.path.join(folder, "index.html"), width)
    got = browser.js(_PROBE)
    assert got["W"] == width
    assert got["wide"] == [] and got["scroll"] <= width, got


def test_contents_sidebar_stays_on_screen_while_scrolling(report, browser):
    folder, _ = report
    browser.open(os.path.join(folder, "index.html"), 1280, 800)
    got = browser.js("(async () => { const out = []; const H = document.documentElement.scrollHeight;"
                     " for (const f of [0, 0.5, 0.95]) { window.scrollTo(0, f * H);"
                     " await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));"
                     " const r = document.querySelector('nav.toc').getBoundingClientRect();"
                     " out.push([scrollY, r.top, r.bottom, innerHeight]); } return out; })()")
    assert got[-1][0] > 5000                           # the page did scroll far
    for y, top, bottom, h in got:
        assert -1 <= top < 50 and bottom > 200, (y, top, bottom)   # the contents are still on screen
    links = browser.js("document.querySelectorAll('nav.toc a[href^=\"#\"]').length")
    assert links == browser.js("document.querySelectorAll('main > section').length")


def test_print_hides_the_sidebar_and_keeps_figures_whole(report, browser):
    folder, _ = report
    browser.open(os.path.join(folder, "index.html"), 1280)
    browser.page("Emulation.setEmulatedMedia", media="print")
    try:
        got = browser.js("[getComputedStyle(document.querySelector('nav.toc')).display,"
                         " getComputedStyle(document.querySelector('figure')).breakInside,"
                         " getComputedStyle(document.querySelector('h2')).breakAfter]")
    finally:
        browser.page("Emulation.setEmulatedMedia", media="")
    assert got == ["none", "avoid", "avoid"]
    pdf = base64.b64decode(browser.page("Page.printToPDF", printBackground=True, preferCSSPageSize=True)["data"])
    assert pdf.startswith(b"%PDF") and len(re.findall(rb"/Type\s*/Page\b", pdf)) > 3
