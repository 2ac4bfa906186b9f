"""sph_core against PySPH (issue 5, item 2) on the Martin & Moyce dam break
(benchmarks/common.py): the same fluid lattice (block h/dx = 20, 40, 80, 160),
the same physical time (T = 3.6), c0, kernel, support, delta and viscosity;
each code with its own walls and its own time step (sph_core: ghost
particles, RK4 at CFL 1.5 eps/c0 (paper II); PySPH: boundary particles, PEC at
the largest of 0.5, 0.4, 0.3, 0.25 h/c0 that runs through; see
pysph_dambreak_case.py), at artificial viscosity alpha = 0 and 0.01 in both.
Both on the same threads (numba / OpenMP). A run that fails is reported as
such, the others go on; the JSON is rewritten after every row.
Reports both wall times (after compilation), both front errors against the
experiment, the ratio, and where the time goes (sph_core: per kernel, timed
around each call; PySPH: its own profile).

PySPH lives in its own virtual environment, created on first use (pysph
1.0b2 from PyPI, ~3 min to build), never a project dependency:
    python benchmarks/pysph_compare.py [--venv DIR] [--resolutions 20,40] [--threads 2]
Writes benchmarks/results/pysph_compare.json. Figures only."""

import argparse
import json
import os
import subprocess
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from common import MM_A, MM_T_END, mm_dam_break, mm_front_error, mm_scale

HERE = Path(__file__).parent
PYSPH = "pysph==1.0b2"
PYSPH_CFLS = (0.5, 0.4, 0.3, 0.25)  # dt = CFL h/c0: the largest that runs through is used


def pysph_python(venv: Path) -> Path:
    """The venv's interpreter, creating the venv with PySPH if it is missing."""
    py = venv / "bin" / "python"
    if not py.exists():
        print(f"creating {venv} with {PYSPH} (a few minutes)", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "setuptools", "wheel", PYSPH], check=True)
    return py


def run_pysph(py: Path, resolution: int, alpha: float, threads: int, out: Path, cfls=PYSPH_CFLS) -> dict:
    """PySPH at the largest time step of cfls that runs through (a blown-up
    run ends in PySPH's error on too many cells); {"failed": [...]} if none does."""
    out = Path(out).resolve()  # the case runs in out's folder: a relative path would not be found there
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    t_end = MM_T_END / mm_scale()
    failed = []
    for cfl in cfls:
        t0 = time.perf_counter()
        done = subprocess.run([str(py), str(HERE / "pysph_dambreak_case.py"), str(resolution), repr(t_end),
                               str(out), str(cfl), str(alpha)], env=env, cwd=out.parent, capture_output=True,
                              text=True)
        if done.returncode == 0:
            break
        failed.append({"cfl": cfl, "error": done.stderr.strip().splitlines()[-1]})
    else:
        return {"failed": failed}
    r = json.loads(out.read_text())
    r.update(cfl=cfl, failed=failed, process_s=time.perf_counter() - t0)  # process: code generation + run
    T, Z = np.array(r.pop("t")) * mm_scale(), np.array(r.pop("front_x")) / MM_A
    r["front_error"] = mm_front_error(T, Z)
    r["profile"] = [p for p in r["profile"] if p["level"] == 2 or p["function"].startswith(("nnps", "Integrator"))]
    return r


