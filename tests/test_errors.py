"""Library errors name parameters, never command-line flags; the command line adds its flag."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import samen_viz
from samen_viz.atlas.cluster import SchedulerError, check_address, connect
from samen_viz.cli import FLAGS, error_text, main
from samen_viz.errors import InvalidParameterError

PACKAGE = Path(samen_viz.__file__).parent
FLAG = re.compile(r"(^|[\s(])--[a-z]")


def _raised_texts(tree: ast.AST) -> list[tuple[int, str]]:
    """The string pieces of every ``raise`` statement's expression."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and node.exc is not None:
            for sub in ast.walk(node.exc):
                if isinstance(sub, ast.Constant) and isinstance(sub.value, str):
                    out.append((node.lineno, sub.value))
    return out


def test_no_library_error_names_a_flag() -> None:
    """No raise outside cli/ (and the app's bench and the browser launcher, which run
    programs) has a text with a --flag in it."""
    skip = {"app/bench_browser.py", "app/browser.py", "atlas/bench.py"}
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if rel in skip or rel.startswith("cli/"):
            continue
        for line, text in _raised_texts(ast.parse(path.read_text(encoding="utf-8"))):
            if FLAG.search(text):
                found.append(f"{rel}:{line}: {text!r}")
    assert not found, found


def test_the_scheduler_error_names_the_parameter() -> None:
    """A bad scheduler address: the message says "scheduler", the error's param too."""
    with pytest.raises(SchedulerError) as info:
        check_address("nonsense")
    assert info.value.param == "scheduler" and "--" not in str(info.value)
    assert str(info.value).startswith("scheduler 'nonsense'")


def test_workers_with_a_scheduler_is_refused_without_a_flag() -> None:
    """The library's message for both workers and a scheduler names no flag."""
    with pytest.raises(InvalidParameterError) as info:
        with connect("tcp://127.0.0.1:1", workers=2):
            pass
    assert info.value.param == "workers" and "--" not in str(info.value)


def test_the_command_line_prints_the_flag_before_the_message(tmp_path, capsys) -> None:
    """The same errors at the command line, exit 2: the flag in place of the parameter's
    name where the message starts with it, else before the message."""
    out = str(tmp_path / "a")
    assert main(["atlas", "--out", out, "--grid", "1", "1", "1", "--workers", "0"]) == 2
    assert "error: --workers must be from 1 to" in capsys.readouterr().err
    assert main(["atlas", "--out", out, "--grid", "1", "1", "1", "--scheduler", "x"]) == 2
    assert "error: --scheduler 'x' is not a scheduler address" in capsys.readouterr().err
    assert main(["track", "--kp", "-1"]) == 2
    assert "error: --kp: PID kp must be from 0 to 1e+07 N/m, got -1 N/m" in (
        capsys.readouterr().err
    )


def test_an_error_without_a_known_parameter_is_printed_as_it_is() -> None:
    """No param, or one the command line has no flag for: the message alone."""
    assert error_text(InvalidParameterError("x must be 1")) == "x must be 1"
    assert error_text(InvalidParameterError("y", param="no_such")) == "y"
    assert error_text(InvalidParameterError("z", param="nodes")) == f"{FLAGS['nodes']}: z"
    assert error_text(InvalidParameterError("nodes must be", param="nodes")) == "--nodes must be"
