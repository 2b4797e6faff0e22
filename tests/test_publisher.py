"""The publishing room as a unit: the real panel and scene on a real viser server, one real
snapshot, and the rooms it drives (race, cameras) and the app's callbacks as recorders.

``Publisher`` is built without ``SamenApp``: its collaborators are arguments, so the race
and the camera room (tested in their own modules) are stood in for by recorders here.
"""

from __future__ import annotations

import dataclasses
import threading
import time

import numpy as np
import pytest

pytest.importorskip("viser")

from fakes import build_page, compute_snapshot, small_case, viser_server

from samen_viz.app.panel import tracked_words
from samen_viz.app.probe import Probe
from samen_viz.app.publisher import Published, Publisher, stage_words, status_words
from samen_viz.errors import SamenVizError
from samen_viz.outcome import Code

WAIT_S = 30.0
"""Longest wait for another thread (it only bounds a hang) [s]."""


@pytest.fixture(scope="module")
def snap():
    """One real snapshot of the paper preset on 10 nodes."""
    return compute_snapshot()


class RaceRecorder:
    """Stands in for the race room: records what the publisher asks of it."""

    def __init__(self) -> None:
        self.t = 0.0
        self.calls: list[str] = []
        self.marks: list[object] = []

    def hold(self) -> None:
        self.calls.append("hold")

    def release(self) -> None:
        self.calls.append("release")

    def on_marks(self, snap) -> None:
        self.calls.append("on_marks")
        self.marks.append(snap)


class CamerasRecorder:
    """Stands in for the camera room: records the moves it is asked to frame."""

    def __init__(self) -> None:
        self.moves: list[object] = []
        self.robots: list[object] = []

    def new_move(self, snap) -> None:
        self.moves.append(snap)

    def new_robot(self, snap) -> None:
        self.robots.append(snap)


@dataclasses.dataclass
class App:
    """What the app hands the publisher, recorded."""

    pending: bool = False
    dragging: bool = False
    started: float = dataclasses.field(default_factory=time.perf_counter)
    first: list = dataclasses.field(default_factory=list)
    remembered: list = dataclasses.field(default_factory=list)
    notified: list = dataclasses.field(default_factory=list)
    refused: list = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Rooms:
    """A publisher and what it publishes to."""

    publisher: Publisher
    page: object
    race: RaceRecorder
    cameras: CamerasRecorder
    published: Published
    probe: Probe
    app: App


@pytest.fixture
def rooms():
    """A publisher with the real panel and scene on a fresh server."""
    with viser_server() as server:
        page = build_page(server, small_case())
        race, cameras, published, probe, app = (
            RaceRecorder(),
            CamerasRecorder(),
            Published(),
            Probe(),
            App(),
        )
        publisher = Publisher(
            server,
            page.panel,
            page.scene,
            race,
            cameras,
            published,
            probe,
            pending=lambda: app.pending,
            started_from=lambda: app.started,
            on_first=app.first.append,
            remember=app.remembered.append,
            dragging=lambda: app.dragging,
            notify=lambda title, body, color=None: app.notified.append((title, body, color)),
            plan_refused=lambda refused, good, message: app.refused.append(
                (refused, good, message)
            ),
        )
        yield Rooms(publisher, page, race, cameras, published, probe, app)


def _path_ends(page, name: str) -> np.ndarray:
    pts = np.asarray(page.scene.paths[name].points)
    return np.stack([pts[0, 0], pts[-1, 1]])


def _with_eps(case, eps: float):
    return case.replace(scenario=case.scenario.replace(eps=eps))


# --- Published -------------------------------------------------------------------------------


def test_wait_until_gives_up_at_its_timeout() -> None:
    """A predicate that never holds: ``wait_until`` returns False, not before its timeout."""
    published = Published()
    begun = time.monotonic()
    assert not published.wait_until(lambda: False, 0.3)
    assert time.monotonic() - begun >= 0.3


