"""sph_core validation: still water, a free standing wave, a dam break against
Martin & Moyce (1952), and sway of lr1 against the modal system (slow)."""

from pathlib import Path

import numpy as np
import pytest

from modal_core import ModalSolver
from motion import G, Motion
from scene import load_scene
from scene.solvers import modal_config, sph_config
from sph_core import SPHConfig, SPHSolver

pytestmark = pytest.mark.slow
DATA = Path(__file__).parent / "data"


def report(name, **values):
    print("MEASURED", name, " ".join(f"{k}={v:.6g}" for k, v in values.items()))


def test_still_water_stays_still():
    """Scene `still` for 5 s at h/dx = 12, after the scene's default 0.5 s of
    damped settling. Issue tolerances: bottom pressure within 1% of rho g h
    away from the walls, speeds below 1% of sqrt(g h), probe elevations at
    x/L = 0.5, 0.95, 0.99 and 1 below 1% of h, no particle lost or outside."""
    scene = load_scene("still", ["sph.resolution=12"])
    cfg = sph_config(scene)
    L, h = cfg.length, cfg.depth
    s = SPHSolver(cfg, [0.5 * L, 0.95 * L, 0.99 * L, L])
    n0 = s.nf
    eta_max = np.zeros(4)
    speed_start, speed_after = 0.0, 0.0
    for k in range(500):
        s.advance(k * 0.01, 0.01, np.zeros(9))
        if k % 25 == 24:
            eta_max = np.maximum(eta_max, np.abs(s.elevations()))
        v = np.hypot(s.S[2], s.S[3]).max()
        if s.t <= 0.5:
            speed_start = max(speed_start, v)
        else:
            speed_after = max(speed_after, v)
    # bottom pressure: the bottom row of particles, extrapolated hydrostatically to y = 0
    x, y, p = s.S[0], s.S[1], s.c0**2 * (s.S[4] - cfg.density)
    row = (y < cfg.dx) & (x > 0.1 * L) & (x < 0.9 * L)
    p_bottom = p[row] + cfg.density * G * y[row]
    err_p = np.abs(p_bottom / (cfg.density * G * h) - 1).max()
    c = np.sqrt(G * h)
    report("still water", bottom_pressure_max_rel_err=err_p, speed_start_over_c=speed_start / c,
           speed_after_over_c=speed_after / c, eta_050=eta_max[0] / h, eta_095=eta_max[1] / h,
           eta_099=eta_max[2] / h, eta_100=eta_max[3] / h)
    assert s.nf == n0
    assert err_p < 0.01
    assert max(speed_start, speed_after) < 0.01 * c
    assert np.all(eta_max < 0.01 * h)


def test_standing_wave_frequency_and_decay():
    """Mode 1 of a tank L = 0.2 m, h = 0.1 m (kh = pi/2) at h/dx = 20, started
    from the linear velocity field of a standing wave of amplitude 0.05 h.
    Frequency within 2% of linear theory sqrt(g k tanh(k h)) (issue tolerance);
    the amplitude decays at beta_sph/2 = 2 nu_sph k^2 (paper II, after Antuono
    et al. 2011, free-slip walls) within 25%: the bulk viscosity is the
    scheme's own, the density diffusion and the walls add or take a little."""
    L, h, a, nu = 0.2, 0.1, 0.005, 2.0e-4
    cfg = SPHConfig(length=L, height=0.16, depth=h, breadth=0.1, nu_sph=nu, resolution=20)
    k = np.pi / L
    w = np.sqrt(G * k * np.tanh(k * h))
    s = SPHSolver(cfg, [L])
    x, y = s.S[0], s.S[1]
    s.S[2] = a * w * np.cosh(k * y) / np.sinh(k * h) * np.sin(k * x)   # eta = a cos(kx) sin(w t) at t = 0+
    s.S[3] = -a * w * np.sinh(k * y) / np.sinh(k * h) * np.cos(k * x)
    dt = 0.005
    n = int(6 * 2 * np.pi / w / dt)
    eta = np.empty(n)
    for i in range(n):
        s.advance(i * dt, dt, np.zeros(9))
        eta[i] = s.elevations()[0]
    t = dt * (np.arange(n) + 1)
    zc = np.where(np.sign(eta[:-1]) != np.sign(eta[1:]))[0]
    tc = t[zc] - eta[zc] * dt / (eta[zc + 1] - eta[zc])
    w_sph = np.pi / np.mean(np.diff(tc))
    peaks = [np.abs(eta[(t >= t0) & (t < t1)]).max() for t0, t1 in zip(tc[:-1], tc[1:])]
    rate = -np.polyfit(0.5 * (tc[:-1] + tc[1:]), np.log(peaks), 1)[0]
    report("standing wave", omega_sph=w_sph, omega_linear=w, rel_err=w_sph / w - 1,
           decay_rate=rate, two_nu_k2=2 * nu * k**2, first_amplitude_over_a=peaks[0] / a)
    assert w_sph == pytest.approx(w, rel=0.02)
    assert rate == pytest.approx(2 * nu * k**2, rel=0.25)


