"""The one in-process runner of the command line that the CLI tests share."""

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
