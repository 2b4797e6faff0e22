"""The race room as a unit: the real panel and scene on a real viser server, one real
snapshot; frames driven by hand (``animate=False``), or the animation thread watched turn by
turn through the probe it records into."""

from __future__ import annotations

import dataclasses
import math
import threading
from collections.abc import Callable

import numpy as np
import pytest

pytest.importorskip("viser")

from fakes import build_page, compute_snapshot, small_case, viser_server

import samen_viz.app.race as race_mod
from samen_viz.app.probe import Probe
from samen_viz.app.race import LAP_PAUSE, SPEED_RANGE, Race
from samen_viz.app.scene import SLACK_COLOR
from samen_viz.config import PATH_NAMES
from samen_viz.present import CONTROLLER_LABELS

WAIT_S = 20.0
"""Longest wait for the animation thread (it only bounds a hang) [s]."""


class Turns(Probe):
    """The probe, counting the animation loop's turns: the loop records one ``frame_ms`` a
    turn, whether or not it draws, so a test can wait for turns instead of sleeping."""

    def __init__(self) -> None:
        super().__init__()
        self.turns = 0
        self._cond = threading.Condition()

    def record(self, name: str, ms: float) -> None:
        super().record(name, ms)
        if name == "frame_ms":
            with self._cond:
                self.turns += 1
                self._cond.notify_all()

    def wait(self, predicate: Callable[[], bool], timeout: float = WAIT_S) -> bool:
        """Block until ``predicate()`` holds, checked at every turn; False on timeout."""
        with self._cond:
            return self._cond.wait_for(predicate, timeout)

    def wait_turns(self, n: int) -> None:
        """Block until ``n`` more turns have started."""
        target = self.turns + n
        assert self.wait(lambda: self.turns >= target), "the animation loop stopped turning"


@pytest.fixture(scope="module")
def snap():
    """One real snapshot of the paper preset on 10 nodes."""
    return compute_snapshot()


@pytest.fixture
def page():
    """The app's panel and scene on a fresh server."""
    with viser_server() as server:
        yield build_page(server, small_case())


@pytest.fixture
def race(page, snap):
    """A race with no animation thread, its scrubber as long as the snapshot's lap."""
    page.panel.time.max = round(snap.duration, 3)
    r = Race(page.server, page.scene, page.panel, lambda: snap, Probe(), animate=False)
    yield r
    r.stop()


@pytest.fixture
def running(page, snap):
    """A race with its 60 fps thread, counting its turns."""
    page.panel.time.max = round(snap.duration, 3)
    turns = Turns()
    r = Race(page.server, page.scene, page.panel, lambda: snap, turns, animate=True)
    yield r, turns
    r.stop()


def _sample(traj, t: float) -> np.ndarray:
    """A trajectory's first 1 ms sample at or after ``t`` (its last after its end)."""
    later = np.flatnonzero(traj.t >= t)
    return traj.p[later[0] if later.size else -1]


def _ghosts(page) -> dict[str, np.ndarray]:
    return {name: np.asarray(h.position) for name, h in page.scene.ghosts.items()}


@pytest.mark.parametrize("fraction", [0.0, 0.2137, 0.5, 0.9])
def test_draw_puts_each_ghost_at_its_trajectorys_sample(race, page, snap, fraction) -> None:
    """At race time t every ghost is at its own trajectory's sample at t."""
    t = fraction * snap.duration
    race.draw(snap, t)
    ghosts = _ghosts(page)
    for name in PATH_NAMES:
        np.testing.assert_allclose(ghosts[name], _sample(snap.trajectories[name], t), atol=1e-6)


def test_the_ghosts_race_from_the_start_to_the_goal(race, page, snap) -> None:
    """At time 0 every ghost is on the start; at the end of the lap every ghost is on the goal
    (each waits there once its own path is done)."""
    sc = snap.case.scenario
    race.draw(snap, 0.0)
    for p in _ghosts(page).values():
        np.testing.assert_allclose(p, sc.start_world, atol=1e-6)
    race.draw(snap, snap.duration)
    for p in _ghosts(page).values():
        np.testing.assert_allclose(p, sc.goal_world, atol=1e-3)


def test_the_ghosts_arrive_in_the_order_of_their_times(race, page, snap) -> None:
    """Just after the fastest path's time, its ghost is on the goal and the slowest one's is
    not (the race shows who is faster)."""
    times = {name: snap.trajectories[name].duration for name in PATH_NAMES}
    fastest, slowest = min(times, key=times.get), max(times, key=times.get)
    assert times[slowest] - times[fastest] > 0.005
    race.draw(snap, times[fastest] + 0.001)
    goal = np.asarray(snap.case.scenario.goal_world)
    ghosts = _ghosts(page)
    assert np.linalg.norm(ghosts[fastest] - goal) < 1e-3
    assert np.linalg.norm(ghosts[slowest] - goal) > 1e-3


