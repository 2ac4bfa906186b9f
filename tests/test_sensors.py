"""Pressure sensors ([sensors] pressure): the gauges of sph_core and the
modal system's long-wave pressure, in still water against the hydrostatic
rho g (h - y), and through the FMUs as the signals p_<name> (docs/scenes.md,
docs/fmus.md)."""

import numpy as np
import pytest

from modal_core import ModalConfig, ModalSolver
from sph_core import SPHConfig, SPHSolver

G, RHO = 9.81, 1000.0
# (x, y) [m] in a 1 m x 0.3 m tank with h = 0.06 m: the bottom's middle, the
# right wall near the bottom and at mid-depth, the left wall at the still
# level, and a point in the air
POINTS = [(0.5, 0.0), (1.0, 0.003), (0.0, 0.03), (1.0, 0.2)]


def hydrostatic(h):
    return np.array([max(RHO * G * (h - y), 0.0) for _, y in POINTS])


def test_sph_gauges_read_the_hydrostatic_pressure_of_still_water():
    """h/dx = 10: within 1% of rho g (h - y) below the surface (the still-water
    pressure error of the SPH at this resolution is about 0.5%, docs/physics.md;
    measured +0.4 to +0.6%), 0 in the air; a peak is never below the value."""
    cfg = SPHConfig(length=1.0, height=0.3, depth=0.06, breadth=0.1, nu_sph=2.4e-4, resolution=10)
    s = SPHSolver(cfg, [], sensors=POINTS)
    s.sensor_log = []
    for k in range(20):
        s.advance(0.01 * k, 0.01, np.zeros(9))
    p, peak, exact = s.sensor_pressures(), s.sensor_peaks(), hydrostatic(0.06)
    print("MEASURED SPH gauges / rho g (h - y) - 1:", p[:3] / exact[:3] - 1)
    assert np.all(np.abs(p[:3] / exact[:3] - 1) < 0.01) and p[3] == 0.0
    assert np.all(peak >= p) and len(s.sensor_log) == s.steps


def test_modal_pressure_is_the_long_wave_pressure_of_its_surface():
    """Still water: rho g (h - y) exactly, 0 in the air; sloshing under a held
    sway acceleration: rho g (h + eta(x) - y) with the model's own eta, the
    pressure its loads integrate (modal_core.observe)."""
    m = ModalSolver(ModalConfig(length=1.0, breadth=0.1, depth=0.06, viscosity=1e-6, density=RHO, modes=16,
                                dt=0.0, axis=(0.5, 0.0), steepness_limit=1.0))
    px, py = np.array(POINTS).T
    assert np.allclose(m.pressures(px, py), hydrostatic(0.06), rtol=0, atol=1e-9)
    kin = np.zeros(9)
    kin[2] = 0.1  # sway acceleration [m/s^2]
    for k in range(400):
        m.advance(0.01 * k, 0.01, kin)
    eta = m.elevation(px)
    assert np.allclose(m.pressures(px, py), np.maximum(RHO * G * (0.06 + eta - py), 0.0), rtol=1e-12)


