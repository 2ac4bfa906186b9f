"""The ship that rolls with its tank (issue 12, items 2, 3 and 5): the
[ship] scene section, the two-way coupling through the FMUs, and the
validation of the coupled ship (quasi-static, anti-roll, energy).

Tolerances and where they come from:
- master against cosim.ship_loop: the same arithmetic in the same order, so
  round-off only (1e-12 rad against a roll of 2e-3 rad);
- quasi-static roll A / c_eff within 2% (issue 12): at omega_ratio 0.05 the
  frozen ship's dynamic amplification 1/(1 - (w/w_eff)^2) is +0.3% and the
  modal quasi-static moment is 0.02% below c_l (tests/test_modal.py);
- anti-roll: >= 50% less roll at the ship's natural frequency (issue 12);
- energy: 2%. The modal loads leave out the dispersive part of the wall
  pressure ((k h)^2/3 = 0.9% of the first mode at lr1) and the horizontal
  Euler force over the depth, so the modal liquid is not exactly
  energy-consistent under roll: measured 1.37% of the wave work (1.34-1.35%
  with held inputs at comm_step 0.01, 0.005, 0.0025 s and at amplitudes 1 and
  0.1 N m: a model property, not a numerical error)."""

import numpy as np
import pytest

from cosim.ship_loop import ShipLoop, ShipPeriods, roll_ship
from motion.still_liquid import liquid_roll_inertia, liquid_roll_stiffness
from scene import SceneError, load_scene


def test_still_liquid_inertia_and_stiffness_of_the_lr1_layer():
    """I_l = rho D (h L^3/12 + L h^3/3) about the bottom centre; c_l = m g h/2 + rho g D L^3/12."""
    L, D, h, rho = 1.175, 0.12, 0.06, 1000.0
    kw = dict(length=L, breadth=D, depth=h, density=rho, axis=(L / 2, 0.0))
    assert liquid_roll_inertia(**kw) == pytest.approx(rho * D * (h * L**3 / 12 + L * h**3 / 3), rel=1e-14)
    assert liquid_roll_stiffness(**kw) == pytest.approx(rho * D * L * h * 9.81 * h / 2 + rho * 9.81 * D * L**3 / 12,
                                                        rel=1e-14)


@pytest.mark.parametrize("sets, field, text", [
    (["motion.roll.amplitude=0.1", "motion.roll.omega_ratio=1.0"], "motion.roll", "remove [motion.roll] or [ship]"),
    (["run.solvers=['modal', 'sph']"], "run.solvers", "at most one solver"),
    (["ship.roll_stiffness=100.0"], "ship.roll_stiffness", "must exceed the liquid's heeling stiffness"),
    (["ship.coupling='implicit'"], "ship.coupling", "['split', 'whole']"),
    (["ship.roll_inertia=-1.0"], "ship.roll_inertia", "(0, inf) kg m^2"),
    (["ship.wave_moment.amplitude=nan"], "ship.wave_moment.amplitude", "finite"),
    (["ship.roll_axis=[0.5]"], "ship.roll_axis", "[x0, y0]"),
])
def test_a_ship_scene_refuses_what_it_cannot_run(sets, field, text):
    with pytest.raises(SceneError) as err:
        load_scene("antiroll", sets)
    assert err.value.field == field and text in str(err.value), str(err.value)


def test_a_ship_alone_needs_no_solver_and_sway_may_stay():
    alone = load_scene("antiroll", ["run.solvers=[]"])
    assert alone.run.solvers == () and alone.rolls
    from cosim.master import connections, instances
    assert [i[:2] for i in instances(alone)] == [("ship", "ShipRoll")] and connections(alone) == []
    swayed = load_scene("antiroll", ["motion.sway.amplitude=0.001", "motion.sway.omega=2.0"])
    links = connections(swayed)
    assert ("motion", "sway_acc", "modal", "sway_acc") in links and ("ship", "roll_acc", "modal", "roll_acc") in links
    assert ("modal", "ship_moment", "ship", "tank_moment") in links
    assert ("motion", "roll", "modal", "roll") not in links


