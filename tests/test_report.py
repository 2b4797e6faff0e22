"""The report: every file is written, and its tables carry the command line's numbers."""

from __future__ import annotations

import csv
import itertools
import json

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from samen_viz.cli import main

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert main(["report", "--out", str(out)]) == 0
    return out


def test_every_file_exists_and_is_not_empty(report_dir) -> None:
    """Figures 3–6 and the sweep as PNG and SVG, the tables, the verdict and report.json."""
    names = [
        f"{stem}.{ext}"
        for stem in (
            "figure3_paths",
            "figure4_distance",
            "figure5_tracking",
            "figure6_error",
            "eps_sweep",
        )
        for ext in ("png", "svg")
    ]
    names += [
        "table1.csv",
        "table1.md",
        "table2.csv",
        "table2.md",
        "eps_sweep.csv",
        "theorem2.md",
        "report.json",
    ]
    for name in names:
        path = report_dir / name
        assert path.is_file() and path.stat().st_size > 0, name
    assert (report_dir / "figure3_paths.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_table1_equals_plan_json(report_dir, capsys) -> None:
    """table1.csv holds the times and costs `samen-viz plan --json` prints."""
    assert main(["plan", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    rows = {r["path"]: r for r in csv.DictReader(open(report_dir / "table1.csv"))}
    assert float(rows["optimal"]["robot_time_s"]) == pytest.approx(
        plan["optimal"]["time_s"], rel=1e-9
    )
    assert float(rows["optimal"]["cost"]) == pytest.approx(plan["optimal"]["cost"], rel=1e-9)
    for name in ("brachistochrone", "linear"):
        p = plan["paths"][name]
        assert float(rows[name]["robot_time_s"]) == pytest.approx(p["robot_time_s"], rel=1e-12)
        assert float(rows[name]["bead_time_s"]) == pytest.approx(p["bead_time_s"], rel=1e-12)


def test_table2_equals_track_json(report_dir, capsys) -> None:
    """table2.csv holds the MAE and SSE `samen-viz track --json` prints."""
    assert main(["track", "--json"]) == 0
    track = json.loads(capsys.readouterr().out)
    rows = {
        (r["path"], r["controller"]): r for r in csv.DictReader(open(report_dir / "table2.csv"))
    }
    for run in track["runs"]:
        row = rows[(run["path"], run["controller"])]
        assert float(row["mae_m"]) == pytest.approx(run["mae_m"], rel=1e-6)
        assert float(row["sse_m2"]) == pytest.approx(run["sse_m2"], rel=1e-6)


def test_sweep_covers_every_eps(report_dir) -> None:
    """The ε sweep has its seven rows, with t_f growing with ε."""
    rows = list(csv.DictReader(open(report_dir / "eps_sweep.csv")))
    assert [float(r["eps"]) for r in rows] == [0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5]
    t_f = [float(r["time_s"]) for r in rows]
    assert all(later > earlier for earlier, later in itertools.pairwise(t_f))


def test_the_indirect_cross_check_is_in_the_report(report_dir) -> None:
    """The paper's own route for the paper preset: ok (it applies and converged), t_f within 1e-4 of
    the direct plan, in report.json and theorem2.md."""
    data = json.loads((report_dir / "report.json").read_text())
    ind = data["indirect"]
    assert ind["ok"] and ind["code"] == "ok" and ind["time_rel_diff"] < 1e-4
    assert "Indirect (Pontryagin, solve_bvp): t_f =" in (report_dir / "theorem2.md").read_text()


def test_figure5_shows_each_axis_deviation_of_both_controllers_and_the_gust(paper_plan) -> None:
    """Figure 5 draws x − x_ref, y − y_ref and z − z_ref [mm] of both controllers' runs of the
    optimal trajectory (the runs Table 2 reports), with the gust's window shaded on each."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from samen_viz.present import CONTROLLER_COLORS
    from samen_viz.report import tracking_figures
    from samen_viz.study.case import Case
    from samen_viz.study.track import track_case

    case = Case()
    track = track_case(case, paper_plan, ("optimal",))
    fig5, fig6 = tracking_figures(plt, case, paper_plan, track)
    try:
        axes = fig5.axes
        assert [a.get_ylabel() for a in axes] == [f"{c} − {c}_ref [mm]" for c in "xyz"]
        for i, ax in enumerate(axes):
            drawn = {line.get_label(): line for line in ax.get_lines()}
            for ctrl, label in (("pid", "PID"), ("smc", "sliding mode")):
                run = track.run("optimal", ctrl)
                assert drawn[label].get_color() == CONTROLLER_COLORS[ctrl]  # as in the app
                np.testing.assert_allclose(drawn[label].get_xdata(), run.t)
                np.testing.assert_allclose(
                    drawn[label].get_ydata(), 1e3 * (run.p[:, i] - run.p_ref[:, i])
                )
            (gust,) = [p for p in ax.patches if p.get_label() == "gust"]
            x0, x1 = gust.get_x(), gust.get_x() + gust.get_width()
            assert (x0, x1) == pytest.approx(
                (case.plant.gust_start, case.plant.gust_start + case.plant.gust_duration)
            )
        # the two controllers differ where the paper says they do: sliding mode tracks closer
        pid, smc = track.run("optimal", "pid"), track.run("optimal", "smc")
        assert np.abs(smc.p - smc.p_ref).max() < np.abs(pid.p - pid.p_ref).max()
        (err,) = fig6.axes
        drawn = {line.get_label(): line for line in err.get_lines()}
        np.testing.assert_allclose(drawn["PID"].get_ydata(), 1e3 * pid.error)
    finally:
        plt.close(fig5)
        plt.close(fig6)


def test_atlas_slices_draw_a_grid_atlas_and_refuse_pairs(tiny_atlas, tmp_path) -> None:
    """One PNG per column asked for; an atlas of pairs has no slices."""
    from PIL import Image

    from samen_viz.atlas.store import load_atlas
    from samen_viz.report import ReportError, atlas_figures

    atlas = load_atlas(tiny_atlas)
    files = atlas_figures(atlas, tmp_path, metrics=("saved_vs_linear", "margin"))
    assert [f.name for f in files] == ["atlas_saved_vs_linear.png", "atlas_margin.png"]
    for f in files:
        with Image.open(f) as img:
            assert img.format == "PNG" and img.width > 800 and img.height > 400
    record = json.loads((tiny_atlas / "atlas.json").read_text())
    record["inputs"]["grid"] = None  # as an atlas of pairs has it
    (tmp_path / "pairs").mkdir()
    for name in ("atlas.parquet",):
        (tmp_path / "pairs" / name).write_bytes((tiny_atlas / name).read_bytes())
    (tmp_path / "pairs" / "atlas.json").write_text(json.dumps(record))
    with pytest.raises(ReportError, match="of pairs, not a grid"):
        atlas_figures(load_atlas(tmp_path / "pairs"), tmp_path)
