"""The ship-tank exchange's stability map (issue 12, item 3): the antiroll
tank on ships of liquid-to-ship inertia ratio I_l/I, co-simulated through
the FMUs (cosim.master) at several communication steps, with the liquid's
inertia on the ship side (ship.coupling = "split", the default) or all of it
in the exchanged moment ("whole"), under Gauss-Seidel and Jacobi.

Each ship keeps c = 2 c_l (twice the liquid's heeling stiffness, so that it
stands with its tank) and 5% damping; I = I_l / ratio, so sqrt(c/I) grows
with the ratio. The wave moment (at sqrt(c/I), amplitude 0.01 c rad) is
ramped over 2 s; a run lasts 6 s. A run is "stable" when it completes with
max |roll| below 10 times that of the same ship at the finest step with
"split" Gauss-Seidel (the reference), and "unstable" when the roll grows
past it or a step diverges; `roll_max_ratio` is its max |roll| over the
reference's.

    python benchmarks/ship_coupling.py [--quick] [--sph] [--inputs linear|hold]

--sph adds the SPH tank (h/dx = 4) at 0.01, 0.005 and 0.002 s (Gauss-Seidel),
its roll_max_ratio against the same modal reference.
--inputs sets run.inputs (default: the scene default, linear). Writes
benchmarks/results/ship_coupling_<inputs>.json."""

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent.parent))
from benchmarks.common import write_results  # noqa: E402


def scene_for(ratio, comm_step, split, coupling, solver="modal", inputs="linear"):
    from motion.still_liquid import liquid_roll_inertia, liquid_roll_stiffness
    from scene import load_scene

    base = load_scene("antiroll")
    inertia = liquid_roll_inertia(**base.liquid) / ratio
    c = 2.0 * liquid_roll_stiffness(**base.liquid)
    b = 2 * 0.05 * float(np.sqrt(c * inertia))
    sets = [f"ship.roll_inertia={inertia!r}", f"ship.roll_stiffness={c!r}", f"ship.roll_damping={b!r}",
            f"ship.wave_moment.amplitude={0.01 * c!r}", "ship.wave_moment.omega_ratio=1.0",
            f"ship.coupling='{'split' if split else 'whole'}'", f"run.coupling='{coupling}'",
            f"run.comm_step={comm_step!r}", "run.t_end=6.0", "motion.ramp.duration=2.0",
            "sph.resolution=4", "run.checkpoint_interval=0", f"run.inputs='{inputs}'"]
    scene = load_scene("antiroll", sets)
    # the SPH tank past the validator's bound (scene.parse.SPH_INERTIA_RATIO) is what this measures
    return replace(scene, run=replace(scene.run, solvers=(solver,)))


def run(scene, fmus):
    from cosim.master import cosimulate

    t0 = time.perf_counter()
    res = cosimulate(scene, fmus, progress=_Quiet(), notify=lambda line: None)
    roll = res.signal("ship.roll")
    finite = roll[np.isfinite(roll)]
    return {"completed": res.completed, "roll_max": float(np.max(np.abs(finite))) if finite.size else np.nan,
            "steps": len(roll) - 1, "wall_s": round(time.perf_counter() - t0, 2),
            "message": "" if res.completed else res.message.splitlines()[0][:160]}


class _Quiet:
    def update(self, t):
        pass

    def note(self, line):
        pass

    def close(self):
        pass


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="three ratios, two steps")
    ap.add_argument("--sph", action="store_true", help="also the SPH tank at 0.01, 0.005 and 0.002 s")
    ap.add_argument("--inputs", default="linear", choices=("linear", "hold"))
    args = ap.parse_args()
    from fmus.build import build_fmus

    ratios = [0.5, 2.0, 10.0] if args.quick else [0.1, 0.5, 0.9, 1.1, 2.0, 5.0, 10.0]
    steps = [0.001, 0.01] if args.quick else [0.001, 0.005, 0.01, 0.05]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        fmus = build_fmus(tmp, ["ShipRoll", "ModalSloshing", "SPHSloshing"])
        for ratio in ratios:
            ref = run(scene_for(ratio, steps[0], True, "gauss-seidel", inputs=args.inputs), fmus)["roll_max"]
            cases = [(dt, split, c, "modal") for dt in steps for split in (True, False)
                     for c in ("gauss-seidel", "jacobi")]
            if args.sph:
                cases += [(dt, split, "gauss-seidel", "sph") for dt in (0.01, 0.005, 0.002) for split in (True, False)]
            for dt, split, coupling, solver in cases:
                r = run(scene_for(ratio, dt, split, coupling, solver, args.inputs), fmus)
                ratio_max = r["roll_max"] / ref
                r.update({"inertia_ratio": ratio, "comm_step": dt, "ship_coupling": "split" if split else "whole",
                          "coupling": coupling, "solver": solver, "roll_max_ratio": round(float(ratio_max), 4),
                          "stable": bool(r["completed"] and ratio_max < 10.0)})
                rows.append(r)
                print(f"I_l/I = {ratio:5g}  dt = {dt:6g}  {r['ship_coupling']:5s} {coupling:12s} {solver:5s} "
                      f"{'stable' if r['stable'] else 'UNSTABLE':8s} max|roll|/ref = {ratio_max:.4g}  "
                      f"({r['wall_s']} s) {r['message']}", flush=True)
    write_results(f"ship_coupling_{args.inputs}", {"inputs": args.inputs, "rows": rows,
                                                   "rule": __doc__.split("\n\n")[1]}, args.quick)


if __name__ == "__main__":
    main()
