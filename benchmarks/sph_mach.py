"""Where the largest Mach number of a violent SPH case comes from (issue 15):
lr1 at A/h = 3 and resonance (or roll 30 deg, `--case roll`), run through
the solver at each sound speed of `--c0` (0: the default rule), every SPH
interval sampled: the largest particle Mach, its 99.9th and 99th percentiles
over the particles, the largest |rho/rho0 - 1| and where it sits (within
2.5 dx of a wall or not), and the safety-net uses. `--limiter off` runs
without the ghost fit's limiter (sph_core.boundary.OVERSHOOT set to 1e300
in a child process with its own numba cache), `both` with and without it.

Writes benchmarks/results/sph_mach.json. Figures only.
    python benchmarks/sph_mach.py [--case huge|roll] [--resolution 5] [--periods 10] [--c0 0,16,24]
                                  [--limiter on|off|both]"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from common import write_results
from motion import Motion
from scene import load_scene
from scene.solvers import sph_config
from studies.stability import _HUGE, _ROLL30, _period
from sph_core import SPHSolver


def run(case, resolution, periods, c0):
    overrides = {"huge": _HUGE, "roll": _ROLL30}[case] + (f"sph.resolution={resolution:g}",
                                                         f"sph.sound_speed={c0:g}")
    scene = load_scene("lr1", list(overrides))
    motion = Motion(scene.motion_config())
    s = SPHSolver(sph_config(scene), [])
    n = int(math.ceil(periods * _period(scene) / s.dt))
    L, wall = s.cfg.length, 2.5 * s.lattice.dx_y
    mach, p999, p99, dev, dev_at_wall = [], [], [], 0.0, None
    t0 = time.perf_counter()
    for i in range(n):
        s.advance(i * s.dt, s.dt, motion(i * s.dt))
        sp = np.hypot(s.S[2], s.S[3]) / s.c0
        mach.append(sp.max())
        p999.append(np.percentile(sp, 99.9))
        p99.append(np.percentile(sp, 99))
        d = np.abs(s.S[4] / s.cfg.density - 1.0)
        k = int(np.argmax(d))
        if d[k] > dev:
            x, y = s.S[0, k], s.S[1, k]
            dev, dev_at_wall = float(d[k]), bool(min(x, L - x, y) < wall)
    return {"case": case, "resolution": resolution, "c0": s.c0, "periods": periods, "particles": s.nf,
            "mach_max": float(max(mach)), "mach_p999_max": float(max(p999)), "mach_p99_max": float(max(p99)),
            "density_error_max": dev, "density_error_max_within_2.5dx_of_a_wall": dev_at_wall,
            "safety_net_uses": s.reflections, "dt_min": s.dt_min, "wall_s": time.perf_counter() - t0}


def run_unlimited(case, resolution, periods, c0):
    """run() without the ghost fit's limiter, in a child process whose numba cache is its own (the
    kernels read OVERSHOOT when they compile; a shared cache would hand either tree the other's code)."""
    with tempfile.TemporaryDirectory() as cache:
        code = (f"import sys; sys.path[:0] = {sys.path[:1] + [os.getcwd()]!r}; import json, sph_mach, "
                f"sph_core.boundary as b; b.OVERSHOOT = 1e300; "
                f"print(json.dumps(sph_mach.run({case!r}, {resolution!r}, {periods!r}, {c0!r})))")
        done = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                              env=dict(os.environ, NUMBA_CACHE_DIR=cache), cwd=os.path.dirname(__file__) or ".")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default="huge", choices=("huge", "roll"))
    ap.add_argument("--resolution", type=float, default=5)
    ap.add_argument("--periods", type=float, default=10)
    ap.add_argument("--c0", default="0,16,24", help="sound speeds [m/s], 0: the default rule")
    ap.add_argument("--limiter", default="on", choices=("on", "off", "both"), help="the ghost fit's limiter")
    args = ap.parse_args(argv)
    out = {"runs": []}
    for c0 in (float(c) for c in args.c0.split(",")):
        for limiter in {"on": ("on",), "off": ("off",), "both": ("off", "on")}[args.limiter]:
            f = run if limiter == "on" else run_unlimited
            r = dict(f(args.case, args.resolution, args.periods, c0), limiter=limiter)
            out["runs"].append(r)
            print(r, flush=True)
            write_results("sph_mach", out)


if __name__ == "__main__":
    main()
