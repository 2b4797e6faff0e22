"""The command line, ``samen-viz``: plan, track, report, atlas, serve, screenshot, bench, and
presets and scenario (what a case is made of), and pictures (the README's). Every command but
pictures takes ``--scenario FILE`` (a scenario file, :mod:`samen_viz.scenario_file`) and
``--preset NAME``; the flags given override the file's values.

Every value is checked — the whole :class:`~samen_viz.study.case.Case` is built — before a
planner is imported or anything is solved. Bad input prints ``error: …`` on stderr and exits
2, never a traceback. The flags of the tracking settings are derived from the dataclasses'
Params (``samen_viz.params``: their defaults, units, ranges and help); :data:`FLAGS` maps a
library parameter's name to its flag, for the flags and for the errors.

The modules: ``errors`` (the flag table, ``error: …`` and the exit status), ``flags`` (flags →
case), ``parser`` (the subcommands and their flags), and the commands: ``tables`` (plan,
track, bench, presets, scenario), ``report``, ``atlas``, ``app`` (serve, screenshot,
pictures); ``cables`` (the files of ``--cables``).
"""

from __future__ import annotations

from collections.abc import Sequence

from samen_viz.cli.errors import EXIT_USAGE, FLAGS, error_text, run_command
from samen_viz.cli.flags import TRACK_FLAGS, case_from_args
from samen_viz.cli.parser import build_parser
from samen_viz.cli.tables import WRAP, format_table1, format_table2

__all__ = [
    "EXIT_USAGE",
    "FLAGS",
    "TRACK_FLAGS",
    "WRAP",
    "build_parser",
    "case_from_args",
    "error_text",
    "format_table1",
    "format_table2",
    "main",
]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error already printed as `error: …`
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_USAGE
    return run_command(args.func, args)
