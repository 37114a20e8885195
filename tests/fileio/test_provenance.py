"""Data safety, third round (issue 21): the package deletes or replaces only what it can prove it wrote.

Hostile folders, markers, look-alike temporaries, locks, study folders and command lines.  Every
check compares the user's bytes before and after (read here, independently of the package), and
that nothing was computed when the refusal must come first.
"""

import json
import os
import stat
import threading
import time

import pytest

from smib_analysis import fileio
from smib_analysis.errors import SmibInputError
from smib_analysis.fileio import provenance as P
from smib_analysis.report import build as B
from tests.helpers import run_cli, tree_bytes

SCENARIO = '[scenario]\nname = "x"\nt_end = 0.5\n[[event]]\nt = 0.2\nkind = "set_pm"\nfactor = 1.1\n'


def _listing(folder):
    return sorted(os.listdir(folder))


def _build(out, **kw):
    return B.build_report(None, out, quiet=True, **kw)


def _refused(fake_build, out, match, force=False):
    n = fake_build["computed"]
    with pytest.raises(SmibInputError, match=match) as info:
        _build(out, force=force)
    assert fake_build["computed"] == n  # refused before any computation
    return str(info.value)


# ------------------------------------------------------------------ the issue's examples (data loss)
def test_a_hand_made_marker_listing_a_user_file_proves_nothing(tmp_path, fake_build):
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "thesis.tex").write_text("years of work")
    (rep / ".smib-report").write_text(json.dumps({"format": "smib-analysis report", "version": "0.1.0",
                                                  "files": ["thesis.tex"]}))
    before = tree_bytes(rep)
    _refused(fake_build, rep, "older format")
    _refused(fake_build, rep, "thesis.tex", force=True)
    assert tree_bytes(rep) == before


def test_a_report_edited_afterwards_is_refused_naming_the_file(tmp_path, fake_build):
    _build(tmp_path / "rep")
    (tmp_path / "rep" / "index.html").write_text("<html>my annotated copy</html>")
    err = _refused(fake_build, tmp_path / "rep", "'index.html' .edited", force=True)
    assert "--force does not change this" in err
    assert (tmp_path / "rep" / "index.html").read_text() == "<html>my annotated copy</html>"


def test_a_user_lock_file_is_left_alone_and_the_build_refused(tmp_path, fake_build):
    (tmp_path / ".rep.lock").write_text("my notes")
    _refused(fake_build, tmp_path / "rep", "lock file")
    assert (tmp_path / ".rep.lock").read_text() == "my notes" and _listing(tmp_path) == [".rep.lock"]


def test_a_user_tmp_look_alike_is_left_alone_and_named_in_a_warning(tmp_path, fake_build, capsys):
    mine = tmp_path / ".rep.tmp-mine"
    mine.mkdir()
    (mine / "draft.txt").write_text("draft")
    _build(tmp_path / "rep")
    assert (mine / "draft.txt").read_text() == "draft"
    err = capsys.readouterr().err
    assert "warning" in err and ".rep.tmp-mine" in err and "left alone" in err


def test_a_user_old_look_alike_is_not_moved_onto_a_missing_report(tmp_path, fake_build):
    mine = tmp_path / ".rep.old-mine"
    mine.mkdir()
    (mine / "photo.jpg").write_bytes(b"jpg")
    _build(tmp_path / "rep")
    assert (mine / "photo.jpg").read_bytes() == b"jpg" and not (tmp_path / "rep" / "photo.jpg").exists()


def test_force_refuses_a_nested_user_file(tmp_path, fake_build):
    old = tmp_path / "rep"
    (old / "figures").mkdir(parents=True)
    (old / "index.html").write_text("old")
    (old / "figures" / "me.jpg").write_bytes(b"my face")
    _refused(fake_build, old, "figures/me.jpg", force=True)
    assert (old / "figures" / "me.jpg").read_bytes() == b"my face"


