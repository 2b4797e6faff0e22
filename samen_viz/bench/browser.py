"""What a person feels, measured in a real page: ``samen-viz bench --browser``.

The app runs as its own process (``samen-viz serve``), as a user starts it; headless Chromium
(Debian's, driven by Playwright — the ``bench`` extra) opens the page, and every figure is
taken in the page's own clock: from the key press or the typed value to the frame in which
Table 1 shows the new result (Table 1 read every 10 ms in the page; a change is stamped at
the next ``requestAnimationFrame``, i.e. the paint that shows it).

* ε: arrow keys on the ε slider, one step at a time, each timed alone;
* goal: the goal field given a value 1 cm away, one at a time;
* drag: the goal field given a new value every 40 ms for 2 s (viser offers no scripted
  gizmo drag): how many results the page shows per second, and how long after the last
  change the last one comes;
* launch: from starting the server process to Table 1 in the page, with the compiled
  artefacts cached (the user's private cache) and on a clean machine (an empty cache).
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from samen_viz.app.browser import CHROMIUM_FLAGS, BrowserError, require_chromium
from samen_viz.bench.suite import BenchOptions, Figures, Progress, Suite, spread

STEPS = 20
"""ε steps and goal changes timed, each."""

DRAG_S = 2.0
"""Length of the scripted drag [s]."""

DRAG_PERIOD_S = 0.04
"""Time between the drag's goal changes [s] (25 a second)."""

LAUNCHES = 3
"""Launches timed with a warm cache (one more, clean, on an empty cache)."""

_OBSERVER = """
() => {
  // Table 1 (the table whose header says "bead time") with its title, read every 10 ms;
  // each change is stamped with the next animation frame's time: the paint that shows it
  const read = () => {
    const t = [...document.querySelectorAll('table')].find(
      e => e.textContent.includes('bead time'));
    return t ? t.parentElement.textContent : null;
  };
  window.__samen = {changes: [], last: read()};
  setInterval(() => {
    const text = read();
    if (text !== null && text !== window.__samen.last) {
      window.__samen.last = text;
      requestAnimationFrame(() => window.__samen.changes.push(performance.now()));
    }
  }, 10);
  return window.__samen.last !== null;
}
"""


def _sync_api():
    try:
        from playwright import sync_api
    except ImportError as exc:
        raise BrowserError(
            'the browser benchmark needs Playwright: pip install -e ".[bench]" '
            "(it drives the system's Chromium; it downloads no browser)"
        ) from exc
    return sync_api


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def _server(
    cache: str | None, python: str | os.PathLike[str] = sys.executable, cwd: Path | None = None
) -> Iterator[tuple[str, float]]:
    """``samen-viz serve`` in its own process on a free port (``python`` in ``cwd``: another
    checkout's, for ``bench --against``); yields (url, start time)."""
    port = _free_port()
    env = dict(os.environ)
    if cache is not None:
        env["XDG_CACHE_HOME"] = cache
    t0 = time.perf_counter()
    proc = subprocess.Popen(  # an argument list: no shell
        [str(python), "-m", "samen_viz", "serve", "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
        cwd=cwd,
    )
    try:
        yield f"http://127.0.0.1:{port}/", t0
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


def launch_seconds(
    sides: list[tuple[str | os.PathLike[str], Path | None]], launches: int
) -> list[list[float]]:
    """Launch to Table 1 in the page, with the compiled artefacts cached, of each side
    (its Python and folder: the app that ``python -m samen_viz serve`` starts there),
    ``launches`` times each, the sides alternating; one browser drives them all. Each side
    is launched once untimed first (its private cache filled, as a user's second launch).

    Raises:
        BrowserError: without Chromium or Playwright, or when a page does not come up.
    """
    times: list[list[float]] = [[] for _ in sides]
    with _chromium() as browser:
        for k in range(launches + 1):
            for side, (python, cwd) in enumerate(sides):
                with _server(None, python, cwd) as (url, t0):
                    page, first = _open(browser, url, t0)
                    page.close()
                if k > 0:
                    times[side].append(first)
    return times


@contextlib.contextmanager
def _chromium() -> Iterator[Any]:
    """The system's Chromium, headed as the bench drives it (Playwright's own headless flag),
    closed at the end.

    Raises:
        BrowserError: without Chromium or Playwright.
    """
    sync_api = _sync_api()
    exe = require_chromium()
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path=exe, args=[f for f in CHROMIUM_FLAGS if not f.startswith("--headless")]
        )
        try:
            yield browser
        finally:
            browser.close()


def _open(browser, url: str, t0: float, timeout: float = 120.0):
    """A page on ``url`` once the server answers; returns (page, seconds from ``t0`` to
    Table 1 drawn in it)."""
    page = browser.new_page(viewport={"width": 2108, "height": 720})
    deadline = time.perf_counter() + timeout
    while True:
        try:
            page.goto(url, timeout=5_000)
            break
        except Exception as exc:  # not listening yet
            if time.perf_counter() > deadline:
                raise BrowserError(f"the app at {url} did not answer within {timeout:g} s") from exc
            time.sleep(0.05)
    page.locator("table", has_text="bead time").first.wait_for(timeout=1e3 * timeout)
    first = time.perf_counter() - t0
    if not page.evaluate(_OBSERVER):
        raise BrowserError("the page shows no Table 1 to time")
    return page, first


def _changes(page) -> list[float]:
    return list(page.evaluate("() => window.__samen.changes"))


def _wait_change(page, after: float, timeout: float = 30.0) -> float:
    """The page time of the first Table 1 change drawn after ``after`` [ms]."""
    page.wait_for_function(
        f"() => window.__samen.changes.some(t => t > {after})", timeout=1e3 * timeout
    )
    return min(t for t in _changes(page) if t > after)