@pytest.mark.integration
def test_the_master_couples_ship_and_tank_as_the_in_process_loop(fmus, tmp_path):
    """Gauss-Seidel through the FMUs = cosim.ship_loop step for step; Jacobi within 5% of it (with held
    inputs both are first order, with half-step shifts of opposite sign: they differ by ~ omega dt = 2%,
    measured 3.1%; with linear inputs, the default, 0.028%)."""
    from cosim.master import cosimulate

    scene = load_scene("antiroll", ["run.t_end=20.0"])
    res = cosimulate(scene, fmus, signals_csv=tmp_path / "signals.csv")
    assert res.completed and res.columns[1:5] == ["ship.roll", "ship.roll_rate", "ship.roll_acc", "ship.tank_moment"]
    loop, dt = ShipLoop(scene, roll_ship(scene)), scene.run.comm_step
    roll, moment = [0.0], [0.0]
    for k in range(len(res.time) - 1):
        loop.step(k * dt, dt)
        roll.append(loop.ship.phi)
        moment.append(loop.tank_moment)
    assert np.max(np.abs(res.signal("ship.roll") - roll)) < 1e-12 < np.max(np.abs(roll))
    assert np.max(np.abs(res.signal("ship.tank_moment") - moment)) < 1e-9 * np.max(np.abs(moment))
    jac = cosimulate(load_scene("antiroll", ["run.t_end=20.0", "run.coupling='jacobi'"]), fmus)
    assert np.max(np.abs(jac.signal("ship.roll") - roll)) < 0.05 * np.max(np.abs(roll))


def _steady_roll(scene, ratio, periods=300):
    """Steady roll amplitude [rad] at omega = ratio sqrt(c/I) (the sweep's criterion, studies.rao)."""
    from studies.rao import PointSpec, compute_point

    row, _ = compute_point(PointSpec(scene, "modal", ratio, "none", periods, 5, 1e-3))
    assert row["valid"] and row["steady"], row
    return row["roll_max"]


def test_quasi_static_roll_is_the_wave_moment_over_the_reduced_stiffness():
    """omega_ratio 0.05: roll amplitude A / (c - c_l) within 2%."""
    scene = load_scene("antiroll", ["motion.ramp.duration=60.0"])
    c_eff = scene.ship.roll_stiffness - liquid_roll_stiffness(**scene.liquid)
    amplitude = _steady_roll(scene, 0.05, periods=20)
    exact = scene.ship.wave_moment.amplitude / c_eff
    print(f"MEASURED quasi-static roll / (A/c_eff) - 1 = {amplitude / exact - 1:+.2e} (c_eff = {c_eff:.6g} N m/rad)")
    assert amplitude == pytest.approx(exact, rel=0.02)


def test_the_tuned_tank_halves_the_roll_and_splits_the_resonance(tmp_path):
    """At sqrt(c/I) the modal tank takes >= 50% off the ship's roll; its RAO has
    two peaks, one each side, and the ship alone one, at sqrt(c/I)."""
    from studies.rao import sweep

    scene = load_scene("antiroll", ["output.plots=false"])
    ratios = np.round(np.arange(0.6, 1.41, 0.04), 2)
    rows = {s: sweep(scene, ratios, "up", out_dir=tmp_path / s, solver=s, tol=2e-3, scheduler="serial")
            for s in ("modal", "none")}
    tank, alone = (np.array([r["roll_max"] for r in rows[s]]) for s in ("modal", "none"))
    at1 = int(np.argmin(np.abs(ratios - 1.0)))
    print("MEASURED antiroll RAO (omega_ratio, roll alone, roll with tank):",
          [(float(r), float(a), float(t)) for r, a, t in zip(ratios, alone, tank)])
    assert tank[at1] <= 0.5 * alone[at1]
    # resonance peaks: local maxima above 5 times the roll at sqrt(c/I) (the notch may carry a ripple of
    # its own, the sloshing there being the steepest: 0.00029, 0.00041, 0.00020 rad at 0.98, 1, 1.02)
    peaks = [i for i in range(1, len(ratios) - 1)
             if tank[i] > tank[i - 1] and tank[i] > tank[i + 1] and tank[i] > 5 * tank[at1]]
    assert len(peaks) == 2 and ratios[peaks[0]] < 1.0 < ratios[peaks[1]], peaks
    assert 0.95 < ratios[int(np.argmin(tank))] < 1.05
    assert [i for i in range(1, len(ratios) - 1) if alone[i] > alone[i - 1] and alone[i] > alone[i + 1]] == [at1]


