"""Measurements behind the SPH defaults and the dam-break pressure.

1. Free standing wave (L = 0.2 m, h = 0.1 m, h/dx = 20, amplitude 0.05 h), for
   eps/dx in {1.5, 2} and CFL in {0.5, 1, 1.5, 2}: frequency error against
   linear theory, decay rate, wall time.
2. Dam break of Lobovsky et al. (2014): column 0.6 m x 0.3 m in a 1.61 m tank,
   pressure at the probe (1.61 m, 3 mm) against lobovsky_exp_data_p1.dat:
   impact time, peak and the mean over the plateau after the impact. The data
   file's header gives T = t sqrt(2 g/H); the impact times agree only with
   T = t sqrt(g/H), so both readings are reported.

Writes benchmarks/results/sph_validation.json. Not a test: figures only."""

import sys
import time
from pathlib import Path

import numpy as np

from common import write_results
from sph_core import SPHConfig, SPHFailure, SPHSolver

G = 9.81
DATA = Path(__file__).parent.parent / "tests" / "data"


def standing_wave(eps_over_dx, cfl, periods=5):
    L, h, a, nu = 0.2, 0.1, 0.005, 2.0e-4
    cfg = SPHConfig(length=L, height=0.16, depth=h, breadth=0.1, nu_sph=nu, resolution=20,
                    eps_over_dx=eps_over_dx, cfl=cfl)
    k = np.pi / L
    w = np.sqrt(G * k * np.tanh(k * h))
    s = SPHSolver(cfg, [L])
    x, y = s.S[0], s.S[1]
    s.S[2] = a * w * np.cosh(k * y) / np.sinh(k * h) * np.sin(k * x)
    s.S[3] = -a * w * np.sinh(k * y) / np.sinh(k * h) * np.cos(k * x)
    dt = 0.005
    n = int(periods * 2 * np.pi / w / dt)
    eta = np.empty(n)
    t0 = time.perf_counter()
    try:
        for i in range(n):
            s.advance(i * dt, dt, np.zeros(9))
            eta[i] = s.elevations()[0]
    except SPHFailure as exc:
        return {"eps_over_dx": eps_over_dx, "cfl": cfl, "failed": str(exc)}
    wall = time.perf_counter() - t0
    t = dt * (np.arange(n) + 1)
    zc = np.where(np.sign(eta[:-1]) != np.sign(eta[1:]))[0]
    tc = t[zc] - eta[zc] * dt / (eta[zc + 1] - eta[zc])
    w_sph = np.pi / np.mean(np.diff(tc))
    peaks = [np.abs(eta[(t >= t0_) & (t < t1_)]).max() for t0_, t1_ in zip(tc[:-1], tc[1:])]
    rate = -np.polyfit(0.5 * (tc[:-1] + tc[1:]), np.log(peaks), 1)[0]
    return {"eps_over_dx": eps_over_dx, "cfl": cfl, "omega_rel_err": w_sph / w - 1, "decay_rate": rate,
            "two_nu_k2": 2 * nu * k**2, "wall_s": wall, "dt": s.dt}


def lobovsky(resolution=20):
    H = 0.3
    cfg = SPHConfig(length=1.61, height=0.6, depth=H, breadth=0.15, nu_sph=0.0, resolution=resolution,
                    block_width=0.6, block_height=H)
    s = SPHSolver(cfg)
    exp = np.loadtxt(DATA / "lobovsky_exp_data_p1.dat")
    scale = np.sqrt(2 * G / H)
    dt = 0.002
    T, P = [], []
    t0 = time.perf_counter()
    for i in range(int(6.0 / scale / dt)):
        s.advance(i * dt, dt, np.zeros(9))
        T.append((i + 1) * dt * scale)
        P.append(s.pressures([1.61 - 0.5 * s.lattice.dx_x], [0.003])[0] / (1000 * G * H))
    T, P = np.array(T), np.array(P)
    hit = lambda tt, pp: float(tt[np.argmax(pp > 0.2)])  # noqa: E731
    out = {"resolution": resolution, "particles": s.nf, "wall_s": time.perf_counter() - t0,
           "impact_T_exp": hit(exp[:, 0], exp[:, 1]), "peak_sph": float(P.max()),
           "peak_exp": float(exp[:, 1].max())}
    for name, Ts in (("sqrt_2g_over_H", T), ("sqrt_g_over_H", T / np.sqrt(2.0))):
        t_hit = hit(Ts, P)
        window = lambda tt, t0: (tt > t0 + 0.3) & (tt < t0 + 2.0)  # noqa: E731  after the impact spike
        e_hit = out["impact_T_exp"]
        out[name] = {"impact_T_sph": t_hit,
                     "plateau_sph": float(np.mean(P[window(Ts, t_hit)])),
                     "plateau_exp": float(np.mean(exp[window(exp[:, 0], e_hit), 1]))}
    return out


def main():
    out = {"standing_wave": [], "lobovsky": None}
    for eod in (() if "--lobovsky" in sys.argv else (2.0, 1.5)):
        for cfl in (0.5, 1.0, 1.5, 2.0):
            r = standing_wave(eod, cfl)
            out["standing_wave"].append(r)
            print(r)
    out["lobovsky"] = lobovsky()
    print(out["lobovsky"])
    write_results("sph_validation", out)


if __name__ == "__main__":
    main()