@pytest.mark.parametrize("fraction", [0.0, 0.37, 1.0])
def test_the_cabled_camera_follows_the_followed_runs_sample(race, page, snap, fraction) -> None:
    """The end effector is at the followed run's sample at t (its simulation rate), and the
    four cables end on it."""
    t = fraction * snap.duration
    race.draw(snap, t)
    run = snap.run("optimal", "pid")
    k = min(int(t * snap.case.sim.rate_hz), len(run.t) - 1)
    np.testing.assert_allclose(page.scene.ee.position, run.p[k], atol=1e-6)
    cables = np.asarray(page.scene.cables.points)
    np.testing.assert_allclose(cables[:, 1], np.tile(run.p[k], (4, 1)), atol=1e-6)
    np.testing.assert_allclose(cables[:, 0], snap.case.scenario.robot.anchors_world, atol=1e-6)


def test_the_cabled_camera_follows_the_chosen_path_and_controller(race, page, snap) -> None:
    """Following the straight line under sliding mode puts the camera on that run."""
    page.panel.path.value = "linear"
    page.panel.controller.value = CONTROLLER_LABELS["smc"]
    t = 0.4 * snap.duration
    race.draw(snap, t)
    run = snap.run("linear", "smc")
    other = snap.run("optimal", "pid")
    k = int(t * snap.case.sim.rate_hz)
    np.testing.assert_allclose(page.scene.ee.position, run.p[k], atol=1e-6)
    assert np.linalg.norm(run.p[k] - other.p[k]) > 1e-3  # a different place indeed


def test_a_path_with_no_run_parks_the_camera_at_the_start(race, page, snap) -> None:
    """A snapshot with no tracked run of the followed path: the camera waits on the start,
    its cables at the slack tension's colour."""
    untracked = dataclasses.replace(snap, track=dataclasses.replace(snap.track, results=[]))
    race.draw(untracked, 0.5 * snap.duration)
    np.testing.assert_allclose(page.scene.ee.position, snap.case.scenario.start_world, atol=1e-6)
    colors = np.asarray(page.scene.cables.colors)
    np.testing.assert_array_equal(colors, np.broadcast_to(SLACK_COLOR.astype(np.uint8), (4, 2, 3)))


def test_a_frame_advances_the_race_by_dt_times_the_speed(race, page, snap) -> None:
    """At speed 0.5 a 0.1 s frame moves the race 0.05 s, and draws it there."""
    page.panel.speed.value = 0.5
    race._frame(snap, 0.1, False)
    assert race.t == pytest.approx(0.05)
    traj = snap.trajectories["optimal"]
    np.testing.assert_allclose(_ghosts(page)["optimal"], _sample(traj, race.t), atol=1e-6)


def test_a_lap_waits_at_the_goal_then_starts_again(race, page, snap) -> None:
    """In the pause after a lap every ghost waits on the goal; after the pause the race
    starts again from its beginning."""
    race.t = snap.duration
    race._frame(snap, 0.5 * LAP_PAUSE, False)
    assert snap.duration < race.t < snap.duration + LAP_PAUSE
    for p in _ghosts(page).values():
        np.testing.assert_allclose(p, snap.case.scenario.goal_world, atol=1e-3)
    race._frame(snap, 0.5 * LAP_PAUSE + 0.05, False)
    assert race.t == pytest.approx(0.05)


def test_a_paused_race_stays_where_it_is(race, snap) -> None:
    """Pause: frames no longer move the race time; the button says "Play"."""
    race.t = 0.2
    race.toggle_play()
    race._frame(snap, 0.1, True)
    assert race.t == 0.2 and not race.playing and race.panel.play.label == "Play"
    race.toggle_play()
    assert race.playing and race.panel.play.label == "Pause"


def test_the_races_own_scrubber_write_does_not_pause_it(race, page, snap) -> None:
    """A plotting frame writes the race time into the scrubber, rounded to 1 ms: the race is
    still playing."""
    race.t = 0.1234
    race._frame(snap, 0.1, True)
    assert page.panel.time.value == round(race.t, 3)
    assert race.playing and page.panel.play.label == "Pause"