def test_wait_until_returns_once_a_snapshot_is_set(snap) -> None:
    """A waiter for the first snapshot wakes with True once another thread sets it."""
    published = Published()
    waiting = threading.Event()

    def publish() -> None:
        assert waiting.wait(WAIT_S)
        published.set(snap)

    worker = threading.Thread(target=publish)
    worker.start()
    waiting.set()
    assert published.wait_until(lambda: published.snapshot is not None, WAIT_S)
    worker.join(WAIT_S)
    assert published.snapshot is snap


def test_set_says_whether_it_is_the_first(snap) -> None:
    """The first snapshot set is the first; later ones are not, and the latest is kept."""
    published = Published()
    later = dataclasses.replace(snap, generation=snap.generation + 1)
    assert published.snapshot is None
    assert published.set(snap) is True
    assert published.set(later) is False
    assert published.snapshot is later


def test_news_wakes_a_waiter_whose_predicate_now_holds() -> None:
    """A predicate made true by another thread, followed by ``news()``: the waiter returns
    True."""
    published = Published()
    flag = threading.Event()

    def tell() -> None:
        flag.set()
        published.news()

    threading.Thread(target=tell).start()
    assert published.wait_until(flag.is_set, WAIT_S)


# --- the words -------------------------------------------------------------------------------


def test_status_words_for_the_first_result(snap) -> None:
    """The first result says "Ready in … s" and names every stage with its time."""
    ms = {"classic": 12.4, "optimal": 301.6, "theorem2": 40.0, "track": 155.5}
    first = dataclasses.replace(snap, compute_ms=ms)
    assert status_words(first, 2345.0, first=True) == (
        "Ready in 2.3 s: classic paths 12 ms, optimal path 302 ms, Theorem 2 40 ms, "
        "6 runs tracked 156 ms."
    )


def test_status_words_after_a_change_name_only_what_was_recomputed(snap) -> None:
    """A gain change recomputes only the tracking: "Updated … ms after the change" names
    that stage alone."""
    gains = dataclasses.replace(snap, compute_ms={"track": 12.3})
    assert status_words(gains, 250.0) == "Updated 250 ms after the change: 6 runs tracked 12 ms."


def test_status_words_with_nothing_recomputed(snap) -> None:
    """A change that recomputed nothing says so."""
    same = dataclasses.replace(snap, compute_ms={})
    assert (
        status_words(same, 3.0) == "Updated 3 ms after the change: remembered, nothing recomputed."
    )


def test_status_words_leave_out_an_optimal_path_not_planned(snap) -> None:
    """Without an optimal path, its timing is not claimed."""
    paths = {n: p for n, p in snap.plan.paths.items() if n != "optimal"}
    plan = dataclasses.replace(snap.plan, paths=paths)
    classic = dataclasses.replace(snap, plan=plan, compute_ms={"classic": 9.0, "optimal": 1.0})
    words = status_words(classic, 10.0)
    assert words == "Updated 10 ms after the change: classic paths 9 ms."
    assert stage_words(plan, {"classic": 9.0, "optimal": 1.0}) == "classic paths 9 ms"


@pytest.mark.parametrize(
    ("ms", "words"),
    [
        ({"classic": 12.4, "optimal": 56.6}, "classic paths 12 ms, optimal path 57 ms"),
        ({"optimal": 5.0}, "optimal path 5 ms"),
        ({"theorem2": 5.0, "track": 9.0}, ""),
    ],
)
def test_stage_words_name_what_the_plan_stage_recomputed(snap, ms, words) -> None:
    """The plan stage names the classic and optimal stages that ran, and nothing else."""
    assert stage_words(snap.plan, ms) == words


# --- the plan stage --------------------------------------------------------------------------


def test_the_plan_stage_shows_table_1_first(rooms, snap) -> None:
    """A re-plan's Table 1 (its ε) and a "Planned" status go out at once; the paths wait
    for the whole snapshot when no newer change is waiting."""
    publisher, page, probe = rooms.publisher, rooms.page, rooms.probe
    case = _with_eps(snap.case, 0.2)
    publisher.plan(case, snap.plan, {"classic": 12.4, "optimal": 56.6})
    assert "ε = 0.2" in page.panel.table1.content
    assert page.panel.status.content == (
        "**Planned** (classic paths 12 ms, optimal path 57 ms); fitting Theorem 2 and tracking…"
    )
    assert page.panel.busy
    assert len(probe.plan_latencies_ms) == 1 and probe.plan_latencies_ms[0] >= 0.0
    assert not np.asarray(page.scene.paths["optimal"].points).any()  # not drawn yet


