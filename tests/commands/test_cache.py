"""``smib-analysis cache`` and ``--no-cache``: info and clear on the command line, the flag before or after the
command, restored after an in-process call, passed to the workers.

Every test works in its own folder (fixture ``cache_folder`` of tests/conftest.py)."""

import json
import os

from smib_analysis import cache
from smib_analysis.cli import main


def test_cli_no_cache_flag_before_or_after_the_command(cache_folder, monkeypatch, capsys):
    for argv in (["--no-cache", "cache", "info", "--json"], ["cache", "--no-cache", "info", "--json"]):
        monkeypatch.delenv(cache.ENV_OFF, raising=False)
        cache.set_enabled(None)
        assert main(argv) == 0
        d = json.loads(capsys.readouterr().out)
        assert d["enabled"] is False and "turned off" in d["reason"]
        # set during the call (its spawned workers follow), restored after it (an in-process call leaks nothing)
        assert cache.ENV_OFF not in os.environ and cache.enabled()
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    cache.set_enabled(None)
    assert main(["cache", "info", "--json"]) == 0 and json.loads(capsys.readouterr().out)["enabled"] is True


def test_cli_cache_info_on_a_file_is_not_on(cache_folder, capsys):
    f = cache_folder
    f.write_text("mine")
    assert main(["cache", "info"]) == 0
    out = capsys.readouterr().out
    assert "(on)" not in out and "not a folder" in out
    assert main(["cache", "info", "--json"]) == 0 and json.loads(capsys.readouterr().out)["enabled"] is False
    assert f.read_text() == "mine"


def test_cli_cache_info_and_clear(cache_folder, capsys):
    cache.store("t", "k", "v")
    assert main(["cache", "info", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d == json.loads(json.dumps(cache.info().as_dict())) and d["namespaces"]["t"]["entries"] == 1
    assert main(["cache", "info"]) == 0 and str(cache_folder) in capsys.readouterr().out
    assert main(["cache"]) == 0 and "total: 1 entries" in capsys.readouterr().out  # info by default
    assert main(["cache", "clear"]) == 0 and "removed 1 entries" in capsys.readouterr().out
    assert main(["cache", "clear", "--namespace", "Bad/Name"]) == 2
    assert "namespace" in capsys.readouterr().err


def test_no_cache_of_one_in_process_cli_call_leaves_the_cache_as_it_was(monkeypatch):
    """``main([... '--no-cache'])`` called from Python turns the cache off for that call only: afterwards the
    process's cache is on again and SMIB_ANALYSIS_NO_CACHE is as before (it leaked into every later call)."""
    from smib_analysis import cache
    from smib_analysis.cli import main
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    cache.set_enabled(None)
    assert main(["list", "--no-cache", "--json", "/dev/null"]) == 0
    assert cache.ENV_OFF not in os.environ and cache.enabled()
    monkeypatch.setenv(cache.ENV_OFF, "0")
    assert main(["list", "--no-cache", "--json", "/dev/null"]) == 0
    assert os.environ[cache.ENV_OFF] == "0"


def test_no_cache_sets_the_environment_for_the_workers_during_the_call(monkeypatch):
    from smib_analysis import cache
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    with cache.turned_off():
        assert os.environ[cache.ENV_OFF] == "1" and not cache.enabled()
    assert cache.ENV_OFF not in os.environ


def test_cli_cache_prune_prints_what_it_removed(cache_folder, capsys):
    for k in range(3):
        cache.store("t", k, b"v" * 10_000, codec="bytes")
    sizes = sum(p.stat().st_size for p in cache_folder.rglob("*.bin"))
    assert main(["cache", "prune"]) == 0 and "removed 0 entries" in capsys.readouterr().out  # under 1000 MB
    assert main(["cache", "prune", "--max-mb", "0"]) == 0
    out = capsys.readouterr().out
    assert f"removed 3 entries ({sizes / 1e3:.1f} kB)" in out and "0 B left" in out
    assert list(cache_folder.rglob("*.bin")) == [] and (cache_folder / cache.MARKER).is_file()


def test_cli_cache_info_shows_the_cap_and_every_file_prune_counts(cache_folder, monkeypatch, capsys):
    """The cap is the documented 1000 MB, or $SMIB_ANALYSIS_CACHE_MAX_MB; files_bytes (what prune holds to the
    cap) and index_bytes are the byte sums of the entry files and of the index files, counted on disk here."""
    cache.store("t", "k", "v" * 5000)
    cache.store("u", "k", "w" * 300)
    assert main(["cache", "info", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["cap_bytes"] == 1000 * 10**6
    files = [p for p in cache_folder.rglob("*") if p.is_file()]
    assert d["files_bytes"] == sum(p.stat().st_size for p in files if p.suffix == ".bin") > 5300
    assert d["index_bytes"] == sum(p.stat().st_size for p in files if p.name == ".smib-index") > 0
    monkeypatch.setenv(cache.ENV_MAX, "2.5")
    assert main(["cache", "info"]) == 0 and "size cap: 2.5 MB" in capsys.readouterr().out
    monkeypatch.setenv(cache.ENV_MAX, "lots")
    assert main(["cache", "info"]) == 2 and cache.ENV_MAX in capsys.readouterr().err


def test_cli_a_bad_cache_cap_is_one_line_exit_2(cache_folder, monkeypatch, capsys):
    cache.store("t", "k", "v")
    for argv, env in ((["cache", "prune", "--max-mb", "-3"], None), (["cache", "prune", "--max-mb", "big"], None),
                      (["cache", "prune"], "1e12"), (["cache", "clear"], None)):
        if env is not None:
            monkeypatch.setenv(cache.ENV_MAX, env)
        code = main(argv)
        err = capsys.readouterr().err
        if argv[1] == "clear":  # clear ignores the cap
            assert code == 0
            continue
        assert code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert ("max_mb" if env is None else cache.ENV_MAX) in err


def test_cli_a_bad_cache_cap_stops_a_command_with_one_line(cache_folder, tmp_path):
    import subprocess
    import sys
    env = {**os.environ, cache.ENV_MAX: "lots", cache.ENV_DIR: str(cache_folder)}
    r = subprocess.run([sys.executable, "-m", "smib_analysis.cli", "simulate", "--case", "1", "--csv",
                        str(tmp_path / "out.csv")], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and cache.ENV_MAX in r.stderr, r.stderr
    assert not (tmp_path / "out.csv").exists() and list(cache_folder.rglob("*.bin")) == []
