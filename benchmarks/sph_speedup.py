"""SPH speed against a baseline commit, measured in one run on this machine
(issue 13, item 2): particle-steps per second, neighbour pairs per second
and the 1 -> 2 thread speedup at ~2k, 8k and 40k fluid particles, this
checkout beside `--baseline` (default: 11c1537, the commit before issue 13's
changes), each case in its own process, interleaved, the fastest of
`--repeats` counted.

The workload is a sloshing state, not still water (a Verlet list ages with
the flow): the lr1 tank (L = 1.175 m, h = 0.06 m) with the linear standing
wave of mode 1 at amplitude 0.3 h set on the initial lattice (velocities of
the potential solution, max |u| ~ 0.2 m/s, as at resonance), then `--steps`
RK4 steps after 5 untimed ones. Pairs are those the solver counts (each
fluid pair twice: renormalization and the equations, plus the ghosts'
mirror-point pairs), so they are the same work in both trees.

Writes benchmarks/results/sph_speedup.json. Figures only.
    python benchmarks/sph_speedup.py [--quick] [--baseline REV] [--repeats N]"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from common import write_results

ROOT = Path(__file__).resolve().parent.parent
BASELINE = "11c1537"
RESOLUTIONS = (10, 20, 45)  # h/dx: 1960, 7840, 39690 fluid particles in lr1

CASE = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
sys.path.append(sys.argv[5])
import numba, numpy as np
from common import standing_wave_solver
res, threads, steps = int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
numba.set_num_threads(threads)
s = standing_wave_solver(res)
kin = np.zeros(9)
for i in range(5):
    s.advance(i * s.dt, s.dt, kin)
p0, n0, b0 = s.pairs, s.steps, getattr(s, "builds", 0)
t0 = time.perf_counter()
i = 5
while s.steps - n0 < steps:
    s.advance(i * s.dt, s.dt, kin)
    i += 1
wall = time.perf_counter() - t0
n = s.steps - n0
print(json.dumps({"fluid": s.nf, "steps": n, "wall_s": wall, "particle_steps_per_s": s.nf * n / wall,
                  "pairs_per_s": (s.pairs - p0) / wall, "list_builds_per_step": (getattr(s, "builds", 0) - b0) / n,
                  "max_speed": float(np.hypot(s.S[2], s.S[3]).max())}))
"""


def baseline_tree(rev: str, into: Path) -> Path:
    """The files of commit `rev` (git archive), without touching this checkout."""
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=tar, check=True)
    return into


def run_case(tree: Path, res: int, threads: int, steps: int) -> dict:
    done = subprocess.run([sys.executable, "-c", CASE, str(tree), str(res), str(threads), str(steps),
                           str(Path(__file__).resolve().parent)],
                          check=True, capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--baseline", default=BASELINE)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    resolutions = (10,) if args.quick else RESOLUTIONS
    out = {"baseline": args.baseline, "workload": "lr1 standing wave a = 0.3 h on the initial lattice", "runs": []}
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"baseline": baseline_tree(args.baseline, Path(tmp)), "new": ROOT}
        for tree in trees.values():  # numba caches compiled, not timed
            run_case(tree, 5, 1, 2)
        for res in resolutions:
            steps = max(10, int(30 * (20 / res) ** 2)) if not args.quick else 10
            for threads in (1, 2):
                best = {}
                for _ in range(args.repeats):
                    for name, tree in trees.items():  # interleaved: the machine's drift hits both
                        r = run_case(tree, res, threads, steps)
                        if name not in best or r["wall_s"] / r["steps"] < best[name]["wall_s"] / best[name]["steps"]:
                            best[name] = r
                row = {"resolution": res, "threads": threads, **{f"{k}_{name}": v for name, r in best.items()
                                                                 for k, v in r.items()}}
                row["speedup"] = row["particle_steps_per_s_new"] / row["particle_steps_per_s_baseline"]
                out["runs"].append(row)
                print(f"h/dx={res} ({row['fluid_new']} particles) threads={threads}: "
                      f"{row['particle_steps_per_s_baseline']:.3g} -> {row['particle_steps_per_s_new']:.3g} "
                      f"particle-steps/s (x{row['speedup']:.2f}); pairs/s {row['pairs_per_s_baseline']:.3g} -> "
                      f"{row['pairs_per_s_new']:.3g}; builds/step {row['list_builds_per_step_new']:.2f}", flush=True)
    for res in resolutions:
        one, two = (next(r for r in out["runs"] if r["resolution"] == res and r["threads"] == t) for t in (1, 2))
        for name in ("baseline", "new"):
            key = f"particle_steps_per_s_{name}"
            print(f"h/dx={res}: thread speedup {name} {two[key] / one[key]:.2f}")
    write_results("sph_speedup", out, args.quick)


if __name__ == "__main__":
    main()
