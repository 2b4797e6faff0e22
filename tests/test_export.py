"""Exports: names the app makes, files created exclusively, PNGs that decode, the budget."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from PIL import Image

from samen_viz.app.export import (
    ExportBudget,
    ExportRefused,
    encode_png,
    export_path,
    png_size,
    write_bytes,
)


def test_names_are_made_here_under_the_folder(tmp_path) -> None:
    """Timestamped names of a known kind; a name in use is never reused; no user text."""
    p1 = export_path("results", "json", tmp_path)
    assert p1.parent == tmp_path and p1.name.startswith("results-") and p1.suffix == ".json"
    p1.write_text(json.dumps({"x": 1}))
    assert export_path("results", "json", tmp_path) != p1
    for kind, ext in (("../etc", "json"), ("results", "j/son"), ("a b", "png")):
        with pytest.raises(ValueError):
            export_path(kind, ext, tmp_path)


def test_write_never_follows_a_planted_symlink(tmp_path, monkeypatch) -> None:
    """If the chosen name turns out to exist (here: a symlink to a victim file), the next
    name is taken and the victim is untouched."""
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    names = iter([tmp_path / "race-1.html", tmp_path / "race-2.html"])
    (tmp_path / "race-1.html").symlink_to(victim)
    monkeypatch.setattr("samen_viz.app.export.export_path", lambda kind, ext, root: next(names))
    path = write_bytes("race", "html", b"<html></html>", tmp_path)
    assert path.name == "race-2.html" and victim.read_text() == "keep"
    assert not os.path.islink(path)


def test_png_round_trip(tmp_path) -> None:
    """The encoder's PNG decodes (Pillow) to the same pixels, RGB and RGBA."""
    rng = np.random.default_rng(0)
    for channels in (3, 4):
        img = rng.integers(0, 256, size=(7, 5, channels), dtype=np.uint8)
        data = encode_png(img)
        assert png_size(data) == (5, 7)
        (tmp_path / "x.png").write_bytes(data)
        np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "x.png")), img)


def test_budget_limits_rate_and_total(monkeypatch) -> None:
    """One export per interval and a total in bytes; both refusals say what the limit is."""
    clock = [100.0]
    monkeypatch.setattr("samen_viz.app.export.time.monotonic", lambda: clock[0])
    budget = ExportBudget(min_interval_s=2.0, max_total_bytes=1000)
    budget.charge(600)
    with pytest.raises(ExportRefused, match=r"one export every 2 s: try again in 2\.0 s"):
        budget.charge(10)
    clock[0] += 2.5
    with pytest.raises(ExportRefused, match="limit is 0 MB"):
        budget.charge(500)
    budget.charge(400)
    assert budget.written == 1000
