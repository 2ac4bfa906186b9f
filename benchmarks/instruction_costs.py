"""What a scene pays for features it does not use, counted in instructions
(issue 5, item 4): wall clocks on a shared 2-core machine scatter by ~10%,
which cannot judge a 2% criterion; valgrind's callgrind counts the
instructions executed, whatever else the machine does (with Python's hash
seed fixed; the baseline is counted twice to show what still varies).

Each variant runs in its own process under `valgrind --tool=callgrind
--instr-atstart=no` with one numba thread; instrumentation is switched on
(callgrind's client requests, from a 3-line C helper built here with gcc)
only around `steps` communication steps of 0.01 s of the SPH solver on lr1
(h/dx = 5), after a warm-up step, so imports and compilation are not counted.
Variants: sway only; the same with a zero roll declared; with a roll
present (1e-9 rad, the rotational terms run); with the three probes read
every step; sway only again (how well a count repeats). Ratios against the
first sway-only count.
    python benchmarks/instruction_costs.py [--steps 10]
Writes benchmarks/results/instruction_costs.json. Figures only."""

import argparse
import ctypes
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HELPER = r"""
#include <valgrind/callgrind.h>
void cg_start(void) { CALLGRIND_ZERO_STATS; CALLGRIND_START_INSTRUMENTATION; }
void cg_stop(void) { CALLGRIND_STOP_INSTRUMENTATION; CALLGRIND_DUMP_STATS_AT("loop"); }
"""
SWAY = ["motion.sway.omega_ratio=0.9"]
VARIANTS = {
    "sway_only": (SWAY, False),
    "zero_roll_declared": (SWAY + ["motion.roll.amplitude=0.0", "motion.roll.omega=1.0"], False),
    "roll_present": (SWAY + ["motion.roll.amplitude=1e-9", "motion.roll.omega=1.0"], False),
    "probes_read": (SWAY, True),
}


def build_helper(tmp: Path) -> Path:
    src, lib = tmp / "cgctl.c", tmp / "cgctl.so"
    src.write_text(HELPER)
    subprocess.run(["gcc", "-O1", "-shared", "-fPIC", "-o", str(lib), str(src)], check=True)
    return lib


def child(variant: str, steps: int, lib: str) -> None:
    """Run inside valgrind: warm up, then `steps` counted communication steps."""
    from motion import Motion
    from scene import load_scene
    from scene.solvers import sph_config
    from sph_core import SPHSolver

    overrides, probes = VARIANTS[variant.removesuffix("_again")]
    scene = load_scene("lr1", ["sph.resolution=5", "sph.settle=0.0"] + overrides)
    L = scene.tank.length
    s = SPHSolver(sph_config(scene), [0.95 * L, 0.99 * L, L] if probes else ())
    m = Motion(scene.motion_config())
    s.advance(0.0, 0.01, m(0.0))
    s.elevations()
    cg = ctypes.CDLL(lib)
    cg.cg_start()
    for k in range(1, steps + 1):
        s.advance(k * 0.01, 0.01, m(k * 0.01))
        if probes:
            s.elevations()
    cg.cg_stop()
    print(json.dumps({"sph_steps": s.steps, "particles": s.nf}))


def count(variant: str, steps: int, lib: Path, tmp: Path) -> dict:
    out = tmp / f"callgrind.{variant}"
    env = dict(os.environ, NUMBA_NUM_THREADS="1", PYTHONHASHSEED="0")  # the same dict and set orders every run
    done = subprocess.run(["valgrind", "--tool=callgrind", "--instr-atstart=no", f"--callgrind-out-file={out}.%p",
                           sys.executable, __file__, "--child", variant, "--steps", str(steps), "--lib", str(lib)],
                          capture_output=True, text=True, env=env, timeout=3600)
    if done.returncode != 0:
        raise RuntimeError(f"{variant}: {done.stderr[-3000:]}")
    info = json.loads(done.stdout.strip().splitlines()[-1])
    dumps = [p for p in tmp.glob(f"callgrind.{variant}.*") if "loop" in p.read_text(errors="ignore")[:4000]]
    totals = [int(re.findall(r"^totals:\s*(\d+)", p.read_text(errors="ignore"), re.M)[-1]) for p in dumps]
    return {**info, "instructions": max(totals)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--child")
    ap.add_argument("--lib")
    ap.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "instruction_costs.json")
    args = ap.parse_args(argv)
    if args.child:
        return child(args.child, args.steps, args.lib)
    if shutil.which("valgrind") is None or shutil.which("gcc") is None:
        sys.exit("needs valgrind (with its headers, Debian: valgrind) and gcc")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        lib = build_helper(tmp)
        counts = {}
        for v in list(VARIANTS) + ["sway_only_again"]:  # the baseline twice: the count's own repeatability
            counts[v] = count(v, args.steps, lib, tmp)
            print(f"{v:20s}: {counts[v]['instructions']:>14,d} instructions over {counts[v]['sph_steps']} SPH steps",
                  flush=True)
    base = counts["sway_only"]["instructions"]
    out = {"communication_steps": args.steps, "counts": counts,
           "ratios_to_sway_only": {k: v["instructions"] / base for k, v in counts.items()}}
    print(json.dumps(out["ratios_to_sway_only"], indent=1))
    args.out.parent.mkdir(exist_ok=True)
    args.out.write_text(json.dumps(out, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