def test_the_plan_stage_draws_the_paths_when_a_newer_change_waits(rooms, snap) -> None:
    """With a newer change already waiting (its snapshot will not be finished), the plan
    stage draws the paths itself."""
    publisher, page, app = rooms.publisher, rooms.page, rooms.app
    app.pending = True
    publisher.plan(snap.case, snap.plan, {"optimal": 50.0})
    for name, traj in snap.trajectories.items():
        np.testing.assert_allclose(_path_ends(page, name), traj.p[[0, -1]], atol=1e-6)


def test_a_plan_stage_with_no_timings_shows_nothing_new(rooms, snap) -> None:
    """A change that did not re-plan (gains, disturbances) keeps the plan on show: nothing
    at the plan stage. A remembered plan (no timings, the engine had it) that is not the one
    on show goes out as a new one does."""
    import time

    publisher, page, probe = rooms.publisher, rooms.page, rooms.probe
    publisher.snapshot(snap.case, snap, time.perf_counter())
    before = (page.panel.table1.content, page.panel.status.content)
    publisher.plan(_with_eps(snap.case, 0.3), snap.plan, {})
    assert (page.panel.table1.content, page.panel.status.content) == before
    assert probe.plan_latencies_ms == []
    remembered = dataclasses.replace(snap.plan, scenario=_with_eps(snap.case, 0.3).scenario)
    publisher.plan(_with_eps(snap.case, 0.3), remembered, {})
    assert "ε = 0.3" in page.panel.table1.content and "remembered" in page.panel.status.content
    assert len(probe.plan_latencies_ms) == 1


# --- the whole snapshot ----------------------------------------------------------------------


def test_the_first_snapshot_is_published_everywhere(rooms, snap) -> None:
    """The first snapshot: tables and paths shown, the race on its marks, the move framed,
    the snapshot published, the app told it is the first, "Ready in" in the status."""
    rooms.publisher.snapshot(snap.case, snap, time.perf_counter())
    assert rooms.published.snapshot is snap
    assert rooms.app.first == [snap.case]
    assert rooms.race.marks == [snap] and rooms.cameras.moves == [snap]
    assert (
        "Table 2" in rooms.page.panel.table2.content
        and "Theorem 2" in rooms.page.panel.theorem2.content
    )
    for name, traj in snap.trajectories.items():
        np.testing.assert_allclose(_path_ends(rooms.page, name), traj.p[[0, -1]], atol=1e-6)
    np.testing.assert_allclose(
        rooms.page.scene.markers["goal"].position, snap.case.scenario.goal_world, atol=1e-6
    )
    assert rooms.page.panel.status.content.startswith("Ready in ")
    assert not rooms.page.panel.busy
    assert len(rooms.probe.latencies_ms) == 1 and rooms.app.notified == []


def test_a_later_snapshot_of_the_same_move_is_not_reframed(rooms, snap) -> None:
    """A second snapshot with the same start and goal: not the first, the move not framed
    again, "Updated" in the status."""
    rooms.publisher.snapshot(snap.case, snap, time.perf_counter())
    later = dataclasses.replace(snap, generation=snap.generation + 1, compute_ms={"track": 5.0})
    rooms.publisher.snapshot(later.case, later, time.perf_counter())
    assert rooms.published.snapshot is later and rooms.app.first == [snap.case]
    assert rooms.cameras.moves == [snap] and rooms.race.marks == [snap, later]
    assert rooms.page.panel.status.content.startswith("Updated ")