@pytest.mark.integration
def test_sensors_reach_signals_plots_and_the_comparison(tmp_path):
    """lr1 with two sensors through both FMUs for 1 s: p_<name> from each
    solver and p_<name>_peak from the SPH in the signals (the unused slots are
    not recorded), a pressure plot, the sensors in the comparison."""
    import slosh

    scene = slosh.scene("lr1", **{"sph.resolution": 5, "run.solvers": ["modal", "sph"],
                                  "sensors.pressure": [{"name": "wall", "x": 1.175, "y": 0.01},
                                                       {"name": "air", "x": 1.175, "y": 0.25}]})
    r = slosh.run(scene, t_end=1.0, out=tmp_path)
    names = r.signals.dtype.names
    for col in ("modal.p_wall", "modal.p_air", "sph.p_wall", "sph.p_air", "sph.p_wall_peak", "sph.p_air_peak"):
        assert col in names, col
    assert not any(n.endswith((".p_3", ".p_1", ".p_3_peak")) for n in names)
    assert np.all(r.signals["sph.p_air"] == 0.0) and np.all(r.signals["modal.p_air"] == 0.0)
    assert abs(r.signals["sph.p_wall"][-1] / (RHO * G * 0.05) - 1) < 0.02  # still water at t = 1 s (ramp 6 s)
    assert np.all(r.signals["sph.p_wall_peak"] >= r.signals["sph.p_wall"] - 1e-9)
    s = r.comparison["sensors"]["wall"]
    assert s["modal"]["samples"] == s["sph"]["samples"] == 101 and s["sph"]["peak_in_step_max_pa"] >= s["sph"]["max_pa"]
    assert (tmp_path / "pressures.png").stat().st_size > 10_000 and (tmp_path / "impacts.png").exists()
    # still water stays below the default threshold 2 rho g h: no impact, and the record it rests on
    imp = s["sph"]["impacts"]
    assert imp["count"] == 0 and imp["threshold_pa"] == pytest.approx(2 * RHO * G * 0.06) and imp["samples"] == 101
    # the modal system has no impact pressure: its impacts are not counted, and the report says why
    assert s["modal"]["impacts"]["modelled"] is False and "hydrostatic" in s["modal"]["impacts"]["why"]


def test_impacts_of_triangular_pulses_and_the_fit_of_their_peaks():
    """Triangular pulses of known peak P (rising over 10 ms, falling over 10
    ms) sampled every 1 ms, above a threshold u: each impact's peak, rise
    time (10 ms (1 - u/P)), duration (20 ms (1 - u/P)) and impulse (10 ms P
    less the two tails below u) to the sampling's round-off; a run open at
    the record's end is left out. 400 peaks drawn from a generalized Pareto
    law (xi = 0.2, sigma = 300 Pa over u = 1 kPa): the fit recovers xi and
    sigma within 3 standard errors of the maximum-likelihood estimate
    (about (1 + xi)/sqrt(n) = 0.06 for xi, Smith 1985)."""
    from scipy import stats

    from cosim.impacts import impact_statistics

    u, dt = 1000.0, 1e-3
    rng = np.random.default_rng(7)
    peaks = u + stats.genpareto.rvs(0.2, scale=300.0, size=400, random_state=rng)
    t = np.arange(0.0, 0.05 * peaks.size + 0.03, dt)
    p = np.zeros_like(t)
    for i, P in enumerate(peaks):
        p = np.maximum(p, P * np.maximum(0.0, 1.0 - np.abs(t - (0.02 + 0.05 * i)) / 0.01))
    p[-3:] = 5000.0  # open at the end: not an impact
    st = impact_statistics(t, p, u)
    assert st["count"] == peaks.size and st["samples"] == t.size and abs(st["sample_s"] - dt) < 1e-12
    e = st["impacts"][0]
    P = peaks[0]
    assert abs(e["peak_pa"] - P) < 1e-6 * P and abs(e["t_peak"] - 0.02) < 1e-9
    assert abs(e["rise_s"] - 0.01 * (1 - u / P)) < 1e-9 and abs(e["duration_s"] - 0.02 * (1 - u / P)) < 1e-9
    assert abs(e["impulse_pa_s"] - (0.01 * P - 0.01 * u * u / P)) < 1e-6 * 0.01 * P
    fit = st["generalized_pareto"]
    print(f"MEASURED GPD fit xi {fit['xi']:.3f} (0.2), sigma {fit['sigma_pa']:.1f} Pa (300)")
    assert abs(fit["xi"] - 0.2) < 0.18 and abs(fit["sigma_pa"] / 300.0 - 1) < 0.2 and fit["of"] == 400
    assert st["exceedance"][0] == [float(peaks.max()), 1 / 401]
