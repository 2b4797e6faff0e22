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


def test_a_private_folder_is_ours_0700_and_removed_afterwards(tmp_path, monkeypatch) -> None:
    """Made under a random name in the temporary folder; gone with its contents after."""
    import tempfile

    from samen_viz.files import private_folder

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    with private_folder("samen-test-") as folder:
        st = os.lstat(folder)
        assert folder.parent == tmp_path and folder.name.startswith("samen-test-")
        assert st.st_uid == os.getuid() and stat.S_IMODE(st.st_mode) == 0o700
        (folder / "scratch").write_text("x")
    assert list(tmp_path.iterdir()) == []


def test_a_folder_open_to_others_or_a_link_is_not_private(tmp_path) -> None:
    """check_private names the folder and what is wrong with it."""
    from samen_viz.files import UnsafeFolderError, check_private

    open_folder = tmp_path / "open"
    open_folder.mkdir(mode=0o700)
    os.chmod(open_folder, 0o755)
    with pytest.raises(UnsafeFolderError, match="mode 0755; a private folder is 0700"):
        check_private(open_folder)
    link = tmp_path / "link"
    private = tmp_path / "private"
    private.mkdir(mode=0o700)
    os.symlink(private, link)
    with pytest.raises(UnsafeFolderError, match="not a folder"):
        check_private(link)
    check_private(private)