def test_a_gizmo_being_dragged_is_not_moved_under_the_mouse(rooms, snap) -> None:
    """While a gizmo is dragged, publishing moves the markers to the case's points but
    leaves the gizmos where the hand has them, and the view where it is (a reframed view
    would slide the gizmo away from the mouse); the move planned after the drag is framed."""
    publisher, page, app = rooms.publisher, rooms.page, rooms.app
    held = (1.0, 2.0, -0.5)
    page.scene.gizmos["goal"].position = held
    app.dragging = True
    publisher.snapshot(snap.case, snap, time.perf_counter())
    np.testing.assert_allclose(page.scene.gizmos["goal"].position, held)
    np.testing.assert_allclose(
        page.scene.markers["goal"].position, snap.case.scenario.goal_world, atol=1e-6
    )
    assert rooms.cameras.moves == []
    app.dragging = False
    after = dataclasses.replace(
        snap,
        case=dataclasses.replace(
            snap.case,
            scenario=dataclasses.replace(snap.case.scenario, goal=(5.21, 5.8, -0.55)),
        ),
        generation=snap.generation + 1,
    )
    publisher.snapshot(after.case, after, time.perf_counter())
    assert rooms.cameras.moves == [after]


def test_a_path_that_cannot_be_planned_is_said(rooms, snap) -> None:
    """A snapshot with a path not planned: the others are shown, and every browser is told
    which path is missing and why, in yellow."""
    publisher, page, published, app = rooms.publisher, rooms.page, rooms.published, rooms.app
    missing = dataclasses.replace(
        snap.plan.paths["linear"],
        code=Code.NO_TIMING,
        reason="no timing keeps the tensions within bounds",
        trajectory=None,
    )
    plan = dataclasses.replace(snap.plan, paths={**snap.plan.paths, "linear": missing})
    partial = dataclasses.replace(snap, plan=plan)
    publisher.snapshot(partial.case, partial, time.perf_counter())
    assert app.notified == [
        (
            "Not every path can be planned",
            "linear: no timing keeps the tensions within bounds",
            "yellow",
        )
    ]
    assert published.snapshot is partial and not page.scene.paths["linear"].visible


def test_the_tracked_run_follows_the_chosen_path_and_magnification(rooms, snap) -> None:
    """Choosing the straight line and an error × 1 draws that run's own positions, and the
    legend says what the line is."""
    publisher, page = rooms.publisher, rooms.page
    publisher.snapshot(snap.case, snap, time.perf_counter())
    page.panel.path.value = "linear"
    page.panel.error_gain.value = "1"
    run = snap.run("linear", "pid")
    pts = np.asarray(page.scene.tracked.points)
    np.testing.assert_allclose(pts[0, 0], run.p[0], atol=1e-6)
    np.testing.assert_allclose(pts[-1, 1], run.p[-1], atol=1e-6)
    assert tracked_words(page.panel) == "straight line as tracked by PID, error × 1"
    assert "straight line as tracked by PID, error × 1" in page.panel.legend.content


def test_the_cables_colour_scale_spans_the_followed_run(rooms, snap) -> None:
    """The legend's ticks are the followed run's least, middle and greatest tension, the
    robot's limits are named apart in words, and the scene colours the cables on that run's
    range: its least tension the map's first colour, its greatest the last."""
    from samen_viz.app.scene import LIMIT_COLOR, SLACK_COLOR
    from samen_viz.present.tension_scale import tension_scale

    publisher, page = rooms.publisher, rooms.page
    publisher.snapshot(snap.case, snap, time.perf_counter())
    page.panel.path.value = "optimal"
    run = snap.run("optimal", "pid")
    robot = snap.case.scenario.robot
    scale = page.scene.tensions
    assert (scale.lo, scale.hi) == (run.tensions.min(), run.tensions.max())
    assert scale == tension_scale(run.tensions, robot.tension_min, robot.tension_max)
    legend = page.panel.legend.content
    for tick in (run.tensions.min(), 0.5 * (run.tensions.min() + run.tensions.max())):
        assert f"<span>{scale.text(tick)}</span>" in legend
    assert f"<span>{scale.text(run.tensions.max())}</span>" in legend
    assert f"T_min = {robot.tension_min:g} N" in legend
    assert f"T_max = {robot.tension_max:g} N" in legend
    k = int(np.argmin(run.tensions.min(axis=1)))  # the sample holding the least tension
    j = int(np.argmax(run.tensions.max(axis=1)))
    page.scene.set_robot(run.p[k], run.tensions[k])
    colors = np.asarray(page.scene.cables.colors)[:, 0]
    assert (colors == SLACK_COLOR.astype(np.uint8)).all(axis=1).any()
    page.scene.set_robot(run.p[j], run.tensions[j])
    colors = np.asarray(page.scene.cables.colors)[:, 0]
    assert (colors == LIMIT_COLOR.astype(np.uint8)).all(axis=1).any()