def test_cli_simulate_refuses_to_write_its_json_onto_its_scenario(tmp_path, capsys, monkeypatch):
    import smib_analysis.commands.simulate as S
    s = tmp_path / "s.toml"
    s.write_text(SCENARIO)
    monkeypatch.setattr(S, "_simulate", lambda *a: pytest.fail("simulated before the paths were judged"))
    code, out, err = run_cli(["simulate", "--scenario", str(s), "--json", str(s)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--json" in err and "--scenario" in err
    assert s.read_text() == SCENARIO


def test_cli_json_and_csv_onto_one_file_is_refused(tmp_path, capsys, monkeypatch):
    import smib_analysis.commands.simulate as S
    monkeypatch.setattr(S, "_simulate", lambda *a: pytest.fail("simulated before the paths were judged"))
    f = tmp_path / "out.txt"
    code, _, err = run_cli(["simulate", "--case", "1", "--json", str(f), "--csv", str(f)], capsys)
    assert code == 2 and "--csv" in err and "--json" in err and not f.exists()


# ------------------------------------------------------------------ hostile report folders
def test_a_user_file_three_levels_deep_is_refused(tmp_path, fake_build):
    _build(tmp_path / "rep")
    deep = tmp_path / "rep" / "data" / "sub" / "deeper"
    deep.mkdir(parents=True)
    (deep / "x.txt").write_text("mine")
    _refused(fake_build, tmp_path / "rep", "data/sub")
    assert (deep / "x.txt").read_text() == "mine"


@pytest.mark.parametrize("what", ["file", "folder"])
def test_a_symlink_inside_a_report_is_refused_and_its_target_untouched(tmp_path, fake_build, what):
    _build(tmp_path / "rep")
    (tmp_path / "photos").mkdir()
    (tmp_path / "photos" / "mine.txt").write_text("mine")
    link = tmp_path / "rep" / "figures" / "link.png"
    if what == "folder":  # a whole folder of the user's, linked in place of a report folder
        os.rename(tmp_path / "rep" / "figures", tmp_path / "figs")
        link = tmp_path / "rep" / "figures"
    link.symlink_to(tmp_path / ("photos/mine.txt" if what == "file" else "photos"))
    _refused(fake_build, tmp_path / "rep", "symlink")
    assert (tmp_path / "photos" / "mine.txt").read_text() == "mine" and link.is_symlink()


def _rewrite_marker(folder, edit):
    path = os.path.join(folder, ".smib-report")
    m = json.load(open(path))
    edit(m)
    with open(path, "w") as fh:
        json.dump(m, fh)


def test_a_marker_naming_a_file_outside_the_folder_is_invalid(tmp_path, fake_build):
    _build(tmp_path / "rep")
    victim = tmp_path / "victim.txt"
    victim.write_text("outside")
    size, digest = P.file_digest(str(victim))
    _rewrite_marker(tmp_path / "rep", lambda m: m["files"].update({"../victim.txt": {"bytes": size, "sha256": digest}}))
    (tmp_path / "rep" / "extra.txt").write_text("mine")
    _refused(fake_build, tmp_path / "rep", "not valid")
    assert victim.read_text() == "outside" and (tmp_path / "rep" / "extra.txt").read_text() == "mine"


def test_a_hard_link_to_a_user_file_inside_a_report_is_refused(tmp_path, fake_build):
    _build(tmp_path / "rep")
    mine = tmp_path / "measurements.csv"
    mine.write_text("1,2,3")
    os.unlink(tmp_path / "rep" / "data" / "trace.csv")
    os.link(mine, tmp_path / "rep" / "data" / "trace.csv")
    _refused(fake_build, tmp_path / "rep", "data/trace.csv")
    assert mine.read_text() == "1,2,3"


def test_a_hard_link_out_of_a_report_keeps_its_content_after_a_rebuild(tmp_path, fake_build):
    _build(tmp_path / "rep")
    keep = tmp_path / "keep.html"
    os.link(tmp_path / "rep" / "index.html", keep)
    before = keep.read_bytes()
    _build(tmp_path / "rep")  # replaced by renames: the other link is never written through
    assert keep.read_bytes() == before


def test_a_huge_marker_is_not_read_and_proves_nothing(tmp_path, fake_build):
    _build(tmp_path / "rep")
    with open(tmp_path / "rep" / ".smib-report", "w") as fh:
        fh.write('{"format": "smib-analysis report", "files": {}, "pad": "' + "x" * (P.MAX_RECORD_BYTES + 10) + '"}')
    t0 = time.perf_counter()
    _refused(fake_build, tmp_path / "rep", "not valid")
    assert time.perf_counter() - t0 < 5


@pytest.mark.parametrize("text", ['{"format": "smib-analysis report", "files": {', "[" * 100000, "\xff\xfe",
                                  '{"format": "smib-analysis report", "marker": 2, "build": "b", "files": '
                                  '{"index.html": {"bytes": -1, "sha256": "zz"}}}'])
def test_a_garbled_marker_proves_nothing(tmp_path, fake_build, text):
    _build(tmp_path / "rep")
    (tmp_path / "rep" / ".smib-report").write_text(text, encoding="latin-1")
    (tmp_path / "rep" / "mine.txt").write_text("mine")
    _refused(fake_build, tmp_path / "rep", "not valid")
    assert (tmp_path / "rep" / "mine.txt").read_text() == "mine"


def test_a_marker_that_is_a_folder_is_refused_even_with_force(tmp_path, fake_build):
    rep = tmp_path / "rep"
    (rep / ".smib-report").mkdir(parents=True)
    (rep / ".smib-report" / "inside.txt").write_text("mine")
    (rep / "index.html").write_text("old")
    _refused(fake_build, rep, ".smib-report", force=True)
    assert (rep / ".smib-report" / "inside.txt").read_text() == "mine"


def test_unicode_names_are_judged_and_named(tmp_path, fake_build):
    out = tmp_path / "rapport été 報告"
    _build(out)
    (out / "data" / "résumé ü 数据.txt").write_text("mine")
    err = _refused(fake_build, out, "résumé ü 数据.txt")
    assert "added" in err and (out / "data" / "résumé ü 数据.txt").read_text() == "mine"


def test_a_file_added_during_the_build_is_seen_before_anything_is_replaced(tmp_path, fake_build):
    _build(tmp_path / "rep")
    before = tree_bytes(tmp_path / "rep")
    fake_build["during"] = lambda: (tmp_path / "rep" / "data" / "new_notes.txt").write_text("written meanwhile")
    with pytest.raises(SmibInputError, match="new_notes.txt"):
        _build(tmp_path / "rep")
    assert tree_bytes(tmp_path / "rep") == {**before, "data/new_notes.txt": b"written meanwhile"}
    assert _listing(tmp_path) == ["rep"]  # the temporary folder and the lock are gone


def test_a_same_size_one_byte_edit_is_seen(tmp_path, fake_build):
    _build(tmp_path / "rep")
    p = tmp_path / "rep" / "data" / "trace.csv"
    b = bytearray(p.read_bytes())
    b[0] ^= 0x20
    p.write_bytes(bytes(b))
    _refused(fake_build, tmp_path / "rep", "edited")
    assert p.read_bytes() == bytes(b)


def test_an_empty_folder_added_by_a_user_is_refused(tmp_path, fake_build):
    _build(tmp_path / "rep")
    (tmp_path / "rep" / "my_drafts").mkdir()
    _refused(fake_build, tmp_path / "rep", "my_drafts")
    assert (tmp_path / "rep" / "my_drafts").is_dir()


def test_a_fifo_inside_a_report_is_refused_at_once(tmp_path, fake_build):
    _build(tmp_path / "rep")
    os.mkfifo(tmp_path / "rep" / "data" / "pipe.csv")
    result = {}
    t = threading.Thread(target=lambda: result.setdefault("err", _refused(fake_build, tmp_path / "rep", "FIFO")))
    t.start()
    t.join(10)
    assert not t.is_alive() and "FIFO" in result["err"]
    assert stat.S_ISFIFO(os.lstat(tmp_path / "rep" / "data" / "pipe.csv").st_mode)


def test_an_old_format_marker_with_a_nested_user_file_is_refused_even_with_force(tmp_path, fake_build):
    rep = tmp_path / "rep"
    (rep / "data" / "mine").mkdir(parents=True)
    (rep / "index.html").write_text("old")
    (rep / "data" / "mine" / "x.csv").write_text("1")
    (rep / ".smib-report").write_text(json.dumps({"format": "smib-analysis report", "version": "0.0.9",
                                                  "files": ["index.html", "data/mine/x.csv"]}))
    _refused(fake_build, rep, "data/mine", force=True)
    assert (rep / "data" / "mine" / "x.csv").read_text() == "1"


def test_force_never_drops_a_report_like_file_this_build_does_not_write(tmp_path, fake_build):
    old = tmp_path / "rep"
    (old / "data").mkdir(parents=True)
    (old / "index.html").write_text("old")
    (old / "data" / "my_table.csv").write_text("1,2")
    before = tree_bytes(old)
    with pytest.raises(SmibInputError, match="my_table.csv"):
        _build(old, force=True)  # judged again after the build: my_table.csv would be lost
    assert tree_bytes(old) == before and _listing(tmp_path) == ["rep"]


def test_an_old_format_report_of_report_files_is_adopted_with_force(tmp_path, fake_build):
    old = tmp_path / "rep"
    (old / "data").mkdir(parents=True)
    (old / "index.html").write_text("old")
    (old / "data" / "trace.csv").write_text("old trace")
    (old / ".smib-report").write_text(json.dumps({"format": "smib-analysis report", "version": "0.0.9",
                                                  "files": ["index.html", "data/trace.csv"]}))
    _refused(fake_build, old, "older format")
    _build(old, force=True)
    m = fileio.read_marker(old)
    assert (old / "index.html").read_text() == "<html>new</html>" and m["marker"] == 2
    assert m["files"]["index.html"]["sha256"] == P.file_digest(str(old / "index.html"))[1]


def test_a_tmp_look_alike_with_a_copied_marker_of_another_nonce_is_left_alone(tmp_path, fake_build):
    fake_tmp = tmp_path / ".rep.tmp-0123456789abcdef"
    fake_tmp.mkdir()
    (fake_tmp / fileio.TEMP_MARKER).write_text(P.own_marker("temporary folder", "b", "fedcba9876543210"))
    (fake_tmp / "work.txt").write_text("mine")
    _build(tmp_path / "rep")
    assert (fake_tmp / "work.txt").read_text() == "mine"


def test_a_set_aside_report_edited_since_is_neither_restored_nor_deleted(tmp_path, fake_build):
    _build(tmp_path / "rep")
    nonce = "00112233445566ab"
    (tmp_path / "rep" / fileio.ASIDE_MARKER).write_text(P.own_marker(
        "set-aside folder", "b", nonce, files=P.record(str(tmp_path / "rep"), skip=(fileio.ASIDE_MARKER,))))
    aside = tmp_path / f".rep.old-{nonce}"
    os.rename(tmp_path / "rep", aside)
    (aside / "index.html").write_text("edited while aside")
    _build(tmp_path / "rep")
    assert (aside / "index.html").read_text() == "edited while aside"
    assert (tmp_path / "rep" / "index.html").read_text() == "<html>new</html>"


def test_a_marker_copied_from_another_report_proves_nothing_here(tmp_path, fake_build):
    _build(tmp_path / "a")
    mine = tmp_path / "mine"
    (mine / "data").mkdir(parents=True)
    (mine / "data" / "trace.csv").write_text("my own trace")
    os.link(tmp_path / "a" / ".smib-report", mine / ".smib-report")
    _refused(fake_build, mine, "data/trace.csv")
    assert (mine / "data" / "trace.csv").read_text() == "my own trace"


def test_a_lock_that_is_a_symlink_is_refused_and_its_target_untouched(tmp_path, fake_build):
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / ".rep.lock").symlink_to(tmp_path / "notes.txt")
    with pytest.raises(SmibInputError):
        _build(tmp_path / "rep")
    assert (tmp_path / "notes.txt").read_text() == "mine" and (tmp_path / ".rep.lock").is_symlink()


# ------------------------------------------------------------------ inputs are never outputs
def test_cli_two_outputs_to_a_character_device_are_written_through(tmp_path, capsys, monkeypatch):
    import smib_analysis.commands.simulate as S
    monkeypatch.setattr(S, "_simulate", lambda *a: pytest.fail("reached the run: the paths were accepted"))
    with pytest.raises(pytest.fail.Exception, match="reached the run"):
        run_cli(["simulate", "--case", "1", "--json", os.devnull, "--csv", os.devnull], capsys)


def test_cli_plot_and_json_onto_one_file_is_refused(tmp_path, capsys):
    f = tmp_path / "fig.png"
    code, _, err = run_cli(["simulate", "--case", "1", "--plot", str(f), "--json", str(f)], capsys)
    assert code == 2 and "--json" in err and not f.exists()


@pytest.mark.parametrize("spelling", ["dots", "symlink"])
def test_cli_the_same_input_under_another_name_is_refused(tmp_path, capsys, spelling):
    (tmp_path / "sub").mkdir()
    s = tmp_path / "s.toml"
    s.write_text(SCENARIO)
    other = tmp_path / "sub" / ".." / "s.toml"
    if spelling == "symlink":
        other = tmp_path / "link.toml"
        other.symlink_to(s)
    code, _, err = run_cli(["simulate", "--scenario", str(s), "--csv", str(other)], capsys)
    assert code == 2 and "--scenario" in err and s.read_text() == SCENARIO


def test_cli_a_controller_file_is_never_an_output(tmp_path, capsys):
    law = tmp_path / "law.py"
    law.write_text("# my law\n")
    code, _, err = run_cli(["simulate", "--case", "1", "--controller", f"{law}:Law", "--json", str(law)], capsys)
    assert code == 2 and "--controller" in err and law.read_text() == "# my law\n"


def test_cli_an_output_file_inside_the_study_folder_is_refused(tmp_path, capsys):
    out = tmp_path / "s"
    out.mkdir()
    code, _, err = run_cli(["sweep", "--n", "2", "--controller", "open_loop", "--quiet", "--executor", "serial",
                            "--out", str(out), "--csv", str(out / "summary.json")], capsys)
    assert code == 2 and "--csv" in err and "--out" in err and _listing(out) == []


# ------------------------------------------------------------------ study folders
_SWEEP = ["sweep", "--n", "4", "--controller", "open_loop", "--quiet", "--executor", "serial", "--chunk-size", "2"]


def _copied_marker_folder(tmp_path, capsys):
    """A real study's marker (and manifest) copied beside a user's files."""
    assert run_cli(_SWEEP + ["--out", str(tmp_path / "real")], capsys)[0] == 0
    mine = tmp_path / "mine"
    mine.mkdir()
    for name in (".smib-study",):
        (mine / name).write_bytes((tmp_path / "real" / name).read_bytes())
    return mine


def test_resume_never_overwrites_a_user_summary_beside_a_copied_marker(tmp_path, capsys):
    mine = _copied_marker_folder(tmp_path, capsys)
    (mine / "summary.json").write_text('{"my": "results"}')
    code, _, err = run_cli(_SWEEP + ["--out", str(mine), "--resume"], capsys)
    assert code == 2 and "summary.json" in err
    assert (mine / "summary.json").read_text() == '{"my": "results"}' and _listing(mine) == [".smib-study",
                                                                                           "summary.json"]


@pytest.mark.parametrize("name", ["parts/part-000000.csv", "parts.jsonl", "manifest.json"])
def test_resume_never_touches_a_user_file_named_like_a_study_file(tmp_path, capsys, name):
    mine = _copied_marker_folder(tmp_path, capsys)
    (mine / name).parent.mkdir(exist_ok=True)
    (mine / name).write_text("my own data\n")
    code, _, err = run_cli(_SWEEP + ["--out", str(mine), "--resume"], capsys)
    assert code == 2 and name in err and (mine / name).read_text() == "my own data\n"


def test_a_resumed_sweep_recomputes_a_part_and_journal_line_swapped_in_from_another_seed(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    assert run_cli(_SWEEP + ["--seed", "1", "--out", str(a)], capsys)[0] == 0
    assert run_cli(_SWEEP + ["--seed", "2", "--out", str(b)], capsys)[0] == 0
    good = tree_bytes(a)
    part = "parts/part-000001.csv"
    (a / part).write_bytes((b / part).read_bytes())  # the part and its journal line, swapped together
    line = next(x for x in open(b / "parts.jsonl") if '"task": 1,' in x)
    with open(a / "parts.jsonl", "a") as fh:
        fh.write(line)
    assert (a / part).read_bytes() != good[part]
    assert run_cli(_SWEEP + ["--seed", "1", "--out", str(a), "--resume", "--json", "-"], capsys)[0] == 0
    assert (a / part).read_bytes() == good[part]  # recomputed with seed 1
    assert (a / "summary.json").read_bytes() == good["summary.json"]


def test_a_part_names_its_chunks_seed_sequence(tmp_path, capsys):
    import numpy as np
    assert run_cli(_SWEEP + ["--seed", "7", "--out", str(tmp_path / "s")], capsys)[0] == 0
    head = open(tmp_path / "s" / "parts" / "part-000001.csv").readline()
    ident = json.loads(head.split(" part ", 1)[1])
    first = np.random.SeedSequence(7, spawn_key=(2,))  # task 1: draws 2 and 3 of the first case
    assert ident["seed"] == {"entropy": int(first.entropy), "spawn_keys": [[2], [3]]} and ident["task"] == 1


# ------------------------------------------------------------------ Markdown and HTML injection
HOSTILE = ["<script>alert(1)</script>", "[x](javascript:alert(1))", "![i](javascript:alert(2))",
           "a | b || c", "`code` and ``more``", "<javascript:alert(3)>", "line\n# heading\n> quote"]


def _rendered(text):
    """report.md and index.html of a document carrying ``text`` everywhere a user's words can go."""
    from smib_analysis.report.document import Document, FigureRef
    from smib_analysis.report.escape import user
    from smib_analysis.report.tables import Table
    doc = Document(text)
    s = doc.section("s", text)
    s.p(f"{user(text)} (`{user(text)}`): {user(text)}; see `config.toml`.")  # as the user-controller section
    s.add(Table("t", text, ("quantity", text), [(text, text)], note=text, code_columns=(text,)))
    s.add(FigureRef("f", text, {"png": "f.png", "svg": "f.svg"}))
    return doc.to_markdown(), doc.to_html()


def _markdown_html(md):
    """report.md as a Markdown renderer would turn it into HTML (markdown-it-py, CommonMark + tables, raw HTML on)."""
    markdown_it = pytest.importorskip("markdown_it")
    md_it = markdown_it.MarkdownIt("commonmark", {"html": True}).enable("table")
    md_it.validateLink = lambda url: True  # judge the Markdown, not the renderer's own link filter
    return md_it.render(md)


def _tags(out):
    return {t: out.count(t) for t in ("<a ", "<img", "<code", "<script", "<h1", "<h2", "<blockquote", "<td", "<th")}


@pytest.mark.parametrize("text", HOSTILE)
def test_hostile_text_is_escaped_in_markdown_and_html(text):
    md, html = _rendered(text)
    plain_md, plain_html = _rendered("plain words")
    out = _markdown_html(md)
    assert _tags(out) == _tags(_markdown_html(plain_md))  # not one element more or less than for plain words
    assert _tags(html) == _tags(plain_html)
    assert "javascript:" not in "".join(a.split(">", 1)[0] for a in out.split("<a ")[1:])  # no link target
    assert "\x0e" not in md + html and "\x0f" not in md + html  # the marks of a user's words never reach a file


def test_pipes_in_a_table_cell_keep_the_columns():
    md, _ = _rendered("a | b || c")
    out = _markdown_html(md)
    row = out.split("<tbody>", 1)[1].split("</tr>", 1)[0]
    assert row.count("<td") == 2 and "a | b || c" in row


def test_a_users_words_read_as_written():
    import html as H
    text = "<b>x</b> [y](z) `q` a|b"
    md, html = _rendered(text)
    out = _markdown_html(md)
    assert H.escape(text, quote=False) in out and H.escape(text) in html


def test_report_marker_is_the_same_for_the_same_files(tmp_path):
    """The marker's build identifier is a hash of the file record: two folders with the same files get the
    same marker bytes (a rebuilt committed report leaves its marker unchanged); one changed byte changes it."""
    from smib_analysis.fileio.report_folder import MARKER, write_marker
    for name in ("a", "b", "c"):
        (tmp_path / name / "data").mkdir(parents=True)
        (tmp_path / name / "report.md").write_text("# report\n")
        (tmp_path / name / "data" / "x.csv").write_text("t,x\n0,1\n" if name != "c" else "t,x\n0,2\n")
    ids = [write_marker(tmp_path / n) for n in ("a", "b", "c")]
    marker = [(tmp_path / n / MARKER).read_bytes() for n in ("a", "b", "c")]
    assert ids[0] == ids[1] and marker[0] == marker[1]
    assert ids[2] != ids[0] and marker[2] != marker[0]
    assert json.loads(marker[0])["build"] == ids[0]


def test_the_volatile_timings_are_proven_by_their_sidecar_record(tmp_path):
    """data/timings.json is recorded with its SHA-256 in .smib-report-volatile, not in the marker: the marker
    is the same for different timings, an edited timings file is refused, and so is a tampered sidecar."""
    from smib_analysis.fileio.report_folder import MARKER, VOLATILE_MARKER, ReportFolder, write_marker
    markers = []
    for i, name in enumerate(("a", "b")):
        (tmp_path / name / "data").mkdir(parents=True)
        (tmp_path / name / "report.md").write_text("# report\n")
        (tmp_path / name / "data" / "timings.json").write_text(f'{{"wall": {i + 1.5}}}\n')
        write_marker(tmp_path / name, volatile=("data/timings.json",))
        markers.append((tmp_path / name / MARKER).read_bytes())
    assert markers[0] == markers[1]
    assert b"timings" not in markers[0]
    side = json.loads((tmp_path / "a" / VOLATILE_MARKER).read_text())
    assert list(side["files"]) == ["data/timings.json"]
    with ReportFolder(tmp_path / "a"):  # proven: accepted
        pass
    (tmp_path / "a" / "data" / "timings.json").write_text('{"wall": 99}\n')
    with pytest.raises(SmibInputError, match="timings.json"):
        with ReportFolder(tmp_path / "a"):
            pass
    side["build"] = "0.1.0+0000000000000000"
    (tmp_path / "b" / VOLATILE_MARKER).write_text(json.dumps(side))
    with pytest.raises(SmibInputError, match="smib-report-volatile"):
        with ReportFolder(tmp_path / "b"):
            pass
    assert (tmp_path / "b" / "data" / "timings.json").exists()
