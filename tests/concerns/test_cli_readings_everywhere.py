"""The readings options (``--tr-reading``, ``--measurement``, ``--limits``) exist on every command that runs a
closed loop and mean the same there: the same values, the same defaults, the same objects built."""

from __future__ import annotations

import json

import pytest

from tests.helpers import run_cli

#: the commands that build and run (or linearise) a closed loop of the SMIB
LOOP_COMMANDS = ("simulate", "linear", "cct", "sweep", "report")
READINGS = ("--tr-reading", "--measurement", "--limits")


def _options(command):
    from smib_analysis.cli import build_parser
    sub = build_parser().commands[command]
    return {o: a for a in sub._actions for o in a.option_strings}


@pytest.mark.parametrize("command", LOOP_COMMANDS)
def test_every_loop_command_has_the_readings_options_with_the_same_values(command):
    ref, got = _options("simulate"), _options(command)
    for opt in READINGS:
        assert opt in got, f"{command} has no {opt}"
        a, b = ref[opt], got[opt]
        assert (a.dest, tuple(a.choices), a.default, a.const, a.nargs) == \
            (b.dest, tuple(b.choices), b.default, b.const, b.nargs), (command, opt)


def test_linear_measurement_and_limits_build_the_loops_and_leave_the_linearisation(capsys):
    base = run_cli(["linear", "--controller", "lqr", "--json"], capsys)
    other = run_cli(["linear", "--controller", "lqr", "--json", "--measurement", "oracle", "--limits"], capsys)
    assert base[0] == other[0] == 0, (base[2], other[2])
    a, b = json.loads(base[1]), json.loads(other[1])
    assert a.keys() == b.keys() == {"open_loop", "lqr"}
    for name in a:
        for x, y in zip(a[name]["eigenvalues"], b[name]["eigenvalues"]):
            assert x == pytest.approx(y, rel=1e-9, abs=1e-9)
    code, text, err = run_cli(["linear", "--controller", "lqr", "--measurement", "nominal", "--limits"], capsys)
    assert code == 0, err
    assert text.splitlines()[0].startswith("Linearisation at x_e (T_r = 0.02 s, measurement nominal, actuator limits "
                                           "on (inactive at x_e))")


def test_linear_without_the_options_prints_what_it_printed(capsys):
    code, text, err = run_cli(["linear", "--controller", "lqr"], capsys)
    assert code == 0 and text.splitlines()[0] == ("Linearisation at x_e (T_r = 0.02 s, measurement measured), "
                                                  "physical states (delta, omega, E, B_L)")


@pytest.mark.parametrize("opt", [["--measurement", "oracle"], ["--limits"]])
def test_linear_two_area_refuses_the_smib_readings(opt, capsys):
    code, out, err = run_cli(["linear", "--system", "two-area", *opt], capsys)
    assert code == 2 and out == "" and err.startswith(f"smib-analysis: error: {opt[0]} = ") and err.count("\n") == 1