# --- refusals and work -----------------------------------------------------------------------


def test_a_refusal_keeps_the_last_good_snapshot(rooms, snap) -> None:
    """A refused change: the last good snapshot stays published, its Table 1 comes back, the
    field desk is handed (refused, good, message), the app remembers and notifies the
    message, and the race runs again."""
    rooms.publisher.snapshot(snap.case, snap, time.perf_counter())
    bad = _with_eps(snap.case, 0.2)
    rooms.page.panel.show_plan(bad, snap.plan)  # the plan stage had shown the refused case's ε
    rooms.publisher.refuse(bad, SamenVizError("the solver failed"))
    assert rooms.published.snapshot is snap
    assert rooms.app.refused == [(bad, snap.case, "the solver failed")]
    assert rooms.app.remembered == ["the solver failed"]
    assert rooms.app.notified == [("Cannot plan this", "the solver failed", "red")]
    assert "ε = 0.05" in rooms.page.panel.table1.content
    assert rooms.page.panel.status.content == (
        "refused: the solver failed — the last good result stays on screen"
    )
    assert rooms.race.calls[-1] == "release"


def test_an_internal_error_is_named_as_one(rooms, snap) -> None:
    """A refusal by an exception that is not the library's own is called an internal error,
    with its repr."""
    publisher, app = rooms.publisher, rooms.app
    publisher.snapshot(snap.case, snap, time.perf_counter())
    publisher.refuse(snap.case, ValueError("boom"))
    assert app.notified[-1] == ("Cannot plan this", "internal error: ValueError('boom')", "red")
    assert app.refused[-1][2] == "internal error: ValueError('boom')"


def test_a_refusal_before_any_result_says_nothing_is_planned(rooms, snap) -> None:
    """Refused before anything was planned: no good case to go back to, the status says so."""
    publisher, page, published, app = rooms.publisher, rooms.page, rooms.published, rooms.app
    publisher.refuse(snap.case, SamenVizError("goal out of reach"))
    assert published.snapshot is None and app.refused == []
    assert app.notified == [("Cannot plan this", "goal out of reach", "red")]
    assert page.panel.status.content == "refused: goal out of reach — nothing planned yet"


def test_a_refusal_wakes_the_waiters(rooms, snap) -> None:
    """A waiter on the app's news (a refusal remembered) wakes when the refusal is made."""
    publisher, published, app = rooms.publisher, rooms.published, rooms.app
    worker = threading.Thread(target=publisher.refuse, args=(snap.case, SamenVizError("no")))
    worker.start()
    assert published.wait_until(lambda: app.remembered == ["no"], WAIT_S)
    worker.join(WAIT_S)


def test_busy_holds_the_race_and_says_what_is_computed(rooms, snap) -> None:
    """Work starting holds the race; the status says the first plan builds the planner, and
    later ones are planning and simulating; the queue emptying changes nothing."""
    publisher, page, race = rooms.publisher, rooms.page, rooms.race
    publisher.busy(True)
    assert race.calls == ["hold"] and page.panel.busy
    assert page.panel.status.content.startswith("**Planning…** the first time")
    publisher.snapshot(snap.case, snap, time.perf_counter())
    publisher.busy(True)
    assert race.calls[-1] == "hold"
    assert page.panel.status.content == "**Planning and simulating…**"
    calls = list(race.calls)
    publisher.busy(False)
    assert race.calls == calls and page.panel.status.content == "**Planning and simulating…**"


