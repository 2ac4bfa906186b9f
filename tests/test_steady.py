"""When a sweep point is steady (studies/steady.py): the periodic test of the
deterministic solvers against exact and tightened answers, the stochastic
test of the SPH against synthetic series with a known limit, and the sweep
folder's lock and merge (studies/rao.py)."""

import csv
import math

import numpy as np
import pytest

from studies import steady
from studies.rao import SweepFolder, SweepLocked, merge, parse_range, sweep
from scene import load_scene


def rows(path):
    with open(path) as f:
        return {(r["direction"], r["omega_ratio"]): r for r in csv.DictReader(f)}


def test_periodic_distance_bounds_a_decaying_mode_and_refuses_one_that_does_not_decay():
    """A forced response plus a free mode decaying by q = 0.8 a period: the
    bound is at least the true sup distance of the last period to the
    periodic signal, and at most 20 times it (the window's largest change
    is q^-(window-1) = 2.4 times the last, and the geometric tail sums the
    changes, 1.7 / 0.2 times the distance of a transient that turns; 0.64
    against 0.032 here). A mode that does not decay (q = 1) is never bounded."""
    s = np.linspace(0.0, 1.0, 50, endpoint=False)
    periodic = np.sin(2 * np.pi * s)

    def traces(q):  # free frequency 1.37 x the forcing one: the transient's phase turns each period
        return [np.array([periodic + 0.3 * q ** k * np.cos(2 * np.pi * 1.37 * (s + k))]) for k in range(11)]

    bound = steady.periodic_distance(traces(0.8), 5)
    true = np.abs(traces(0.8)[-1][0] - periodic).max()
    print(f"MEASURED bound {bound:.4g}, true distance {true:.4g}")
    assert true <= bound <= 20 * true
    assert steady.periodic_distance(traces(1.0), 5) == np.inf


def test_the_ship_alone_sweep_is_within_tol_of_the_exact_amplitude(tmp_path):
    """antiroll's ship alone (linear, 5% damping) swept 0.5:1.5:0.02 both
    ways: every point steady, its roll amplitude within tol = 0.5% of the
    exact A / |c - I w^2 + i b w|, and that inside the point's bounds (the
    test's distance bound). Measured: 0.096% at worst (1.04 up), 102 of 102
    inside; the old extremes test was 2.1% off at 1.08 down."""
    scene = load_scene("antiroll", ["output.plots=false"])
    out = sweep(scene, parse_range("0.5:1.5:0.02"), "both", tmp_path, solver="none", scheduler="serial")
    s = scene.ship
    worst, inside = 0.0, 0
    for r in out:
        w = r["omega_ratio"] * s.natural_frequency
        exact = s.wave_moment.amplitude / math.hypot(s.roll_stiffness - s.roll_inertia * w * w, s.roll_damping * w)
        worst = max(worst, abs(r["roll_max"] / exact - 1))
        inside += r["roll_max_lo"] <= exact <= r["roll_max_hi"]
    print(f"MEASURED ship alone: worst {worst:.4%} off the exact amplitude; exact inside the bounds at "
          f"{inside} of {len(out)}; periods {min(r['periods'] for r in out)}-{max(r['periods'] for r in out)}")
    assert all(r["steady"] for r in out) and worst < 5e-3 and inside == len(out)


def test_modal_points_move_less_than_tol_when_periods_and_tol_are_tightened_tenfold(tmp_path):
    """lr1, modal, 0.9:1.2:0.06 both ways (across the resonance and the
    bifurcation): with --periods 3000 and --tol 5e-4 against the defaults
    (300, 5e-3), no crest or trough moves by more than tol = 0.5% of the
    amplitude at x/L = 1. Measured on 0.8:1.3:0.02: 0.10% at worst."""
    scene = load_scene("lr1", ["output.plots=false"])
    r = parse_range("0.9:1.2:0.06")
    sweep(scene, r, "both", tmp_path / "a", scheduler="serial")
    sweep(scene, r, "both", tmp_path / "b", 3000, scheduler="serial", tol=5e-4)
    a, b = rows(tmp_path / "a" / "rao.csv"), rows(tmp_path / "b" / "rao.csv")
    worst = 0.0
    for k, rb in b.items():
        amp = 0.5 * (float(rb["eta_100_max"]) - float(rb["eta_100_min"]))
        for c in ("eta_095_max", "eta_099_max", "eta_100_max", "eta_100_min"):
            worst = max(worst, abs(float(a[k][c]) - float(rb[c])) / amp)
    print(f"MEASURED modal points moved by at most {worst:.4%} of the amplitude when tightened tenfold")
    assert all(int(x["steady"]) for x in b.values()) and worst < 5e-3


