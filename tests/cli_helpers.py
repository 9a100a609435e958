"""Calling the ``sphidem`` CLI in-process from tests."""

from sphidem.cli import main


def run_cli(args, capsys):
    """(exit code, stdout, stderr) of ``sphidem ARGS``; a normal return counts as 0."""
    try:
        main(args)
        code = 0
    except SystemExit as exc:
        code = exc.code if exc.code is not None else 0
    out = capsys.readouterr()
    return code, out.out, out.err
