"""Helpers the tests share: the in-process CLI runner, a folder's bytes, a process's liveness, a study call
captured, a parsed piece of HTML, ANDES's Kundur case,
a counting compute function and the entries of a cache folder, a value of a Lyapunov check's expression, writes that
break half-way."""

import os
from html.parser import HTMLParser

from smib_analysis import cli


def run_cli(argv, capsys):
    """``(exit code, stdout, stderr)`` of ``smib-analysis ARGV`` run in-process (a traceback would propagate here).

    ``SystemExit`` (argparse's usage errors, ``--help``) is turned into its code.
    """
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


class StopCommand(Exception):
    """Raised by :func:`capture_call`'s stand-in: the command stops where it would have computed."""


def capture_call(monkeypatch, module, name):
    """Replace ``module.name`` (a study function) by one that records its arguments and raises :class:`StopCommand`.

    Returns the dict the call fills: its keyword arguments and ``args``.
    """
    seen = {}

    def fake(*args, **kw):
        seen.update(kw, args=args)
        raise StopCommand
    monkeypatch.setattr(module, name, fake)
    return seen


class CountingCompute:
    """A compute function of the cache's tests: returns ``value`` and counts its calls (``calls``)."""

    def __init__(self, value):
        self.value, self.calls = value, 0

    def __call__(self):
        self.calls += 1
        return self.value


def cache_entries(root):
    """The cache entries (``*.bin``) below the cache folder ``root``, sorted."""
    return sorted(root.rglob("*.bin"))


#: a point of the region D (rad, rad/s, pu, pu) where the Lyapunov tests evaluate
X_TEST = (0.2, 0.3, 1.1, 0.05)


def value_at(expr, name, x=X_TEST):
    """Numeric value of ``expr`` at ``x`` (rad, rad/s, pu, pu), nominal parameters, the default gains of ``name``."""
    from smib_analysis import symbols as S
    from smib_analysis.codegen import compile_expressions
    from smib_analysis.controllers import get_controller
    from smib_analysis.parameters import PlantParameters

    c = get_controller(name)
    fn = compile_expressions(expr, [S.X, S.PARAM_ORDER, c.gain_symbols], "math")
    return fn(x, S.parameter_vector(PlantParameters()), c.gains.values())[0]


def break_writes_half_way(monkeypatch, error):
    """Every file opened by ``os.fdopen`` writes half of what it is given, then raises ``error()``."""
    real = os.fdopen

    def fdopen(fd, *a, **k):
        fh = real(fd, *a, **k)
        orig = fh.write

        def write(data):
            orig(data[: len(data) // 2])
            raise error()
        fh.write = write
        return fh
    monkeypatch.setattr(os, "fdopen", fdopen)


def tree_bytes(folder) -> dict:
    """``{relative path: bytes}`` of every file below ``folder``."""
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, folder)] = fh.read()
    return out


def alive(pid) -> bool:
    """Whether process ``pid`` exists and is not a zombie (Linux ``/proc``)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def andes_module():
    """ANDES with its logging quiet; the test is skipped when it is not installed (extra ``validate``)."""
    import pytest

    andes = pytest.importorskip("andes")
    andes.config_logger(stream_level=50)
    return andes


def andes_kundur(tol=None):
    """ANDES's Kundur two-area case (``kundur/kundur_full.xlsx``) after its power flow (tolerance ``tol``)."""
    andes = andes_module()
    ss = andes.load(andes.get_case("kundur/kundur_full.xlsx"), no_output=True, default_config=True)
    if tol is not None:
        ss.PFlow.config.tol = tol
    ss.PFlow.run()
    return ss


class MarkupTree(HTMLParser):
    """(tag, text) of every MathML token element, in document order; checks that tags balance."""

    TOKENS = ("mi", "mn", "mo", "mtext")

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.tokens, self.tags = [], [], []

    def handle_starttag(self, tag, attrs):
        self.stack.append(tag)
        self.tags.append(tag)

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, (self.stack, tag)
        self.stack.pop()

    def handle_data(self, data):
        if self.stack and self.stack[-1] in self.TOKENS and data.strip():
            self.tokens.append((self.stack[-1], data))


def parse_markup(markup):
    """The :class:`MarkupTree` of ``markup`` (HTML or MathML), its tags checked to balance."""
    t = MarkupTree()
    t.feed(markup)
    t.close()
    assert not t.stack
    return t
