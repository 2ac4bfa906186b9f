"""modal_core/: Galerkin sums, linear frequencies, damping, forced response,
quasi-static tilt, mass and loads (DESIGN section 4, paper III.3-III.9, II.2)."""

import numpy as np
import pytest
from conftest import LR1, LR2

from modal_core import ModalCoefficients, ModalConfig, ModalSolver, keulegan_beta, omega_boussinesq, omega_potential, solve_reference
from modal_core.observe import DRY_BED, TOO_STEEP, liquid_loads
from modal_core.rhs import quadratic_sums
from modal_core.sweep import ModalPeriods
from motion import G, Harmonic, Motion, MotionConfig


def report(name, **values):
    print("MEASURED", name, " ".join(f"{k}={v:.6g}" for k, v in values.items()))


def series(coef, x, k, kind):
    n = np.arange(1, coef.size + 1)[:, None]
    f = np.cos if kind == "cos" else np.sin
    return (coef[:, None] * f(n * k * x[None, :])).sum(0)


def test_galerkin_sums_match_quadrature(rng):
    """Projections of (eta u)_x on cos(m k x) and of u u_x on sin(m k x), by
    quadrature of the products on 4096 uniform points (exact for these
    trigonometric polynomials of degree <= 2N), equal the convolution sums.
    Tolerance 1e-12 relative: round-off only."""
    L, N = 1.3, 12
    k = np.pi / L
    H, U = rng.normal(size=N), rng.normal(size=N)
    conv_h, conv_u = np.zeros(N), np.zeros(N)
    quadratic_sums(H, U, conv_h, conv_u)
    x = (np.arange(8192) + 0.5) * (2 * L / 8192)  # full period 2L of the even/odd extensions
    n = np.arange(1, N + 1)
    eta, u = series(H, x, k, "cos"), series(U, x, k, "sin")
    eta_x, u_x = series(-n * k * H, x, k, "sin"), series(n * k * U, x, k, "cos")
    for m in range(1, N + 1):
        proj_h = np.mean((eta_x * u + eta * u_x) * np.cos(m * k * x)) * 2
        proj_u = np.mean(u * u_x * np.sin(m * k * x)) * 2
        scale = np.abs(H).max() * np.abs(U).max() * m * k * N
        assert proj_h == pytest.approx(0.5 * m * k * conv_h[m - 1], abs=1e-12 * scale)
        assert proj_u == pytest.approx(0.25 * m * k * conv_u[m - 1], abs=1e-12 * scale)


def free_oscillation(cfg, mode, amp, periods):
    """Release mode `mode` from rest (H = amp, U = 0) in still water; return t, H_mode(t)."""
    y0 = np.zeros(2 * cfg.modes)
    y0[mode - 1] = amp
    s = ModalSolver(cfg, y0)
    w = omega_boussinesq(mode, cfg.length, cfg.depth)
    dt = 2 * np.pi / w / 200
    n = int(periods * 200)
    still = np.zeros(9)
    out = np.empty(n + 1)
    out[0] = s.H[mode - 1]
    for i in range(n):
        s.advance(i * dt, dt, still)
        out[i + 1] = s.H[mode - 1]
    return dt * np.arange(n + 1), out


def zero_crossing_frequency(t, x):
    i = np.where(np.sign(x[:-1]) != np.sign(x[1:]))[0]
    tc = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])
    return np.pi / np.mean(np.diff(tc))


@pytest.mark.parametrize("case,name", [(LR1, "lr1"), (LR2, "lr2")])
def test_linear_natural_frequencies(case, name):
    """Frequencies of free oscillations of modes 1..5 (amplitude 1e-6 h, inviscid):
    - against the Boussinesq formula g h (mk)^2/(1 + (mkh)^2/3): 1e-4 relative
      (RK4 phase error (w dt)^4/120 < 1e-8 at 200 steps a period, plus the
      zero-crossing interpolation);
    - against potential flow g m k tanh(mkh): the measured difference equals the
      model's known dispersion error to within the same 1e-4."""
    cfg = ModalConfig(**{**case, "viscosity": 0.0}, modes=16)
    for m in range(1, 6):
        t, h = free_oscillation(cfg, m, 1e-6 * cfg.depth, 20)
        w = zero_crossing_frequency(t, h)
        wb = omega_boussinesq(m, cfg.length, cfg.depth)
        wp = omega_potential(m, cfg.length, cfg.depth)
        report(f"{name} omega_{m}", measured=w, boussinesq=wb, potential=wp,
               err_vs_boussinesq=w / wb - 1, err_vs_potential=w / wp - 1)
        assert w == pytest.approx(wb, rel=1e-4)
        assert w / wp - 1 == pytest.approx(wb / wp - 1, abs=1e-4)
    assert abs(omega_potential(1, LR1["length"], LR1["depth"]) - 2.04) < 0.005  # paper III.C: 2.04 1/s