def _shifted_plan(plan, dz: float):
    """``plan`` with every path's trajectory moved ``dz`` in z (another move's paths)."""
    paths = {
        name: dataclasses.replace(
            p,
            trajectory=dataclasses.replace(
                p.trajectory, p=p.trajectory.p + np.array([0.0, 0.0, dz])
            ),
        )
        for name, p in plan.paths.items()
    }
    return dataclasses.replace(plan, paths=paths)


def test_a_refusal_after_a_superseded_plan_stage_puts_the_good_paths_back(rooms, snap) -> None:
    """Change B's plan stage draws its paths (a newer change C waits, so B is never
    finished); C is refused: the scene shows the last good snapshot's paths again, as its
    tables and race do."""
    publisher, page, app = rooms.publisher, rooms.page, rooms.app
    publisher.snapshot(snap.case, snap, time.perf_counter())
    app.pending = True  # C waits: B's plan stage draws B's paths, then B is superseded
    publisher.plan(_with_eps(snap.case, 0.2), _shifted_plan(snap.plan, -0.05), {"optimal": 9.0})
    shown = _path_ends(page, "optimal")
    assert not np.allclose(shown, snap.trajectories["optimal"].p[[0, -1]])  # B's, drawn
    app.pending = False
    publisher.refuse(_with_eps(snap.case, 0.3), SamenVizError("the solver failed"))
    assert "ε = 0.05" in page.panel.table1.content  # the good Table 1 is back
    for name, traj in snap.trajectories.items():
        np.testing.assert_allclose(_path_ends(page, name), traj.p[[0, -1]], atol=1e-6)


# --- another robot ---------------------------------------------------------------------------


def _on_robot(snap, **changes):
    """``snap`` as if computed for the same move on a robot with ``changes``."""
    from samen_viz.config import RobotParams

    robot = dataclasses.replace(RobotParams(), **changes)
    case = snap.case.replace(scenario=snap.case.scenario.replace(robot=robot))
    return dataclasses.replace(snap, case=case, generation=snap.generation + 1)


def test_another_robots_plan_stage_keeps_the_old_robots_table(rooms, snap) -> None:
    """The plan of another robot is not shown beside the old robot's frame: Table 1 stays,
    the status says "Switching to …"."""
    publisher, page = rooms.publisher, rooms.page
    publisher.snapshot(snap.case, snap, time.perf_counter())
    other = _on_robot(snap, mass=3.0)
    publisher.announce_switch(other.case)
    assert "Switching to the paper robot (10 × 12 × 3 m, 3 kg)" in page.panel.status.content
    publisher.busy(True)
    assert "Switching to" in page.panel.status.content
    table = page.panel.table1.content
    publisher.plan(other.case, other.plan, {"optimal": 50.0})
    assert page.panel.table1.content == table and "Switching to" in page.panel.status.content
    assert page.scene.robot == snap.case.scenario.robot


def test_another_robots_snapshot_draws_its_frame_with_its_tables(rooms, snap) -> None:
    """Its first snapshot swaps the scene's robot and shows its tables; a robot of the same
    frame is not reframed, one of another floor is reframed in every browser."""
    publisher, page = rooms.publisher, rooms.page
    publisher.snapshot(snap.case, snap, time.perf_counter())
    heavier = _on_robot(snap, mass=3.0)
    publisher.snapshot(heavier.case, heavier, time.perf_counter())
    assert page.scene.robot == heavier.case.scenario.robot
    assert rooms.cameras.robots == [] and rooms.cameras.moves == [snap]
    deeper = _on_robot(snap, floor_z=-4.0)
    publisher.snapshot(deeper.case, deeper, time.perf_counter())
    assert page.scene.robot.floor_z == -4.0
    np.testing.assert_allclose(page.scene.floor.position, (5.0, 6.0, -4.0))
    assert rooms.cameras.robots == [deeper]
    assert not page.panel.status.content.startswith("**Switching")