def test_the_energy_of_the_coupled_run_balances():
    """Wave work = ship damping + Keulegan dissipation + stored energy, over 200 s from rest, within 2%."""
    scene = load_scene("antiroll")
    ship = roll_ship(scene)
    loop = ShipLoop(scene, ship)
    s, dt = loop.solver, scene.run.comm_step
    cf, cfg = s.coefs, s.config
    c_l = liquid_roll_stiffness(**scene.liquid)

    def powers(t):
        """wave power, ship damping, liquid dissipation rho D (L/2) h sum c_m beta_m U_m^2 [W] (modal eq. III.8
        times rho D (L/2) h c_m U_m: the Keulegan term)."""
        r = loop.ship.rate
        return np.array([ship.wave_moment(t) * r, ship.damping * r**2,
                         cfg.density * cfg.breadth * cfg.length / 2 * cfg.depth
                         * np.sum(cf.beta * s.U**2 / cf.inv_inertia)])

    work = np.zeros(3)
    for k in range(20000):
        before = powers(k * dt)
        loop.step(k * dt, dt)
        work += 0.5 * dt * (before + powers((k + 1) * dt))
    st = loop.ship
    stored = (0.5 * (ship.inertia + ship.liquid_inertia) * st.rate**2 + 0.5 * (ship.stiffness - c_l) * st.phi**2
              + cfg.density * cfg.breadth * cfg.length / 4 * np.sum(cfg.g * s.H**2 + cfg.depth * s.U**2 / cf.inv_inertia))
    wave, damping, liquid = work
    residual = (wave - damping - liquid - stored) / wave
    print(f"MEASURED energy over 200 s: wave {wave:.5g} J = ship damping {damping:.5g} + liquid {liquid:.5g} "
          f"+ stored {stored:.5g} J; residual {residual:+.2e} of the wave work")
    assert liquid > 5 * damping  # the tank is the ship's main damper at tuning
    assert abs(residual) < 0.02


@pytest.mark.parametrize("ratio, inputs, whole_stable", [(0.2, "linear", True), (0.5, "linear", False),
                                                         (0.5, "hold", True), (2.0, "hold", False),
                                                         (10.0, "linear", False)])
def test_the_split_exchange_is_stable_where_the_whole_moment_is_not(ratio, inputs, whole_stable):
    """Liquid-to-ship inertia ratio r = I_l/I: with the whole moment exchanged
    and held, the roll acceleration's error multiplies by -r per step
    (unstable above r = 1); extrapolated (run.inputs = "linear"), the error
    follows z^2 + 2 r z - r = 0, unstable above r = 1/3. With the frozen
    inertia on the ship side nothing inertial is fed back, at any r (the map
    through the FMUs: docs/ship.md, benchmarks/ship_coupling.py)."""
    i_l = liquid_roll_inertia(**load_scene("antiroll").liquid)
    peaks = {}
    for coupling in ("split", "whole"):
        scene = load_scene("antiroll", [f"ship.roll_inertia={i_l / ratio!r}", "ship.roll_stiffness=400.0",
                                        "ship.roll_damping=1.0", "ship.wave_moment.amplitude=1.0",
                                        f"ship.coupling='{coupling}'", "motion.ramp.duration=1.0",
                                        f"run.inputs='{inputs}'"])
        p = ShipPeriods(scene, scene.ship.natural_frequency, [])
        peaks[coupling] = [p.period()[0][-1, 0] for _ in range(5)]
    assert np.all(np.isfinite(peaks["split"])) and peaks["split"][-1] < 0.05
    if whole_stable:
        assert peaks["whole"][-1] == pytest.approx(peaks["split"][-1], rel=0.05)
    else:
        assert not np.all(np.isfinite(peaks["whole"])) or peaks["whole"][-1] > 100 * peaks["split"][-1]