def profile_sph_core(resolution: int, alpha: float, steps: int = 100) -> dict:
    """Seconds per kernel over `steps` RK4 steps, timed around each call from
    Python (module globals wrapped; the kernels themselves are unchanged)."""
    import sph_core.blocks as blocks
    import sph_core.integrator as integ
    import sph_core.neighbours as nbrs
    import sph_core.solver as sol
    from common import mm_sph_config

    spent = defaultdict(float)
    calls = defaultdict(int)

    def timed(name, f):
        def wrapper(*a):
            t0 = time.perf_counter()
            out = f(*a)
            spent[name] += time.perf_counter() - t0
            calls[name] += 1
            return out
        return wrapper

    targets = [(sol, n) for n in ("_load_fluid", "update_ghosts", "renormalize", "body_force", "fluid_rhs",
                                   "add_wall_guard", "_check_state", "stable_step", "power", "reflect_into_tank")]
    targets += [(nbrs, n) for n in ("build_cells",)] + [(blocks, n) for n in ("gather", "pair_up")]
    targets += [(integ, n) for n in ("_combine", "_finish")]
    saved = [(m, n, getattr(m, n)) for m, n in targets]
    s = sol.SPHSolver(mm_sph_config(resolution, alpha))
    s.advance(0.0, s.dt, np.zeros(9))  # compiled and warm
    try:
        for m, n, f in saved:
            setattr(m, n, timed(n, f))
        t0, first = time.perf_counter(), s.steps
        for i in range(steps):
            s.advance(i * s.dt, s.dt, np.zeros(9))
        total = time.perf_counter() - t0
        steps = s.steps - first  # the state sizes each step: an interval of s.dt may take more than one
    finally:
        for m, n, f in saved:
            setattr(m, n, f)
    kernels = {n: {"s_per_step": spent[n] / steps, "share": spent[n] / total, "calls_per_step": calls[n] / steps}
               for n in sorted(spent, key=spent.get, reverse=True)}
    rest = total - sum(spent.values())
    return {"steps": steps, "s_per_step": total / steps, "kernels": kernels,
            "python_and_numpy_share": rest / total}


def repeats(resolution: int) -> int:
    """Runs per case, the fastest counted: short cases (< 5 s) are noisy."""
    return 3 if resolution <= 40 else 1


def run_sph_core(resolution: int, alpha: float) -> dict:
    from sph_core import SPHFailure

    mm_dam_break(min(resolution, 20), alpha)  # numba compiled (or loaded from cache) before the timed run
    try:
        runs = [mm_dam_break(resolution, alpha) for _ in range(repeats(resolution))]
    except SPHFailure as exc:
        return {"failed": str(exc)}
    T, Z, _, nf, s = runs[0]
    return {"particles": nf, "ghosts": s.ng, "dt": s.dt, "steps": s.steps, "wall_s": min(r[2] for r in runs),
            "runs": len(runs), "front_error": mm_front_error(T, Z), "profile": profile_sph_core(resolution, alpha)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--venv", type=Path, default=HERE / ".venv-pysph")
    ap.add_argument("--resolutions", default="20,40,80,160")
    ap.add_argument("--alphas", default="0,0.01", help="artificial viscosity of both codes")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", type=Path, default=HERE / "results" / "pysph_compare.json")
    args = ap.parse_args(argv)
    import numba

    numba.set_num_threads(args.threads)
    py = pysph_python(args.venv)
    args.out.parent.mkdir(exist_ok=True)
    rows = []
    for alpha in (float(a) for a in args.alphas.split(",")):
        for res in (int(r) for r in args.resolutions.split(",")):
            ours = run_sph_core(res, alpha)
            case = args.out.with_name(f"pysph_case_{res}_{alpha}.json")
            theirs = run_pysph(py, res, alpha, args.threads, case)
            if "wall_s" in theirs and repeats(res) > 1:
                again = [run_pysph(py, res, alpha, args.threads, case, (theirs["cfl"],))
                         for _ in range(repeats(res) - 1)]
                theirs["wall_s"] = min([theirs["wall_s"]] + [r["wall_s"] for r in again])
                theirs["runs"] = repeats(res)
            row = {"resolution": res, "alpha": alpha, "sph_core": ours, "pysph": theirs}
            if "wall_s" in ours and "wall_s" in theirs:
                row["speed_ratio"] = theirs["wall_s"] / ours["wall_s"]
            rows.append(row)
            print(f"alpha = {alpha}, h/dx = {res}: " + "; ".join(
                f"{name} " + (f"{r['wall_s']:.2f} s, front error {r['front_error']:.3f}" if "wall_s" in r
                              else f"failed ({r['failed']})") for name, r in (("sph_core", ours), ("PySPH", theirs)))
                  + (f"; PySPH/sph_core = {row['speed_ratio']:.2f}" if "speed_ratio" in row else ""), flush=True)
            args.out.write_text(json.dumps({"case": "Martin & Moyce dam break to T = 3.6", "threads": args.threads,
                                            "rows": rows}, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