def _quiet(page, ms: float = 400.0, timeout: float = 30.0) -> None:
    """Wait until Table 1 has not changed for ``ms``."""
    deadline = time.perf_counter() + timeout
    while time.perf_counter() < deadline:
        now = page.evaluate("() => performance.now()")
        changes = _changes(page)
        if not changes or now - changes[-1] > ms:
            return
        page.wait_for_timeout(ms / 4)


def bench_browser(
    steps: int = STEPS,
    launches: int = LAUNCHES,
    clean: bool = True,
    advance: Callable[[str], None] = lambda what: None,
) -> dict[str, Any]:
    """Every in-page figure of the module docstring (medians and 90th percentiles, ms or s).

    Raises:
        BrowserError: without Chromium or Playwright, or when the page does not come up.
    """
    out: dict[str, Any] = {}
    with _chromium() as browser:
        if clean:
            with tempfile.TemporaryDirectory(prefix="samen_viz_bench_") as tmp:
                with _server(tmp) as (url, t0):
                    page, first = _open(browser, url, t0)
                    page.close()
            out["first_result_clean_s"] = first
            advance("launch, clean cache")
        firsts = []
        for i in range(launches):
            with _server(None) as (url, t0):
                page, first = _open(browser, url, t0)
                firsts.append(first)
                advance(f"launch {i + 1}, cached")
                if i < launches - 1:
                    page.close()
                    continue
                out.update(spread("first_result_cached_s", firsts))
                out.update(_interact(page, steps, advance))
    return out


def _interact(page, steps: int, advance: Callable[[str], None]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    _quiet(page, 1000.0)
    # --- ε: one arrow key at a time (right, then back left: within the slider) -------------
    slider = page.locator('[role="slider"][aria-valuemax="0.5"]').first
    slider.focus()
    eps_ms = []
    for i in range(steps):
        t = page.evaluate("() => performance.now()")
        slider.press("ArrowRight" if (i // 5) % 2 == 0 else "ArrowLeft")
        eps_ms.append(_wait_change(page, t) - t)
        _quiet(page)
        advance("ε step")
    out.update(spread("browser_eps_ms", eps_ms))
    # --- the goal: a value 1 cm away, one at a time ------------------------------------------
    goal = page.locator("xpath=//*[text()='goal x, y, z [m]']/following::input[1]")
    base = (5.2, 5.8, -0.55)
    goal_ms = []
    for i in range(steps):
        x = base[0] + 0.01 * ((i % 2) + 1)
        t = page.evaluate("() => performance.now()")
        goal.fill(f"{x:.2f}, {base[1]}, {base[2]}")
        goal_ms.append(_wait_change(page, t) - t)
        _quiet(page)
        advance("goal")
    out.update(spread("browser_goal_ms", goal_ms))
    # --- a drag: a new goal every 40 ms for 2 s ------------------------------------------------
    _quiet(page, 1000.0)
    start = page.evaluate("() => performance.now()")
    k = 0
    while page.evaluate("() => performance.now()") - start < 1e3 * DRAG_S:
        k += 1
        x = base[0] + 0.005 * k
        goal.fill(f"{x:.3f}, {base[1]}, {base[2]}")
        page.wait_for_timeout(1e3 * DRAG_PERIOD_S)
    end = page.evaluate("() => performance.now()")
    _quiet(page, 1500.0, 60.0)
    drawn = [t for t in _changes(page) if t > start]
    during = [t for t in drawn if t <= end]
    out["browser_drag_changes"] = k
    out["browser_drag_updates_per_s"] = len(during) / ((end - start) / 1e3)
    out["browser_drag_last_after_end_ms"] = (max(drawn) - end) if drawn else float("nan")
    advance("drag")
    return out


def browser_steps(steps: int, launches: int, clean: bool) -> int:
    """How many times :func:`bench_browser` advances with these arguments."""
    return (1 if clean else 0) + launches + 2 * steps + 1


def _steps(o: BenchOptions) -> int:
    return browser_steps(o.browser_steps, o.launches, o.clean_launch) if o.browser else 0


def _run(o: BenchOptions, progress: Progress) -> Figures:
    return bench_browser(
        o.browser_steps,
        o.launches,
        o.clean_launch,
        advance=lambda what: progress.advance(f"page: {what}"),
    )


def _lines(r: dict[str, Any]) -> list[str]:
    clean = (
        f"; clean cache {r['first_result_clean_s']:.2f} s" if "first_result_clean_s" in r else ""
    )
    return [
        "the page in headless Chromium, input → Table 1 drawn (medians; p90; reported, bounded",
        "by software WebGL: issue 20's targets are the server's)",
        f"  ε slider step         {r['browser_eps_ms_median']:8.0f} ms; "
        f"p90 {r['browser_eps_ms_p90']:.0f} ms",
        f"  goal moved 1 cm       {r['browser_goal_ms_median']:8.0f} ms; "
        f"p90 {r['browser_goal_ms_p90']:.0f} ms",
        f"  drag, 2 s             {r['browser_drag_updates_per_s']:8.1f} results/s; the last "
        f"{r['browser_drag_last_after_end_ms']:.0f} ms after the drag's end",
        f"  launch → first result {r['first_result_cached_s_median']:8.2f} s    cached "
        f"(target ≤ 0.5 × the first release: bench --against --browser); "
        f"p90 {r['first_result_cached_s_p90']:.2f} s" + clean,
    ]


BROWSER = Suite("browser", _steps, _run, _lines, "browser_eps_ms_median")
"""The page in headless Chromium."""


__all__ = [
    "BROWSER",
    "DRAG_PERIOD_S",
    "DRAG_S",
    "LAUNCHES",
    "STEPS",
    "bench_browser",
    "browser_steps",
    "launch_seconds",
]
