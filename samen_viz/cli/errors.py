"""How the command line fails: the flag table, ``error: …`` on stderr, and the exit status.

Bad input prints ``error: …`` and exits 2 (:data:`EXIT_USAGE`), never a traceback. The
library's messages name parameters, never flags: :data:`FLAGS` maps a library parameter's name
to its flag, for the flags and for the errors (:func:`error_text`).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable

from samen_viz.errors import SamenVizError

EXIT_USAGE = 2

FLAGS: dict[str, str] = {
    "kp": "--kp",
    "ki": "--ki",
    "kd": "--kd",
    "lam": "--smc-lambda",
    "k": "--smc-k",
    "phi": "--smc-phi",
    "wind": "--wind",
    "gust": "--gust",
    "mass_error": "--mass-error",
    "noise_std": "--noise",
    "seed": "--seed",
    "rate_hz": "--rate",
    "settle": "--settle",
    "start": "--start",
    "goal": "--goal",
    "via": "--via",
    "stop_at": "--stop-at",
    "eps": "--eps",
    "nodes": "--nodes",
    "grid": "--grid",
    "chunk": "--chunk",
    "workers": "--workers",
    "scheduler": "--scheduler",
    "resume": "--resume",
    "out": "--out",
    "atlas": "--atlas",
    "port": "--port",
    "width": "--width",
    "height": "--height",
}
"""Library parameter name → the flag that sets it: the one table of the command line's names.
A tracking setting (a Param of the dataclasses in ``scenario_file.TRACKING_PARTS``) has a flag
when its name is here; an error whose ``param`` is here is printed after its flag
(:func:`error_text`): the library's own messages name parameters, never flags."""


def error_text(exc: BaseException) -> str:
    """An error as the command line prints it after ``error:``: the library's message with the
    flag of the parameter it is about — in place of the parameter's name where the message
    starts with it (``--workers must be from 1 to 64, got 0``), else before it (``--kp: PID kp
    must be …``)."""
    name = getattr(exc, "param", None) or ""
    text, flag = str(exc), FLAGS.get(name)
    if flag is None:
        return text
    if text.startswith((f"{name} ", f"{name}:")):
        return flag + text[len(name) :]
    return f"{flag}: {text}"


def run_command(command: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    """Run a subcommand; returns its exit status, every failure printed as ``error: …``."""
    try:
        return int(command(args))
    except SamenVizError as exc:
        print(f"error: {error_text(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        # The reader (``| head``) went away: not an error of ours.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # the output could not be written (a full disk): not a bug
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # a bug, not bad input: still no traceback for the user
        print(
            f"error: internal failure ({type(exc).__name__}: {exc}); please report it",
            file=sys.stderr,
        )
        return 1
