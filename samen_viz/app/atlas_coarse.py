"""The Atlas tab's coarse atlas: a grid to choose, a button, its progress, and the background
thread that computes it on a Dask cluster of one worker process (so the app keeps a core).

The atlas goes under ``exports/atlases/``, in a folder named by the app (its grid and the
time); the tab then shows it (:class:`~samen_viz.app.atlas_view.AtlasView`).
"""

from __future__ import annotations

import datetime as _dt
import logging
import threading
from collections.abc import Callable
from pathlib import Path

import viser

from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case

log = logging.getLogger(__name__)

COARSE_GRIDS: dict[str, tuple[int, int, int]] = {
    "4 × 4 × 3 (48 points)": (4, 4, 3),
    "6 × 6 × 4 (144 points)": (6, 6, 4),
    "8 × 8 × 5 (320 points)": (8, 8, 5),
}
"""The grids the tab offers to compute (about 0.7 s a point on one worker)."""

COARSE_CHUNK = 2
"""Points per task of a coarse atlas (the tab's progress moves every two points)."""


class CoarseAtlas:
    """The "Compute a coarse atlas" folder of the Atlas tab and its computing thread."""

    def __init__(
        self,
        gui: viser.GuiApi,
        root_of: Callable[[], Path],
        case_of: Callable[[], Case],
        notify: Callable[[viser.ClientHandle | None, str, str, str | None], None],
        on_done: Callable[[Path], None],
    ) -> None:
        """Build the folder (inside the Atlas tab, where it is called).

        Args:
            gui: the server's GUI.
            root_of: the folder atlases live in (the tab's ``exports/atlases/``).
            case_of: the app's current case (the settings of a coarse atlas).
            notify: shows a notification (client None: every browser).
            on_done: called with the new atlas's folder once it is computed (the tab shows
                it).
        """
        self._root_of = root_of
        self._case_of = case_of
        self._notify = notify
        self._on_done = on_done
        self._stop = threading.Event()
        self._computing: threading.Thread | None = None
        self.computed: Path | None = None
        """The folder of the last coarse atlas computed."""
        with gui.add_folder("Compute a coarse atlas", expand_by_default=False):
            self.grid = gui.add_dropdown(
                "grid", options=tuple(COARSE_GRIDS), initial_value=next(iter(COARSE_GRIDS))
            )
            self.compute = gui.add_button(
                "Compute", hint="with the Move and Tracking tabs' settings, in the background"
            )
            self.progress = gui.add_progress_bar(0.0, visible=False)
            self.progress_text = gui.add_markdown("")
        self.compute.on_click(self._on_compute)

    def _on_compute(self, event: viser.GuiEvent) -> None:
        shape = COARSE_GRIDS.get(self.grid.value)
        if shape is None:
            return
        if self._computing is not None and self._computing.is_alive():
            self._notify(event.client, "An atlas is being computed", "wait for it", "yellow")
            return
        case = self._case_of()
        stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
        out = self._root_of() / f"coarse-{'x'.join(map(str, shape))}-{stamp}"
        self._computing = threading.Thread(
            target=self._compute, args=(case, shape, out), name="samen-atlas", daemon=True
        )
        self._computing.start()

    def _compute(self, case: Case, shape: tuple[int, int, int], out: Path) -> None:
        from samen_viz.atlas.compute import AtlasStopped, run_atlas
        from samen_viz.atlas.spec import AtlasSpec

        self.progress.visible = True
        self.progress.value = 0.0
        self.progress_text.content = "Starting a worker…"

        def moved(done: int, total: int) -> None:
            self.progress.value = 100.0 * done / total
            self.progress_text.content = f"{done} of {total} points"

        try:
            spec = AtlasSpec.from_grid(case, shape, chunk=COARSE_CHUNK)
            run = run_atlas(
                spec,
                out,
                workers=1,
                progress=False,
                on_progress=moved,
                should_stop=self._stop.is_set,
            )
        except AtlasStopped:
            return
        except (SamenVizError, OSError) as exc:
            self.progress_text.content = f"Failed: {exc}"
            self._notify(None, "The atlas failed", str(exc), "red")
            return
        except Exception as exc:  # a bug: say so, keep serving
            log.exception("a coarse atlas failed")
            self.progress_text.content = f"Failed: {type(exc).__name__}: {exc}"
            return
        finally:
            self.progress.visible = False
        self.computed = out
        self.progress_text.content = (
            f"Done: {run.computed} points in {run.elapsed_s:.0f} s ({out.name})."
        )
        self._on_done(out)

    def stop(self) -> None:
        """Stop a coarse atlas being computed (its chunks written are kept)."""
        self._stop.set()
        if self._computing is not None:
            self._computing.join(timeout=30.0)


__all__ = ["COARSE_CHUNK", "COARSE_GRIDS", "CoarseAtlas"]