def test_the_interval_covers_the_known_limit_of_series_like_the_sph():
    """200 series like the SPH crest at x/L = 1 at omega/omega_r = 1.02
    (h/dx = 6, fitted on its first 282 periods, docs/steady.md: a transient of +23% decaying in 5.5 periods,
    AR(1) noise of 4.6% with lag-1 correlation 0.69), each stopped by the
    sweep's test at tol = 0.05: the 95% interval holds the true limit in
    at least 90% of them (the required coverage; measured 96%), and the
    points end (at least 95%; measured 98.5%, median 60 periods). A series
    that drifts never ends once its drift exceeds the noise (from period
    30): 3% of its value per 100 periods at tol = 0.02, 10% at tol = 0.05
    (noise 2%, lag-1 correlation 0.5)."""
    p = dict(mu=1.0, a=0.231, tau=5.5, sigma=0.046, phi=0.69)
    held, ends = 0, []
    for seed in range(200):
        x = steady.model_series(seed, 300, **p)
        for n in range(steady.MIN_PERIODS, 301):
            ok, (est,) = steady.stochastic_steady([x[:n]], [1.0], 0.05)
            if ok:
                ends.append(n)
                break
        held += est.lo <= 1.0 <= est.hi
    print(f"MEASURED coverage {held / 200:.3f}, ended {len(ends) / 200:.3f}, periods median {np.median(ends)}")
    assert held / 200 >= 0.90 and len(ends) / 200 >= 0.95
    for rate, tol in ((3e-4, 0.02), (1e-3, 0.05)):
        drift = 1.0 + rate * np.arange(300) + steady.model_series(1, 300, 0.0, 0.0, 1.0, 0.02, 0.5)
        assert not any(steady.stochastic_steady([drift[:n]], [1.0], tol)[0] for n in range(30, 301, 3))


def test_a_second_writer_of_a_sweep_folder_is_refused_with_the_holder(tmp_path):
    with SweepFolder(tmp_path, {"a": 1}):
        with pytest.raises(SweepLocked, match=r"is being written by pid \d+ on "):
            SweepFolder(tmp_path, {"a": 1})
    SweepFolder(tmp_path, {"a": 1}).close()  # released with the first
    assert not (tmp_path / "rao.lock").exists()  # a finished sweep leaves no lock file (issue 47)


def test_a_sweep_split_by_branch_merges_into_the_whole(tmp_path):
    """Up and down run into two folders (two processes would), merged: the
    same rao.csv as the sweep run whole, and a rerun into it computes nothing."""
    scene = load_scene("lr1", ["output.plots=false"])
    r = parse_range("0.8:1.0:0.04")
    sweep(scene, r, "up", tmp_path / "up", scheduler="serial")
    sweep(scene, r, "down", tmp_path / "down", scheduler="serial")
    merge(tmp_path / "joined", [tmp_path / "up", tmp_path / "down"])
    sweep(scene, r, "both", tmp_path / "joined", scheduler="serial", should_stop=lambda: pytest.fail("recomputed"))
    sweep(scene, r, "both", tmp_path / "whole", scheduler="serial")
    assert (tmp_path / "joined" / "rao.csv").read_bytes() == (tmp_path / "whole" / "rao.csv").read_bytes()
    assert not [p for p in tmp_path.rglob("rao.lock")]
    other = load_scene("lr1", ["output.plots=false", "fluid.depth=0.05"])
    sweep(other, r, "up", tmp_path / "other", scheduler="serial")
    with pytest.raises(ValueError, match="holds another sweep .* fluid.depth"):
        merge(tmp_path / "joined2", [tmp_path / "up", tmp_path / "other"])


def test_a_sweep_resumes_under_other_sensor_settings(tmp_path):
    """Sensors read the flow and never drive it: a folder swept without them
    continues (nothing recomputed) for a scene that names a sensor and
    another impact separation."""
    r = parse_range("0.9:0.94:0.04")
    sweep(load_scene("lr1", ["output.plots=false"]), r, "up", tmp_path, scheduler="serial")
    sensed = load_scene("lr1", ["output.plots=false", "sensors.impact_separation=0.3",
                                'sensors.pressure=[{name="w", x=1.175, y=0.01}]'])
    sweep(sensed, r, "up", tmp_path, scheduler="serial", should_stop=lambda: pytest.fail("recomputed"))