def test_dam_break_front_against_martin_and_moyce():
    """Column a x 2a (a = 2.25 in, n^2 = 2) released at t = 0, 40 particles over
    its height. Front: the largest x of the fluid particles. Against Martin & Moyce
    (1952, mm_data_2.dat) over T = t sqrt(2 g/a) < 3.5 (before the front nears the
    far wall): mean relative error within 15% (the measured release in the
    experiment lags a numerical instantaneous release; SPH fronts of this
    scheme are known to run ~10% ahead)."""
    a = 2.25 * 0.0254
    cfg = SPHConfig(length=8 * a, height=3 * a, depth=2 * a, breadth=0.1, nu_sph=0.0, resolution=40,
                    block_width=a, block_height=2 * a)
    s = SPHSolver(cfg)
    exp = np.loadtxt(DATA / "mm_data_2.dat")
    exp = exp[exp[:, 0] < 3.5]
    scale = np.sqrt(2 * G / a)
    T, Z = [], []
    dt = 0.002
    for i in range(int(3.6 / scale / dt)):
        s.advance(i * dt, dt, np.zeros(9))
        T.append((i + 1) * dt * scale)
        Z.append(s.S[0].max() / a)
    z_sph = np.interp(exp[:, 0], T, Z)
    rel = (z_sph - exp[:, 1]) / exp[:, 1]
    report("dam break front", mean_rel_err=np.mean(rel), max_rel_err=np.abs(rel).max(),
           particles=s.nf)
    assert np.abs(np.mean(rel)) < 0.15


def test_lr1_sway_matches_the_modal_system_in_the_linear_regime():
    """lr1 at omega/omega_r = 0.8 (A/h = 0.065, non-breaking), h/dx = 10, 6 s
    ramp then 2 periods: SPH and modal probe at x/L = 0.95 agree in amplitude
    within 15% and in phase within 0.05 periods (issue tolerances), from a fit
    at the forcing frequency over the 2 periods after the ramp."""
    scene = load_scene("lr1", ["motion.sway.omega_ratio=0.8", "sph.resolution=10"])
    motion = Motion(scene.motion_config())
    w = scene.motion.sway.omega
    period = 2 * np.pi / w
    t_end = scene.motion.ramp_duration + 2 * period
    sph = SPHSolver(sph_config(scene), [0.95 * scene.tank.length])
    modal = ModalSolver(modal_config(scene))
    dt = 0.01
    n = int(t_end / dt)
    a, b = np.empty(n), np.empty(n)
    for i in range(n):
        kin = motion(i * dt)
        sph.advance(i * dt, dt, kin)
        modal.advance(i * dt, dt, kin)
        a[i] = modal.elevation([0.95 * scene.tank.length])[0]
        b[i] = sph.elevations()[0]
    t = dt * (np.arange(n) + 1)
    sel = t > scene.motion.ramp_duration
    from cosim.compare import harmonic_fit
    amp_m, ph_m = harmonic_fit(t[sel], a[sel], w)
    amp_s, ph_s = harmonic_fit(t[sel], b[sel], w)
    dphase = ((ph_s - ph_m) / (2 * np.pi) + 0.5) % 1.0 - 0.5
    report("lr1 sway 0.8", amp_modal=amp_m, amp_sph=amp_s, amp_ratio=amp_s / amp_m, phase_periods=dphase)
    assert amp_s == pytest.approx(amp_m, rel=0.15)
    assert abs(dphase) < 0.05