def test_the_sph_tank_refuses_a_liquid_too_heavy_for_the_exchange():
    """SPH: I_l/I up to 0.5 at steps <= 0.005 s with held inputs or <= 0.002 s
    with linear ones, 0.1 at longer steps (docs/ship.md); the modal tank takes any ratio."""
    i_l = liquid_roll_inertia(**load_scene("antiroll").liquid)
    sph = ["ship.roll_stiffness=400.0", "run.solvers=['sph']"]
    hold = "run.inputs='hold'"
    for ratio, extra, refused in ((0.2, [], True), (0.09, [], False), (0.4, [hold], True),
                                  (0.4, [hold, "run.comm_step=0.005"], False), (0.4, ["run.comm_step=0.005"], True),
                                  (0.4, ["run.comm_step=0.002"], False), (0.6, [hold, "run.comm_step=0.005"], True)):
        sets = [f"ship.roll_inertia={i_l / ratio!r}"] + sph + extra
        if refused:
            with pytest.raises(SceneError, match=r"ship.roll_inertia: .* the exchange holds up to I_l/I = "):
                load_scene("antiroll", sets)
        else:
            assert load_scene("antiroll", sets).run.solvers == ("sph",)
    assert load_scene("antiroll", [f"ship.roll_inertia={i_l / 10!r}", "ship.roll_stiffness=400.0"]).ship


ORDER_RUN = ["run.t_end=8.0", "motion.ramp.duration=2.0"]


@pytest.fixture(scope="module")
def fine_roll(fmus):
    """The roll at 8 s of antiroll at 0.000625 s (linear, Gauss-Seidel): the convergence reference."""
    from cosim.master import cosimulate

    return cosimulate(load_scene("antiroll", ORDER_RUN + ["run.comm_step=0.000625", "run.inputs='linear'"]),
                      fmus).signal("ship.roll")[-1]


@pytest.mark.integration
@pytest.mark.parametrize("inputs, coupling, order", [("hold", "jacobi", 0.9), ("linear", "gauss-seidel", 1.8),
                                                      ("linear", "jacobi", 1.8)])
def test_the_ship_loop_converges_at_its_order(fmus, fine_roll, inputs, coupling, order):
    """ShipRoll and the modal tank through the FMUs, antiroll over 8 s, roll at
    8 s against a run at 0.000625 s (linear, Gauss-Seidel), over four
    halvings of the step from 0.08 s. Measured: held Jacobi 1.06, 1.03, 1.02;
    linear 2.02, 2.02, 2.01 (Gauss-Seidel) and 2.01 (Jacobi). Held
    Gauss-Seidel is second order here too (2.00, 2.00, 1.98): the ship lags by
    the step it holds the moment, the tank leads by the step it holds the
    roll, and the two half-step shifts cancel."""
    from cosim.master import cosimulate

    ref, steps = fine_roll, (0.08, 0.04, 0.02, 0.01)
    errs = [abs(cosimulate(load_scene("antiroll", ORDER_RUN + [f"run.comm_step={h}", f"run.inputs='{inputs}'",
                                                           f"run.coupling='{coupling}'"]), fmus).signal("ship.roll")[-1]
                - ref) for h in steps]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print(f"MEASURED ship loop ({inputs}, {coupling}) errors", dict(zip(steps, errs)), "orders", orders)
    assert np.all(orders > order)


def test_the_in_process_loop_follows_linear_inputs_as_the_master(fmus):
    """run.inputs = 'linear' under Gauss-Seidel: cosim.ship_loop = the FMUs, to round-off."""
    from cosim.master import cosimulate

    scene = load_scene("antiroll", ["run.t_end=10.0", "run.inputs='linear'"])
    res = cosimulate(scene, fmus)
    loop, dt = ShipLoop(scene, roll_ship(scene)), scene.run.comm_step
    roll = [0.0]
    for k in range(len(res.time) - 1):
        loop.step(k * dt, dt)
        roll.append(loop.ship.phi)
    assert np.max(np.abs(res.signal("ship.roll") - roll)) < 1e-12 < np.max(np.abs(roll))