def test_free_decay_of_mode_one_at_half_beta():
    """Mode 1 of lr1 with Keulegan damping (II.2) decays as exp(-beta_1 t/2)
    (DESIGN section 4). Fitted over 40 periods from the peaks; tolerance 1%
    relative (the fit of a slowly decaying envelope; RK4 adds < 1e-6)."""
    cfg = ModalConfig(**LR1, modes=16)
    t, h = free_oscillation(cfg, 1, 1e-6 * cfg.depth, 40)
    peaks = np.where((h[1:-1] > h[:-2]) & (h[1:-1] > h[2:]))[0] + 1
    rate = -np.polyfit(t[peaks], np.log(h[peaks]), 1)[0]
    beta1 = keulegan_beta(1, cfg.length, cfg.breadth, cfg.depth, cfg.viscosity)
    report("lr1 decay", measured_rate=rate, half_beta1=beta1 / 2, rel_err=rate / (beta1 / 2) - 1)
    assert rate == pytest.approx(beta1 / 2, rel=1e-2)


def potential_wall_response(L, h, A, w, beta, nmax, g=G):
    """Amplitude of eta(0, t) for sway A sin(w t) by linear potential flow
    (DESIGN section 7), modes up to nmax, with w_n^2 - w^2 -> w_n^2 - w^2 + i w beta_n."""
    n = np.arange(1, nmax + 1, 2)
    wn = omega_potential(n, L, h)
    terms = n**-2.0 * wn**2 / (wn**2 - w**2 + 1j * w * beta[n - 1])
    return abs(4 * L * A * w**2 / (g * np.pi**2) * terms.sum())


@pytest.mark.parametrize("ratio", [0.3, 0.5, 0.8, 1.25, 1.5, 1.75])
def test_small_forced_sway_matches_potential_flow(ratio):
    """Steady response at the walls to sway A/L = 1e-5 away from resonance
    against the potential-flow formula summed over the same N = 32 modes.
    Tolerance 1%: the Boussinesq-potential dispersion difference of modes 3..31
    (<1% in frequency for lr1), the residual ramp transient and the nonlinear
    terms (relative A/h ~ 2e-4). Near w/w_r = 2 the mode sum nearly cancels
    (the wall response passes through zero), so no relative error is defined there."""
    cfg = ModalConfig(**LR1, modes=32)
    wr = omega_potential(1, cfg.length, cfg.depth)
    A = 1e-5 * cfg.length
    w = ratio * wr
    period = 2 * np.pi / w
    mot = MotionConfig(sway=Harmonic(A, w), ramp_duration=20 * period)
    periods = ModalPeriods(cfg, mot, w, [0.0, cfg.length])
    ext = np.array([periods.period()[0] for _ in range(40)])[-10:]  # extremes over the last 10 of 40 periods
    beta = ModalCoefficients(cfg).beta
    expected = potential_wall_response(cfg.length, cfg.depth, A, w, beta, cfg.modes)
    left = 0.5 * (ext[:, 0, 0].max() - ext[:, 0, 1].min())
    right = 0.5 * (ext[:, 1, 0].max() - ext[:, 1, 1].min())
    report(f"forced sway ratio {ratio}", eta0_amp=left, etaL_amp=right, potential=expected,
           rel_err=left / expected - 1)
    assert left == pytest.approx(expected, rel=1e-2)
    assert right == pytest.approx(expected, rel=1e-2)