def test_scrubbing_pauses_at_the_chosen_time(race, page, snap) -> None:
    """Moving the scrubber pauses the race at that time; frames then keep it there."""
    page.panel.time.value = 0.3
    assert race.t == 0.3 and not race.playing and page.panel.play.label == "Play"
    race._frame(snap, 0.1, False)
    assert race.t == 0.3


@pytest.mark.parametrize(("scrubbed", "expected"), [(99.0, "max"), (-5.0, 0.0)])
def test_scrubbing_is_clamped_to_the_lap(race, page, scrubbed, expected) -> None:
    """A scrubber value past either end of the lap puts the race at that end."""
    page.panel.time.value = scrubbed
    assert race.t == (page.panel.time.max if expected == "max" else expected)
    assert not race.playing


def test_a_scrub_past_the_lap_shows_the_lap_end_on_the_scrubber(race, page) -> None:
    """A scrubber value past the lap's end (only a crafted message can send one): the race
    and the scrubber both show the lap's end."""
    page.panel.time.value = 99.0
    assert race.t == page.panel.time.max
    assert page.panel.time.value == page.panel.time.max


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_scrub_to_no_number_is_put_back(race, page, bad) -> None:
    """NaN or an infinite scrubber value: the scrubber shows the race time again; the race
    keeps its time and goes on playing."""
    race.t = 0.25
    page.panel.time.value = bad
    assert page.panel.time.value == 0.25
    assert race.t == 0.25 and race.playing


@pytest.mark.parametrize("bad", [5.0, 0.0, -1.0, math.nan, math.inf])
def test_a_speed_out_of_range_is_put_back(race, page, snap, bad) -> None:
    """A speed outside the slider's range (or no number): the slider shows the last good
    speed again, and frames keep running at it."""
    page.panel.speed.value = 0.5
    page.panel.speed.value = bad
    assert page.panel.speed.value == 0.5
    race._frame(snap, 0.2, False)
    assert race.t == pytest.approx(0.1)
    assert SPEED_RANGE == (0.05, 2.0)


def test_the_animation_runs_the_race(running) -> None:
    """With its thread, the race time moves on its own."""
    race, turns = running
    assert turns.wait(lambda: race.t > 0.0)


def test_hold_stops_frames_and_release_restarts_them(running) -> None:
    """While held (a change is being computed) the race time stands still, turn after turn;
    released, it moves again."""
    race, turns = running
    assert turns.wait(lambda: race.t > 0.0)
    race.hold()
    turns.wait_turns(2)  # a frame begun before the hold has ended
    held = race.t
    turns.wait_turns(6)
    assert race.t == held
    race.release()
    assert turns.wait(lambda: race.t != held)


def test_on_marks_draws_time_zero_and_rests(running, page, snap, monkeypatch) -> None:
    """A new result puts the race at time 0, every ghost on the start, and no frame runs
    while it rests on its marks."""
    monkeypatch.setattr(race_mod, "REST_S", 3600.0)
    race, turns = running
    assert turns.wait(lambda: race.t > 0.0)
    race.hold()  # as the app does: held while the change is computed, then on its marks
    turns.wait_turns(2)
    race.on_marks(snap)
    assert race.t == 0.0
    turns.wait_turns(6)
    assert race.t == 0.0
    for p in _ghosts(page).values():
        np.testing.assert_allclose(p, snap.case.scenario.start_world, atol=1e-6)


def test_on_marks_restarts_after_its_rest(running, snap, monkeypatch) -> None:
    """After resting ``REST_S`` on its marks the race runs again (a rest of 0 here)."""
    monkeypatch.setattr(race_mod, "REST_S", 0.0)
    race, turns = running
    race.hold()
    turns.wait_turns(2)
    race.on_marks(snap)
    assert turns.wait(lambda: race.t > 0.0)


def test_no_frames_while_a_recording_draws_the_race(running) -> None:
    """Inside ``paused()`` (a recording drawing the race itself) the animation draws nothing;
    after it the race moves on."""
    race, turns = running
    assert turns.wait(lambda: race.t > 0.0)
    with race.paused():
        turns.wait_turns(2)
        race.t = 0.125
        turns.wait_turns(6)
        assert race.t == 0.125
    assert turns.wait(lambda: race.t != 0.125)


def test_stop_ends_the_animation_thread(page, snap) -> None:
    """``stop()`` ends the animation thread."""
    race = Race(page.server, page.scene, page.panel, lambda: snap, Turns(), animate=True)
    assert race._thread is not None and race._thread.is_alive()
    race.stop()
    assert not race._thread.is_alive()
