"""Direct O(N^2) against FFT O(N log N) quadratic sums of the modal system
(issue 5, item 1): cost of one right-hand side at N modes, the N where the
two cross (modal_core.rhs.FFT_FROM is set from it), and the largest
difference of a whole lr1 run (ramp + 4 periods at omega/omega_r = 0.9)
between the two (round-off).
    python benchmarks/modal_sums.py [--quick]
Writes benchmarks/results/modal_sums.json. Figures only."""

import sys
import time

import numpy as np

from common import write_results
from modal_core import ModalConfig, ModalSolver
from modal_core.coefficients import ModalCoefficients
from modal_core.rhs import rhs, sums_work
from motion import Motion
from scene import load_scene
from scene.solvers import modal_config


def rhs_cost(modes: int, sums: str, repeats: int) -> float:
    """Seconds per right-hand side (fastest of 5 batches)."""
    scene = load_scene("lr1")
    cfg = modal_config(scene)
    c = ModalCoefficients(ModalConfig(**{**cfg.__dict__, "modes": modes}))
    y = np.random.default_rng(0).normal(scale=1e-3, size=2 * modes)
    out, work, fw = np.zeros(2 * modes), np.zeros(2 * modes), sums_work(modes, sums)
    args = (y, 0.1, -9.81, cfg.depth, c.mk, c.M, c.inv_inertia, c.beta, out, work, fw)
    rhs(*args)
    best = np.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeats):
            rhs(*args)
        best = min(best, (time.perf_counter() - t0) / repeats)
    return best


def run_difference(modes: int) -> dict:
    """max |eta_direct - eta_fft| at x/L = 0.95 over an lr1 run."""
    scene = load_scene("lr1", ["motion.sway.omega_ratio=0.9", f"modal.modes={modes}"])
    motion = Motion(scene.motion_config())
    t_end = scene.motion.ramp_duration + 4 * 2 * np.pi / scene.motion.sway.omega
    out = {}
    for sums in ("direct", "fft"):
        s = ModalSolver(ModalConfig(**{**modal_config(scene).__dict__, "sums": sums}))
        comm, eta = 0.01, []
        for k in range(int(round(t_end / comm))):
            s.advance(k * comm, comm, motion(k * comm))
            eta.append(s.elevation([0.95 * scene.tank.length])[0])
        out[sums] = np.array(eta)
    return {"modes": modes, "max_abs_diff_m": float(np.abs(out["direct"] - out["fft"]).max()),
            "max_abs_eta_m": float(np.abs(out["direct"]).max())}


def crossing(rows):
    """N where cost(fft)/cost(direct) falls through 1 (log-log interpolation)."""
    for a, b in zip(rows, rows[1:]):
        ra, rb = a["fft_s"] / a["direct_s"], b["fft_s"] / b["direct_s"]
        if ra >= 1.0 > rb:
            f = np.log(ra) / (np.log(ra) - np.log(rb))
            return float(np.exp(np.log(a["modes"]) + f * (np.log(b["modes"]) - np.log(a["modes"]))))
    return None


def main(quick=False):
    modes = (16, 64, 128, 256, 512) if quick else (8, 16, 32, 64, 96, 128, 160, 192, 256, 384, 512, 1024)
    rows = []
    for n in modes:
        reps = max(20, int(2e6 / n**2)) // (10 if quick else 1)
        r = {"modes": n, "direct_s": rhs_cost(n, "direct", reps), "fft_s": rhs_cost(n, "fft", reps)}
        rows.append(r)
        print(f"N = {n:5d}: direct {1e6 * r['direct_s']:9.2f} us, FFT {1e6 * r['fft_s']:9.2f} us per rhs, "
              f"FFT/direct {r['fft_s'] / r['direct_s']:.2f}", flush=True)
    out = {"rhs_cost": rows, "crossing_modes": crossing(rows),
           "run_difference": [run_difference(n) for n in ((16,) if quick else (32, 128))]}
    print(f"costs cross at N = {out['crossing_modes']}")
    for d in out["run_difference"]:
        print(d)
    write_results("modal_sums", out, quick)
    return out


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