def test_quasi_static_tilt_and_loads_of_a_slow_sway():
    """Sway at w = 0.05 w_1: eta follows (F1/g)(x - L/2) and force_x = -m sway_acc.
    Tolerance: dynamic correction (w/w_1)^2 = 0.25% of the tilt plus the cosine
    series truncation at the walls, 4/(pi^2 N) of the wall value (N = 64: 0.6%)."""
    cfg = ModalConfig(**LR1, modes=64, dt=0.01)
    wr = omega_potential(1, cfg.length, cfg.depth)
    w = 0.05 * wr
    A = 0.01
    motion = Motion(MotionConfig(sway=Harmonic(A, w), ramp_duration=2 * np.pi / w))
    s = ModalSolver(cfg)
    dt = 0.01
    t_peak = 2 * np.pi / w * 1.75  # sway_acc extreme: sin(w t) = -1 after the ramp
    n = int(round(t_peak / dt))
    for i in range(n):
        s.advance(i * dt, dt, motion(i * dt))
    kin = motion(n * dt)
    F1 = -kin[2]
    x = np.linspace(0, cfg.length, 9)
    eta = s.elevation(x)
    tilt = F1 / G * (x - cfg.length / 2)
    wall = abs(F1 / G * cfg.length / 2)
    tol = (0.05**2) * wall + 4 / (np.pi**2 * cfg.modes) * wall
    report("quasi-static tilt", max_err_over_wall_value=np.abs(eta - tilt).max() / wall, bound=tol / wall)
    assert np.abs(eta - tilt).max() < tol
    fx, fy, _ = s.loads(kin)
    mass = cfg.density * cfg.length * cfg.depth * cfg.breadth
    report("slow sway load", force_x=fx, minus_m_sway_acc=-mass * kin[2], rel_err=fx / (-mass * kin[2]) - 1)
    assert fx == pytest.approx(-mass * kin[2], rel=0.05**2 + 4 / (np.pi**2 * cfg.modes))
    assert fy == pytest.approx(-mass * G, rel=1e-12)


def tilted_state(cfg, theta):
    """Static equilibrium under a constant tilt: U = 0, F2 m k H_m = M_m F1 (exact for the nonlinear system)."""
    c = ModalCoefficients(cfg)
    F1, F2 = -G * np.sin(theta), -G * np.cos(theta)
    return c.M * F1 / (F2 * c.mk), F1, F2, c


def test_static_tilt_is_an_exact_equilibrium_and_its_loads():
    """Under a constant tilt theta the state U = 0, H_m = M_m F1/(F2 m k) has zero
    time derivative (to round-off), eta = -tan(theta)(x - L/2) up to the series
    truncation, its integral is zero, and the loads are the weight in tank axes:
    force_x = -m g sin(theta) (theta counter-clockwise, DESIGN section 3),
    force_y = -m g cos(theta), and the moment of the weight of the tilted layer
    about r0. Tolerance 4/(pi^2 N) relative (wall truncation, N = 256)."""
    cfg = ModalConfig(**LR1, modes=256, axis=(0.4, 0.02))
    theta = 0.01
    H, F1, F2, c = tilted_state(cfg, theta)
    s = ModalSolver(cfg, np.concatenate([H, np.zeros(cfg.modes)]))
    s.advance(0.0, 0.5, np.array([0, 0, 0, 0, 0, 0, theta, 0, 0.0]))
    assert np.abs(s.H - H).max() < 1e-12 * np.abs(H).max()
    xq = (np.arange(20000) + 0.5) * cfg.length / 20000
    eta = s.elevation(xq)
    assert abs(eta.mean()) < 1e-12 * np.abs(eta).max()  # III.5, integral of eta = 0
    tol = 4 / (np.pi**2 * cfg.modes)
    mass = cfg.density * cfg.length * cfg.depth * cfg.breadth
    fx, fy, mom = liquid_loads(s.H, F2, c)
    assert fx == pytest.approx(-mass * G * np.sin(theta), rel=tol)
    assert fy == pytest.approx(-mass * G * np.cos(theta), rel=1e-12)
    # moment of the body force over the layer 0 < y < h - tan(theta)(x - L/2), exact linear surface
    x0, y0 = cfg.axis
    d = cfg.depth - np.tan(theta) * (xq - cfg.length / 2)
    dx = cfg.length / xq.size
    m_exact = cfg.density * cfg.breadth * np.sum(((xq - x0) * F2 * d - F1 * (d**2 / 2 - y0 * d)) * dx)
    report("static tilt loads", fx_rel_err=fx / (-mass * G * np.sin(theta)) - 1, moment=mom,
           moment_exact=m_exact, moment_rel_err=mom / m_exact - 1)
    assert mom == pytest.approx(m_exact, rel=tol)


