"""The anti-roll tank in an irregular sea (docs/ship.md): `antiroll_sea` (a
JONSWAP wave moment, significant amplitude 1 N m, gamma 3.3, seed 1) at
peak frequencies omega_p / sqrt(c/I) in --ratios, the ship alone and with
the modal tank over --t-end; and at --sph-ratio the SPH tank (h/dx =
--resolution) beside the modal tank and the ship alone over --sph-t-end.
Reports the significant roll amplitude 2 std(roll) after the ramp (comparison.json's
ship.significant_roll_rad), the samples it rests on, and the wall time of
each run (the FMUs built once, not counted).

    python benchmarks/irregular_roll.py [--ratios 0.8,0.9,1.0,1.1,1.2] [--t-end 600]
                                        [--sph-ratio 1.0] [--sph-t-end 200] [--resolution 6]

Writes benchmarks/results/irregular_roll.json."""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent.parent))
from benchmarks.common import write_results  # noqa: E402


def one(ratio, solvers, t_end, resolution):
    """(significant roll [rad], samples, wall [s]) of antiroll_sea at peak ratio `ratio`."""
    import slosh

    scene = slosh.scene("antiroll_sea", **{"ship.wave_moment.peak_omega_ratio": ratio, "run.t_end": t_end,
                                           "sph.resolution": resolution, "output.plots": False})
    t0 = time.perf_counter()
    run = slosh.run(scene, solvers=solvers, t_end=t_end)
    ship = run.comparison["ship"]
    return ship["significant_roll_rad"], ship["significant_roll_samples"], time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ratios", default="0.8,0.9,1.0,1.1,1.2")
    ap.add_argument("--t-end", type=float, default=600.0)
    ap.add_argument("--sph-ratio", type=float, default=1.0)
    ap.add_argument("--sph-t-end", type=float, default=200.0)
    ap.add_argument("--resolution", type=float, default=6.0)
    args = ap.parse_args()
    rows = []
    cases = [(float(r), s, args.t_end) for r in args.ratios.split(",") for s in ([], ["modal"])]
    cases += [(args.sph_ratio, s, args.sph_t_end) for s in ([], ["modal"], ["sph"])]
    for ratio, solvers, t_end in cases:
        sig, n, wall = one(ratio, solvers, t_end, args.resolution)
        row = {"peak_ratio": ratio, "tank": solvers[0] if solvers else "none", "t_end_s": t_end,
               "significant_roll_rad": sig, "samples": n, "wall_s": wall,
               "resolution": args.resolution if solvers == ["sph"] else None}
        rows.append(row)
        print(f"omega_p/omega_n {ratio:g}, tank {row['tank']}, {t_end:g} s: significant roll {sig:.5f} rad "
              f"({n} samples), wall {wall:.1f} s", flush=True)
        write_results("irregular_roll", {"rows": rows})


if __name__ == "__main__":
    main()