@pytest.mark.slow
@pytest.mark.integration
def test_the_sph_tank_damps_the_roll_where_the_modal_tank_breaks(fmus):
    """antiroll at sqrt(c/I) with a wave moment of 4 N m: the liquid breaks
    against the wall, so the modal tank flags it (steepness, at 55 s) and
    stops, and the SPH tank (h/dx = 4, 45 s) takes at least 50% off the roll of the ship
    alone (issue 12; measured at h/dx = 5 over 120 s: 93.9% at the rule's c0 = 25 sqrt(g_max h),
    benchmarks/antiroll_sph.py). The last 5 periods of the run are compared
    with A / (b omega), the ship alone's steady roll at resonance."""
    from cosim.master import cosimulate

    sets = ["ship.wave_moment.amplitude=4.0", "sph.resolution=4"]
    modal = cosimulate(load_scene("antiroll", sets + ["run.t_end=60.0"]), fmus, notify=lambda line: None)
    assert not modal.completed and "steepness" in modal.flags[0].reason
    scene = load_scene("antiroll", sets + ["run.t_end=45.0", "run.solvers=['sph']"])
    sph = cosimulate(scene, fmus)
    assert sph.completed, sph.message
    period = 2 * np.pi / scene.ship.wave_moment.omega
    last = sph.time >= sph.time[-1] - 5 * period
    roll = np.ptp(sph.signal("ship.roll")[last]) / 2
    alone = scene.ship.wave_moment.amplitude / (scene.ship.roll_damping * scene.ship.wave_moment.omega)
    eta = sph.signal("sph.eta_100")[last].max() / scene.fluid.depth
    print(f"MEASURED SPH tank at A = 4 N m: roll {roll:.4g} rad against {alone:.4g} alone "
          f"({1 - roll / alone:.1%} less), eta/h at the wall up to {eta:.2f}; modal flagged at "
          f"t = {modal.flags[0].time:.4g} s")
    assert roll <= 0.5 * alone and eta > 0.25


@pytest.mark.integration
def test_an_interrupted_ship_run_resumes_to_the_same_signals(fmus, tmp_path):
    """antiroll (linear inputs: the FMUs keep their previous inputs in their
    state), stopped at t = 4.37 s and resumed from its checkpoint: signals.csv
    equal to an uninterrupted run's, bit for bit."""
    from cosim.master import cosimulate

    scene = load_scene("antiroll", ["run.t_end=10.0", "run.checkpoint_interval=2.0"])
    cosimulate(scene, fmus, signals_csv=tmp_path / "whole.csv")
    polls = iter(range(1, 10**6))
    first = cosimulate(scene, fmus, signals_csv=tmp_path / "signals.csv", should_stop=lambda: next(polls) == 437)
    again = cosimulate(scene, fmus, signals_csv=tmp_path / "signals.csv", resume=True)
    assert not first.completed and again.completed and again.resumed_at == pytest.approx(4.37)
    assert (tmp_path / "signals.csv").read_text() == (tmp_path / "whole.csv").read_text()


def test_comparison_gives_the_steady_roll_over_its_window(tmp_path):
    """comparison.json's ship.roll_rad is the roll after the transient (the comparison window, named), not over
    the whole run: the ship alone in a harmonic moment from rest reaches A / |c - I w^2 + i b w|."""
    import math

    from cosim.compare import compare_run
    from cosim.master import cosimulate
    from fmus.build import build_fmus

    scene = load_scene("antiroll", ["run.solvers=[]", "run.t_end=120", "ship.wave_moment.omega_ratio=0.8"])
    fmus = build_fmus(tmp_path, ["ShipRoll"])
    report = compare_run(scene, cosimulate(scene, fmus))["ship"]
    s, w = scene.ship, scene.ship.wave_moment.omega
    steady = s.wave_moment.amplitude / abs(s.roll_stiffness - s.roll_inertia * w**2 + 1j * s.roll_damping * w)
    assert report["roll_window_s"] == [60.0, 120.0] and report["significant_window_s"][0] >= 6.0
    assert abs(report["roll_rad"]["amplitude"] / steady - 1) < 0.005  # the ship model's bound (tests above)
    assert math.isclose(report["significant_roll_rad"], 2 * report["roll_rad"]["rms"], rel_tol=0.05)
