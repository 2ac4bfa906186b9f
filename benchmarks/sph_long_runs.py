"""Long SPH runs of single sweep points, every period recorded: the reference
against which the sweep's steady-state test is validated (docs/steady.md).

lr1 at the given resolution, up branch, each point started as `slosh rao
--solver sph` starts it (under the modal steady wave of its branch, the modal
chain run up from the lowest ratio), run for --periods whole periods with no
steady test. Per period it records the max and min of eta at x/L = 0.95, 0.99
and 1, the period mean of eta there, and the liquid's volume level
(SPHSolver.volume_level). One JSON file a point in --out, rewritten every
period; the particle state every 10 periods, so that a killed run resumes
from there (the motion restarts at its phase 0, the state is at a whole period).
    python benchmarks/sph_long_runs.py --ratios 0.9,1.02,1.1,1.2 --periods 300 \\
        --resolution 6 --out docs/data/lr1-sph-long-h6"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from fmus.archive import pack, unpack, write_atomic
from studies.rao import PROBES, _sph_config, chains, modal_start_points, parse_range
from scene import load_scene
from sph_core.sweep import SPHPeriods

STEP = 0.02  # the sweep grid of the lr1 RAO (0.8:1.3:0.02): the modal chain's ratios


def modal_start(scene, ratio, cfg):
    """The modal state a sweep's up chain from 0.8 hands to the point at ratio."""
    ratios = np.round(np.arange(0.8, ratio + 1e-9, STEP), 6)
    plan = chains(scene, ratios, "up", "sph", 2, 1, 5e-3, 0, "modal")
    todo, _ = modal_start_points(plan, {})
    spec, previous = todo[-1][0][0], todo[-1][1]
    assert abs(spec.ratio - ratio) < 1e-9
    return None if previous is None else previous[1]["y"]


def run_point(scene, cfg, ratio, periods, out: Path):
    path, state_path = out / f"up_{ratio:g}.json", out / f"up_{ratio:g}.state"
    rec = json.loads(path.read_text()) if path.exists() else None
    omega = ratio * scene.omega_r
    x = [p * scene.tank.length for p in PROBES]
    if rec is not None and state_path.exists() and len(rec["max"]) == rec["state_at"]:
        stepper = SPHPeriods(cfg, scene.motion_config(), omega, x, unpack(state_path.read_bytes()))
    else:
        y = modal_start(scene, ratio, cfg)
        n = y.size // 2
        stepper = SPHPeriods(cfg, scene.motion_config(), omega, x, wave=(y[:n], y[n:]))
        rec = {"scene": "lr1", "omega_ratio": ratio, "direction": "up", "start": "modal",
               "resolution": cfg.resolution, "sound_speed": cfg.sound_speed, "probes_x_over_L": list(PROBES),
               "max": [], "min": [], "mean": [], "level": [], "wall_s": [], "state_at": 0}
    while len(rec["max"]) < periods:
        t0 = time.perf_counter()
        ext, code = stepper.period()
        if code:
            rec["failed"] = stepper.failed
            break
        for k, v in (("max", ext[:, 0].tolist()), ("min", ext[:, 1].tolist()),
                     ("mean", stepper.trace.mean(axis=1).tolist()), ("level", stepper.level),
                     ("wall_s", time.perf_counter() - t0)):
            rec[k].append(v)
        if len(rec["max"]) % 10 == 0:
            write_atomic(state_path, pack(stepper.state()))
            rec["state_at"] = len(rec["max"])
        write_atomic(path, json.dumps(rec).encode())
    print(f"{ratio:g}: {len(rec['max'])} periods, {sum(rec['wall_s']):.0f} s", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=float, default=6)
    ap.add_argument("--ratios", default="0.9,1.02,1.1,1.2")
    ap.add_argument("--sweep", default="0.8:1.3:0.02", help="the sweep the points belong to (sets c0)")
    ap.add_argument("--periods", type=int, default=300)
    ap.add_argument("--out", default="docs/data/lr1-sph-long-h6")
    ap.add_argument("--set", action="append", default=[], help="scene overrides, as slosh's --set")
    args = ap.parse_args(argv)
    scene = load_scene("lr1", [f"sph.resolution={args.resolution:g}"] + args.set)
    cfg = _sph_config(scene, parse_range(args.sweep))  # the c0 the whole sweep runs with
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for r in (float(v) for v in args.ratios.split(",")):
        run_point(scene, cfg, r, args.periods, out)


if __name__ == "__main__":
    main()
