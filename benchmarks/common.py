"""What the benchmarks share: where results go, the sloshing state the SPH
step is timed on, and the dam-break case.

Martin & Moyce (1952) dam break, a = 2.25 in: a column a wide and 2a high at
the left wall of a tank 8a x 3a, released at t = 0; front x_front(t) in the
dimensionless form of their Fig. 3, T = t sqrt(2 g/a), Z = x_front/a, against
tests/data/mm_data_2.dat (T < 3.5, before the front nears the far wall)."""

import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

MM_A = 2.25 * 0.0254  # [m] column width a
MM_T_END = 3.6         # dimensionless end time T
G = 9.81
DATA = Path(__file__).parent.parent / "tests" / "data"
RESULTS = Path(__file__).parent / "results"


def write_results(name: str, out: dict, quick: bool = False) -> Path:
    """benchmarks/results/NAME.json (NAME_quick.json for a quick run)."""
    path = RESULTS / (f"{name}_quick.json" if quick else f"{name}.json")
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    print(f"wrote {path}")
    return path


def standing_wave_solver(resolution):
    """An SPHSolver of the lr1 layer (L = 1.175 m, h = 0.06 m) at h/dx =
    resolution under the linear standing wave of mode 1 at amplitude 0.3 h
    (the velocities of the potential solution, eta = a cos(kx) sin(w t) at
    t = 0+, max |u| ~ 0.2 m/s as at resonance): the state the SPH step is
    timed on. Imports sph_core from sys.path, so a baseline tree placed
    first is the one built."""
    import math

    from sph_core import SPHConfig, SPHSolver

    cfg = SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=resolution)
    s = SPHSolver(cfg)
    h, a = cfg.depth, 0.3 * cfg.depth
    k = math.pi / cfg.length
    w = math.sqrt(cfg.g * k * math.tanh(k * h))  # linear dispersion relation
    x, y = s.S[0], s.S[1]
    s.S[2] = a * w * np.cosh(k * y) / np.sinh(k * h) * np.sin(k * x)
    s.S[3] = -a * w * np.sinh(k * y) / np.sinh(k * h) * np.cos(k * x)
    return s


def mm_scale() -> float:
    """sqrt(2 g/a) [1/s]: T = t mm_scale()."""
    return float(np.sqrt(2 * G / MM_A))


def mm_experiment():
    """(T, Z) of Martin & Moyce for T < 3.5."""
    exp = np.loadtxt(DATA / "mm_data_2.dat")
    return exp[exp[:, 0] < 3.5].T


def mm_front_error(T, Z, ref=None) -> float:
    """Mean relative front error |Z - Z_ref|/Z_ref at the experiment's times
    (Z_ref: the experiment, or a reference run (T_ref, Z_ref))."""
    te, ze = mm_experiment()
    if ref is not None:
        ze = np.interp(te, *ref)
    return float(np.mean(np.abs(np.interp(te, T, Z) - ze) / ze))


def mm_sph_config(resolution, alpha=0.0):
    """sph_core's configuration of the case: block h/dx = resolution, artificial
    viscosity alpha (nu_sph = alpha eps c0/8, sph_core.config)."""
    from sph_core import SPHConfig

    a = MM_A
    cfg = SPHConfig(length=8 * a, height=3 * a, depth=2 * a, breadth=0.1, nu_sph=0.0, resolution=resolution,
                    block_width=a, block_height=2 * a)
    return replace(cfg, nu_sph=alpha * cfg.eps * cfg.sound_speed / 8.0)


def mm_dam_break(resolution, alpha=0.0, record_steps=4):
    """sph_core run to T = MM_T_END, the front read every `record_steps`
    nominal steps (the solver sizes its own steps in between): (T, Z, wall
    time [s] (construction included), fluid particles, solver). Raises
    SPHFailure if the run fails."""
    from sph_core import SPHSolver

    t0 = time.perf_counter()
    s = SPHSolver(mm_sph_config(resolution, alpha))
    scale = mm_scale()
    dt = record_steps * s.dt
    n = int(np.ceil(MM_T_END / scale / dt))
    T, Z = np.empty(n), np.empty(n)
    for i in range(n):
        s.advance(i * dt, dt, np.zeros(9))
        T[i] = (i + 1) * dt * scale
        Z[i] = s.S[0].max() / MM_A
    return T, Z, time.perf_counter() - t0, s.nf, s
