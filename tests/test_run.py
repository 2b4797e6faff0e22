"""Running the closed loop: ideal tracking, integral action, the boundary layer,
saturation, seeded noise, and the clocks' checks."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.config import preset
from samen_viz.control import PID, SlidingMode
from samen_viz.errors import InvalidParameterError
from samen_viz.robot import static_tensions
from samen_viz.sim import PlantParams, Run, SimSettings, simulate
from samen_viz.trajectory import Trajectory

SC = preset("paper")
ROBOT = SC.robot
P_GOAL = np.array(SC.goal)


@pytest.fixture(scope="module")
def refs(paper_trajectories) -> dict[str, Trajectory]:
    return paper_trajectories


def _hold(p: np.ndarray, duration: float = 0.5) -> Trajectory:
    T = static_tensions(ROBOT, p).tensions
    return Trajectory(
        t=np.array([0.0, duration]),
        p=np.tile(p, (2, 1)),
        v=np.zeros((2, 3)),
        a=np.zeros((2, 3)),
        tensions=np.tile(T, (2, 1)),
        name="hold",
    )


def test_ideal_tracking_is_sub_millimetre_on_every_path(refs) -> None:
    """No disturbance, no model error: both controllers stay within 1 mm everywhere."""
    runs = [Run(n, tr, c) for n, tr in refs.items() for c in (PID(), SlidingMode())]
    for res in simulate(ROBOT, runs, PlantParams.ideal()):
        assert res.metrics.max_error < 1e-3, (res.path, res.controller)
        assert res.tensions.min() >= ROBOT.tension_min
        assert res.tensions.max() <= ROBOT.tension_max


def test_riding_the_tension_bound_is_not_saturation(refs) -> None:
    """The optimal plan rides T_min, so the ideal plant's requests are infeasible by rounding
    on many samples (12–16 % were counted as saturated before); none misses by 0.1 N."""
    runs = [Run("optimal", refs["optimal"], c) for c in (PID(), SlidingMode())]
    for res in simulate(ROBOT, runs, PlantParams.ideal()):
        assert res.metrics.saturated_fraction == 0.0
        assert res.shortfall.max() < SimSettings().saturation_tol
        assert res.metrics.max_error < 2e-5


def test_integral_action_removes_a_constant_disturbance() -> None:
    """A 5 N push on a hold: with Ki > 0 the error vanishes, with Ki = 0 it stays at
    F/Kp — the static balance Kp e = F."""
    plant = PlantParams(mass_error=0.0, wind=(5.0, 0.0, 0.0), gust=(0.0, 0.0, 0.0))
    runs = [Run("hold", _hold(P_GOAL), c) for c in (PID(), PID(ki=0.0))]
    with_i, without_i = simulate(ROBOT, runs, plant, SimSettings(settle=1.0))
    assert with_i.metrics.final_error < 1e-7
    e = without_i.p_ref[-1] - without_i.p[-1]
    assert e[0] == pytest.approx(-5.0 / PID().kp, rel=1e-6)
    assert without_i.metrics.final_error == pytest.approx(5.0 / PID().kp, rel=1e-6)


def test_sliding_mode_settles_within_the_boundary_layer_bound(refs) -> None:
    """Once |s| ≤ φ for good, each axis obeys ė = −Λe + s, so
    |e(t)| ≤ |e(t₀)| e^{−Λ(t−t₀)} + (φ/Λ)(1 − e^{−Λ(t−t₀)}) — and ends within φ/Λ."""
    smc = SlidingMode()
    runs = [Run(n, tr, smc) for n, tr in refs.items()]
    runs.append(Run("hold", _hold(P_GOAL), smc))
    for res in simulate(ROBOT, runs, PlantParams()):  # wind, gust and +10 % mass
        e = res.p_ref - res.p
        s = (res.v_ref - res.v) + smc.lam * e
        outside = np.nonzero(np.abs(s).max(axis=1) > smc.phi)[0]
        k0 = outside[-1] + 1 if outside.size else 0
        assert k0 < len(res.t) - 50, res.path  # it does enter the layer for good
        tau = res.t[k0:] - res.t[k0]
        decay = np.exp(-smc.lam * tau)[:, None]
        bound = np.abs(e[k0]) * decay + smc.phi / smc.lam * (1 - decay)
        assert np.all(np.abs(e[k0:]) <= bound * (1 + 1e-3) + 1e-9), res.path
        assert np.abs(e[-1]).max() <= smc.phi / smc.lam


def test_saturated_samples_are_counted_and_stay_in_bounds() -> None:
    """A reference that climbs 0.45 m in 60 ms asks for more than the cables can give."""
    t = np.linspace(0.0, 0.06, 61)
    z = -0.5 + 0.45 * (t / 0.06) ** 2 * (3 - 2 * t / 0.06)
    zd = 0.45 * 6 * t / 0.06**2 * (1 - t / 0.06)
    zdd = 0.45 * 6 / 0.06**2 * (1 - 2 * t / 0.06)
    p = np.stack([np.full_like(t, 5.0), np.full_like(t, 6.0), z], axis=1)
    zero = np.zeros_like(t)
    climb = Trajectory(
        t=t,
        p=p,
        v=np.stack([zero, zero, zd], axis=1),
        a=np.stack([zero, zero, zdd], axis=1),
        tensions=np.full((61, 4), 100.0),
    )
    (res,) = simulate(ROBOT, [Run("climb", climb, PID())], PlantParams.ideal())
    assert res.metrics.saturated_fraction > 0.05
    assert res.metrics.peak_tension == pytest.approx(ROBOT.tension_max)
    assert res.tensions.min() >= ROBOT.tension_min and res.tensions.max() <= ROBOT.tension_max


def test_noise_is_seeded() -> None:
    """The same seed gives the same run; another seed another run."""
    hold = _hold(P_GOAL, 0.1)

    def run(seed: int) -> np.ndarray:
        plant = PlantParams(noise_std=1e-3, seed=seed)
        return simulate(ROBOT, [Run("hold", hold, PID())], plant)[0].p

    np.testing.assert_array_equal(run(1), run(1))
    assert not np.array_equal(run(1), run(2))


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: SimSettings(rate_hz=0.0), "control rate must be from 100 to 10000 Hz, got 0 Hz"),
        (lambda: SimSettings(rate_hz=0.001), "control rate must be from 100 to 10000 Hz"),
        (lambda: SimSettings(settle=-1.0), "settle time must be from 0 to 10 s, got -1 s"),
        (lambda: SimSettings(settle=1e308), "settle time must be from 0 to 10 s, got 1e"),
        (lambda: SimSettings(substeps=2.5), "substeps must be an integer"),
        (lambda: PlantParams(noise_std=-1e-3), "noise_std must be from 0 to 0.1 m"),
        (lambda: PlantParams(mass_error=-1.5), "mass_error must be above -1 and at most 10"),
        (lambda: PlantParams(wind=(1.0, float("nan"), 0.0)), "wind y must be a finite number"),
        (lambda: PlantParams(wind=(1e308, 0.0, 0.0)), "wind x must be from -1000 to 1000 N"),
        (lambda: PlantParams(gust=(0.0, 0.0)), "gust must be three numbers in N"),
        (lambda: PlantParams(seed=-1), "seed must be from 0 to"),
    ],
)
def test_bad_settings_are_typed_errors(make, match: str) -> None:
    """Settings out of range raise InvalidParameterError naming the value."""
    with pytest.raises(InvalidParameterError, match=match):
        make()


def test_reference_samples_are_the_trajectorys_interpolation(refs) -> None:
    """The kernel's reference (p_ref, v_ref and the period's mean acceleration) is the
    trajectory's own interpolation, bit for bit, with the goal held after the end."""
    from samen_viz.sim.run import reference_samples

    dt = 1e-3
    for tr in refs.values():
        t = np.arange(int(tr.duration / dt) + 150) * dt  # past the end
        both = tr.interpolate(np.minimum(np.concatenate([t, t + dt]), tr.t[-1]))
        k = len(t)
        want = np.hstack([both.p[:k], both.v[:k], (both.v[k:] - both.v[:k]) / dt])
        np.testing.assert_array_equal(reference_samples(tr, t, dt), want)
        np.testing.assert_allclose(want[-1], [*tr.p[-1], *tr.v[-1], 0, 0, 0], atol=1e-12)


def test_runs_together_equal_each_run_alone(refs) -> None:
    """Runs of different lengths simulated in one call (padded to the longest, the padding
    dropped; a reference shared by two runs sampled once) equal each run simulated alone, bit
    for bit; with noise, the first run draws the first numbers, as it does alone."""
    runs = [
        Run("optimal", refs["optimal"], PID()),
        Run("linear", refs["linear"], SlidingMode()),
        Run("optimal", refs["optimal"], SlidingMode()),
    ]
    noisy = PlantParams(noise_std=1e-4, seed=4)
    for plant, compared in ((PlantParams(), runs), (noisy, runs[:1])):
        together = simulate(ROBOT, runs, plant)
        for run, res in zip(compared, together, strict=False):
            (alone,) = simulate(ROBOT, [run], plant)
            assert res.t[-1] <= run.reference.duration + 0.2 < res.t[-1] + 1e-3
            for name in ("t", "p", "v", "p_ref", "tensions", "shortfall", "saturated"):
                np.testing.assert_array_equal(getattr(res, name), getattr(alone, name))
            assert res.metrics == alone.metrics
    assert len(together[0].t) != len(together[1].t)
