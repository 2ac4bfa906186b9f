"""The run and sweep plots (cosim/plots.py): every axis has a label with its
unit ([-] for ratios), the title names the scene and the solvers, and no
label, tick label, title or legend reaches outside the saved figure (the
upper panels of probes.png once cut their y labels)."""

import math

import numpy as np
import pytest

from cosim import plots
from cosim.master import Flag, RunResult
from fmus.parameters import KINEMATICS
from scene import load_scene


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions save, drawn (not written)."""
    kept = []

    def keep(fig, path):
        fig.tight_layout()
        fig.canvas.draw()
        kept.append((path.name, fig))
        return path

    monkeypatch.setattr(plots, "_save", keep)
    yield kept
    for _, fig in kept:
        plots.plt.close(fig)


def _outside(fig) -> list:
    """Axes (by their y label) whose drawn extent (labels, tick labels, title,
    legend: matplotlib's tight bounding box) reaches outside the canvas."""
    renderer = fig.canvas.get_renderer()
    w, h = fig.canvas.get_width_height()
    bad = []
    for ax in fig.axes:
        bb = ax.get_tightbbox(renderer)
        if not (-0.5 <= bb.x0 and bb.x1 <= w + 0.5 and -0.5 <= bb.y0 and bb.y1 <= h + 0.5):
            bad.append((ax.get_ylabel(), tuple(round(v) for v in bb.extents), (w, h)))
    return bad


def _run(scene):
    t = np.arange(0.0, 10.0, 0.01)
    cols = ["time"] + [f"motion.{k}" for k in KINEMATICS]
    data = [t] + [1e-3 * np.sin(t + i) for i in range(len(KINEMATICS))]
    for s in scene.run.solvers:
        for i, q in enumerate(("eta_095", "eta_099", "eta_100", "force_x", "force_y", "moment")):
            cols.append(f"{s}.{q}")
            data.append((1e-3 if q.startswith("eta") else 30.0) * np.sin(3 * t + i) - (82.99 if q == "force_y" else 0))
    return RunResult(cols, rows=np.column_stack(data).tolist(),
                     flags=[Flag(scene.run.solvers[0], 7.5, "a test flag", "stopped")])


def test_run_plots_have_units_a_full_title_and_nothing_clipped(figures, tmp_path):
    scene = load_scene("lr1", ["run.solvers=['modal', 'sph']"])
    plots.plot_run(scene, _run(scene), tmp_path)
    assert [name for name, _ in figures] == ["probes.png", "motion.png", "loads.png"]
    for name, fig in figures:
        assert fig.axes[0].get_title().startswith("lr1 (modal, sph): "), name
        for ax in fig.axes:
            assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel(), (name, ax.get_ylabel())
        assert fig.axes[-1].get_xlabel() == "t [s]"
        assert not _outside(fig), name


def test_the_sweep_plot_has_units_and_nothing_clipped(figures, tmp_path):
    scene = load_scene("lr1")
    rows = [{"omega_ratio": r, "direction": d, "eta_100_max": 0.01 * (1 + math.sin(5 * r)), "valid": 1,
             "steady": int(r < 1.2)} for d in ("up", "down") for r in np.arange(0.8, 1.3, 0.02)]
    plots.plot_rao(scene, rows, tmp_path / "rao.png")
    (_, fig), = figures
    ax = fig.axes[0]
    assert ax.get_xlabel() == "omega/omega_r [-]" and "[-]" in ax.get_ylabel()
    assert "lr1" in ax.get_title() and "modal" in ax.get_title()
    assert not _outside(fig)


def test_a_ship_sweep_plot_says_the_moment_it_was_run_at(figures, tmp_path):
    """The roll of a ship with a tank is not linear in the wave moment: the plot gives the amplitude it ran at
    rather than a roll per unit moment."""
    scene = load_scene("antiroll", ["ship.wave_moment.amplitude=2.5"])
    rows = [{"omega_ratio": r, "direction": "up", "roll_max": 0.01, "valid": 1, "steady": 1}
            for r in np.arange(0.8, 1.3, 0.05)]
    plots.plot_rao(scene, rows, tmp_path / "rao.png", "modal", rows)
    (_, fig), = figures
    ax = fig.axes[0]
    assert ax.get_ylabel() == "steady roll amplitude [rad] at A = 2.5 N m"
    assert ax.get_title().endswith("wave moment amplitude 2.5 N m") and not _outside(fig)


def test_an_impact_panel_without_impacts_says_so(figures, tmp_path):
    none = {"count": 0, "threshold_pa": 1500.0, "exceedance": [], "generalized_pareto": None}
    sensors = {"wall": {"x_m": 1.175, "y_m": 0.01, "modal": {"impacts": {"modelled": False, "why": "..."}},
                        "sph": {"impacts": none}}}
    plots.plot_impacts(sensors, "lr1: impact peaks at the sensors", tmp_path / "impacts.png")
    (_, fig), = figures
    assert [t.get_text() for t in fig.axes[0].texts] == [
        "no impact peak above the threshold\n1500 Pa", "modal: no impact pressure (hydrostatic), not counted"]
