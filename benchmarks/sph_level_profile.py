"""Where an SPH run's mean level goes: one sweep point run from rest (the
scene's ramp, as `slosh rao` starts a point whose modal system leaves its
range), with probes across the whole tank. Per period it records the period
mean of eta at each probe and the liquid's volume level
(SPHPeriods.level: sum m/rho per unit breadth over L, minus the depth). A
level that rises at every probe and in the volume is the density falling;
one that rises at every probe while the volume holds is the particles
spreading apart (the probes read the Shepard fraction); one that rises at
the walls and falls in the middle is liquid moving. One JSON
file in --out, rewritten every period; --report prints the Markdown table of
the records in --out (the period means over blocks of periods, and the
crest from the mean level at x/L = 0.95 and 0.99 where the record keeps
the maxima).
    python benchmarks/sph_level_profile.py insean --ratio 0.98 --periods 40 \\
        --set sph.resolution=6 --out docs/data/insean-level-profile-h6
    python benchmarks/sph_level_profile.py --report --out docs/data/insean-level-profile-h6"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from scene import load_scene
from scene.solvers import sph_config
from sph_core.sweep import SPHPeriods

PROFILE = (0.0, 0.02, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 0.98, 0.99, 1.0)  # x/L of the probes


def report(out: Path, blocks=((1, 5), (16, 20), (36, 40))) -> str:
    """Markdown: per record and block of periods, the mean level [mm] at each
    probe, their mean over the tank (trapezoid in x) and the volume level."""
    lines = []
    for path in sorted(Path(out).glob("*.json")):
        rec = json.loads(path.read_text())
        x, mean, vol = np.array(rec["x_over_L"]), 1e3 * np.array(rec["mean"]), 1e3 * np.array(rec["volume_level"])
        if not lines:
            lines = ["| run | periods | " + " | ".join(f"x/L = {v:g}" for v in x) +
                     " | over the tank | volume level | crest at 0.95 / 0.99 | safety net |",
                     "|---" * (x.size + 6) + "|"]
        for a, b in blocks:
            if mean.shape[0] < b:
                continue
            m = mean[a - 1:b].mean(axis=0)
            tank = float(np.sum(0.5 * (m[1:] + m[:-1]) * np.diff(x)))
            crest = ""
            if rec.get("max"):
                c = (1e3 * np.array(rec["max"]) - mean)[a - 1:b].mean(axis=0)
                crest = " / ".join(f"{c[np.argmin(abs(x - p))]:.2f}" for p in (0.95, 0.99))
            lines.append(f"| {path.stem} | {a}-{b} | " + " | ".join(f"{v:+.2f}" for v in m) +
                         f" | {tank:+.2f} | {vol[a - 1:b].mean():+.3f} | {crest} | {rec['safety_net'][b - 1]} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", nargs="?")
    ap.add_argument("--report", action="store_true", help="print the table of the records in --out and stop")
    ap.add_argument("--ratio", type=float, help="omega/omega_r of the sway")
    ap.add_argument("--periods", type=int, default=40)
    ap.add_argument("--name", default=None, help="the JSON file's name (default: the ratio and walls)")
    ap.add_argument("--set", action="append", default=[], help="scene overrides, as slosh's --set")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    if a.report:
        print(report(Path(a.out)))
        return
    if a.scene is None or a.ratio is None:
        ap.error("a scene and --ratio are needed (or --report)")
    scene = load_scene(a.scene, [*a.set, f"motion.sway.omega_ratio={a.ratio}", "output.plots=false"])
    cfg = sph_config(scene)  # the scene's rule for c0 (25 sqrt(g_max h) where its modal system leaves its range)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{a.name or f'{a.ratio:g}_{scene.sph.walls}'}.json"
    stepper = SPHPeriods(cfg, scene.motion_config(), a.ratio * scene.omega_r,
                         [x * scene.tank.length for x in PROFILE])
    rec = {"scene": scene.name, "omega_ratio": a.ratio, "set": a.set, "x_over_L": list(PROFILE),
           "sound_speed": cfg.sound_speed, "depth": scene.fluid.depth, "period_s": stepper.T,
           "mean": [], "max": [], "volume_level": [], "safety_net": [], "wall_s": 0.0}
    began = time.perf_counter()
    for k in range(a.periods):
        ext, code = stepper.period()
        if code:
            print(f"period {k + 1}: the SPH run failed ({stepper.failed})")
            break
        rec["mean"].append(stepper.trace.mean(axis=1).tolist())
        rec["max"].append(ext[:, 0].tolist())
        rec["volume_level"].append(float(stepper.level))
        rec["safety_net"].append(int(stepper.solver.reflections))
        rec["wall_s"] = time.perf_counter() - began
        path.write_text(json.dumps(rec))
        m = 1e3 * np.array(rec["mean"][-1])
        print(f"period {k + 1}: mean level [mm] " + " ".join(f"{v:+.2f}" for v in m) +
              f" | volume level {1e3 * stepper.level:+.3f} mm", flush=True)


if __name__ == "__main__":
    main()