def test_rk4_converges_to_the_reference_at_fourth_order():
    """The fixed-step path with exact stage forcing (sweep kernel) against DOP853
    (rtol 1e-10): halving the step divides the error by ~16 (order > 3.5)."""
    cfg = ModalConfig(**LR1, modes=16)
    wr = omega_potential(1, cfg.length, cfg.depth)
    mot = MotionConfig(sway=Harmonic(0.002, 0.9 * wr), ramp_duration=3.0)
    T = 2 * np.pi / (0.9 * wr)
    ref = solve_reference(cfg, Motion(mot), [0.0, 5 * T])[-1]
    errs = []
    for spp in (40, 80):
        c = ModalConfig(**LR1, modes=16, dt=T / spp)
        y = np.zeros(32)
        from modal_core import sweep as sw
        from motion.kinematics import flat_params
        cc = ModalCoefficients(c)
        params, breaks, mcoefs = flat_params(mot)
        ext = np.zeros((1, 2))
        sw.integrate_forced(y, 0.0, T / spp, 5 * spp, 0, spp, params, breaks, mcoefs, G, np.zeros(1),
                            c.depth, c.length, cc.k, cc.mk, cc.M, cc.inv_inertia, cc.beta, 1.0,
                            np.zeros((6, 32)), sw.sums_work(16, "direct"), ext, np.zeros((1, 0)))
        errs.append(np.abs(y - ref).max())
    order = np.log2(errs[0] / errs[1])
    report("rk4 order", err_40=errs[0], err_80=errs[1], order=order)
    assert order > 3.5


def test_validity_monitor_flags_dry_bed_and_steepness():
    cfg = ModalConfig(**LR1, modes=8, steepness_limit=0.2)
    y = np.zeros(16)
    y[0] = 1.5 * cfg.depth  # eta(L) = -1.5 h: dry bed
    v = ModalSolver(cfg, y).validity()
    assert v.code == DRY_BED and not v.ok and "dry bed" in v.reason
    y[0] = 0.0
    y[7] = 0.01  # mode 8: slope 8 k 0.01 = 0.21 > 0.2
    assert ModalSolver(cfg, y).validity().code == TOO_STEEP
    y[7] = 0.005
    assert ModalSolver(cfg, y).validity().ok
    y[3] = np.nan
    assert "not finite" in ModalSolver(cfg, y).validity().reason


@pytest.mark.parametrize("modes", [1, 2, 5, 32, 129])
def test_fft_sums_equal_the_direct_sums(modes):
    """The pseudo-spectral sums are exact for Q > 3N (no aliasing onto modes
    1..N): equal to the direct O(N^2) sums to round-off (1e-13 of their size)."""
    from modal_core.rhs import quadratic_sums, quadratic_sums_fft, sums_work

    rng = np.random.default_rng(modes)
    H, U = rng.normal(size=modes), rng.normal(size=modes)
    direct, fft = (np.zeros(modes), np.zeros(modes)), (np.zeros(modes), np.zeros(modes))
    quadratic_sums(H, U, *direct)
    quadratic_sums_fft(H, U, *fft, sums_work(modes, "fft"))
    scale = np.abs(H).max() * np.abs(U).max() * modes
    for d, f in zip(direct, fft):
        assert np.abs(d - f).max() < 1e-13 * scale


def test_auto_sums_switch_to_fft_for_many_modes():
    from modal_core.rhs import FFT_FROM, sums_work

    assert sums_work(FFT_FROM - 1).shape[1] == 0 and sums_work(FFT_FROM).shape[1] > 3 * FFT_FROM
    assert sums_work(8, "fft").shape[1] == 32 and sums_work(FFT_FROM, "direct").shape[1] == 0

