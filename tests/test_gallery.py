"""``samen-viz pictures`` (``app.gallery``): the README's pictures, made by one command."""

from __future__ import annotations

import builtins
import io
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from samen_viz.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_names_the_command_that_makes_each_of_its_pictures() -> None:
    """Every picture README.md shows is one `samen-viz pictures --out assets` writes, and the
    README names that command."""
    from samen_viz.app.gallery import PICTURES

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    shown = re.findall(r"!\[[^\]]*\]\(assets/([^)]+)\)", readme)
    assert shown and set(shown) <= set(PICTURES), shown
    assert "samen-viz pictures --out assets" in readme


def test_pictures_without_playwright_is_a_clear_error(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path
) -> None:
    """No Playwright: `error: samen-viz pictures needs Playwright: pip install …`, exit 2,
    nothing written (and no app started)."""
    import samen_viz.app.gallery as gallery

    real_import = builtins.__import__

    def no_playwright(name, *args, **kwargs):
        if name == "playwright" or name.startswith("playwright."):
            raise ImportError("No module named 'playwright'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(gallery, "require_chromium", lambda: "/usr/bin/chromium")
    monkeypatch.setattr(builtins, "__import__", no_playwright)
    out = tmp_path / "pictures"
    assert main(["pictures", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "error: samen-viz pictures needs Playwright" in err
    assert 'pip install -e ".[bench]"' in err and "Traceback" not in err
    assert not out.exists()


def test_pictures_out_must_be_a_folder(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    """--out naming a file: exit 2 before anything starts."""
    out = tmp_path / "app.png"
    out.write_bytes(b"")
    assert main(["pictures", "--out", str(out)]) == 2
    assert "--out must name a folder" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.skipif(
    shutil.which("chromium") is None, reason="no chromium on the PATH (apt-get install -y chromium)"
)
def test_app_png_is_the_page_with_its_panels(tmp_path, capsys) -> None:
    """`samen-viz pictures` writes app.png: 1280 × 720, the whole page — the 3-D view drawn
    in its canvas and the panels' text beside it, outside the canvas."""
    pytest.importorskip("playwright.sync_api", reason="the playwright package is missing")
    from samen_viz.app.gallery import PAGE_SIZE, page_picture
    from samen_viz.app.picture import ink

    shot = page_picture(tmp_path / "assets" / "app.png")
    img = np.asarray(Image.open(io.BytesIO(shot.path.read_bytes())).convert("RGB"))
    assert shot.size == PAGE_SIZE == (1280, 720) and img.shape[:2] == (720, 1280)
    x, y, w, h = (round(v) for v in shot.canvas)
    assert 0 < w < 0.9 * PAGE_SIZE[0], shot.canvas  # the canvas leaves room for panels
    inside = np.zeros(img.shape[:2], bool)
    inside[max(y, 0) : y + h, max(x, 0) : x + w] = True
    drawn = ink(img)
    assert drawn[inside].mean() > 0.005  # the paths and the robot in the canvas
    assert drawn[~inside].mean() > 0.01  # the panels' text and charts beside it
