"""The anti-roll tank with the SPH tank beside the modal one (issue 12,
item 5): `antiroll` at the ship's natural frequency, wave moment A = 1 N m
(linear sloshing) and 4 N m (a bore: eta at the wall ~0.5 h), through the
FMUs for 120 s (39 periods), SPH at h/dx = 5. Reports the roll amplitude
(max - min)/2 over the last 5 periods and over the 5 before (how steady it
is), the wave height at x/L = 1 over the last 5, and the wall time, against
the ship alone, A / (b omega) at resonance.

    python benchmarks/antiroll_sph.py [--resolution 5] [--t-end 120] [--sound-speed C0] [--amplitudes 1,4]

Writes benchmarks/results/antiroll_sph.json (antiroll_sph_c0_C0.json with a
sound speed given: sph.sound_speed, 0 being the scene's rule)."""

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent.parent))
from benchmarks.common import write_results  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolution", type=float, default=5.0)
    ap.add_argument("--t-end", type=float, default=120.0)
    ap.add_argument("--sound-speed", type=float, default=0.0, help="sph.sound_speed [m/s]; 0: the scene's rule")
    ap.add_argument("--amplitudes", default="1,4", help="wave moments [N m]")
    args = ap.parse_args()
    from fmus.build import build_fmus
    from cosim.master import cosimulate
    from scene import load_scene

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        fmus = build_fmus(tmp, ["ShipRoll", "ModalSloshing", "SPHSloshing"])
        for amplitude in (float(a) for a in args.amplitudes.split(",")):
            for solver in ("modal", "sph"):
                scene = load_scene("antiroll", [f"run.solvers=['{solver}']", f"ship.wave_moment.amplitude={amplitude}",
                                                f"sph.resolution={args.resolution}", f"run.t_end={args.t_end}",
                                                f"sph.sound_speed={args.sound_speed}", "run.checkpoint_interval=0"])
                t0 = time.perf_counter()
                res = cosimulate(scene, fmus, notify=print)
                wall = time.perf_counter() - t0
                t, roll = res.time, res.signal("ship.roll")
                period = 2 * math.pi / scene.ship.wave_moment.omega
                last = t >= t[-1] - 5 * period
                before = (t >= t[-1] - 10 * period) & ~last
                eta = res.signal(f"{solver}.eta_100")[last]
                alone = amplitude / (scene.ship.roll_damping * scene.ship.wave_moment.omega)
                row = {"amplitude_Nm": amplitude, "solver": solver, "completed": res.completed,
                       "roll_last5": float(np.ptp(roll[last]) / 2), "roll_before": float(np.ptp(roll[before]) / 2),
                       "roll_alone": alone, "eta_100_max_over_h": float(eta.max() / scene.fluid.depth),
                       "wall_s": round(wall, 1)}
                row["reduction"] = 1.0 - row["roll_last5"] / alone
                rows.append(row)
                print({k: (round(v, 6) if isinstance(v, float) else v) for k, v in row.items()}, flush=True)
    name = "antiroll_sph" + (f"_c0_{args.sound_speed:g}" if args.sound_speed > 0.0 else "")
    write_results(name, {"resolution": args.resolution, "t_end": args.t_end, "sound_speed": args.sound_speed,
                         "rows": rows})


if __name__ == "__main__":
    main()
