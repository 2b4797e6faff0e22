"""Files written into a user's folder: whole or not at all, never through a planted link."""

from __future__ import annotations

import os
import stat

import pytest

from samen_viz.files import replace_text, replace_with


def test_a_link_planted_under_a_temporary_name_is_not_written_through(tmp_path) -> None:
    """A fixed temporary name (`<name>.tmp`) planted as a symlink would send our bytes into
    another file; the temporary file is made exclusively instead."""
    victim = tmp_path / "victim.txt"
    victim.write_text("theirs")
    os.symlink(victim, tmp_path / "atlas.json.tmp")
    target = replace_text(tmp_path / "atlas.json", "ours")
    assert victim.read_text() == "theirs" and target.read_text() == "ours"
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "atlas.json",
        "atlas.json.tmp",
        "victim.txt",
    ]


def test_a_link_planted_under_the_name_itself_is_replaced_not_followed(tmp_path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("theirs")
    os.symlink(victim, tmp_path / "figure.png")
    replace_with(tmp_path / "figure.png", lambda fh: fh.write(b"ours"))
    assert victim.read_text() == "theirs"
    assert not (tmp_path / "figure.png").is_symlink()
    assert (tmp_path / "figure.png").read_bytes() == b"ours"


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path) -> None:
    target = replace_text(tmp_path / "table.csv", "old")

    def fail(fh) -> None:
        fh.write(b"half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        replace_with(target, fail)
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["table.csv"]


def test_the_file_gets_the_mode_a_plain_write_would(tmp_path) -> None:
    plain = tmp_path / "plain"
    plain.write_text("x")
    ours = replace_text(tmp_path / "ours", "x")
    assert stat.S_IMODE(ours.stat().st_mode) == stat.S_IMODE(plain.stat().st_mode)
