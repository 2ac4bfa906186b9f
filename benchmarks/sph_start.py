"""Periods to a steady state of one SPH sweep point, by where it starts (issue
13, item 3): lr1 at omega/omega_r = 0.9, 1.02 and 1.1, with the sweep's own
steady test (studies.steady, the SPH's fitted limit; window 5, tol 5e-3, at most 300 periods),
from each start `slosh rao --solver sph --start` offers:

- rest: the settled layer and the scene's ramp (--direction none);
- modal: a layer under the modal system's steady wave at the same frequency
  (the modal run to steady is in the wall time: about a second);
- previous: the final SPH state of the sweep's previous frequency (an up
  sweep, omega/omega_r - 0.02); that state is the end of a modal-start point
  at that frequency, prepared here and not counted (a sweep has it anyway).

Reports periods, whether steady, the wall time, eta(L) extremes and the
per-period maximum of eta(L) of every period, with two readings of the
transient: the mean of the last 50 periods, and the first period from which
the 5-period running mean stays within 20% (10%) of it.
Writes benchmarks/results/sph_start.json (after every point). Figures only.
    python benchmarks/sph_start.py [--resolution 5] [--ratios 0.9,1.02,1.1] [--periods 300]
                                   [--starts modal,previous,rest]"""

import argparse
import time

import numpy as np

from common import write_results
from studies.rao import PointSpec, _sph_config, compute_point
from scene import load_scene

STEP = 0.02  # the sweep's frequency step (0.8:1.3:0.02): the previous point of an up sweep


def point(scene, cfg, ratio, start, periods, previous=None):
    """(row, final state, wall time [s], per-period maxima of eta(L) [m]) of one sweep point."""
    spec = PointSpec(scene, "sph", ratio, "none" if start == "rest" else "up", periods, 5, 5e-3, cfg, 0, start)
    maxima = []
    t0 = time.perf_counter()
    row, state = compute_point(spec, previous, on_period=lambda ext: maxima.append(float(ext[-1, 0])))
    return row, state, time.perf_counter() - t0, maxima


def settling(maxima, last=50, window=5):
    """(mean of the last `last` per-period maxima, and for 20% and 10% the first
    period (1-based) from which every `window`-period running mean stays within
    that fraction of it; None where it never does)."""
    m = np.asarray(maxima)
    if m.size < last + window:
        return None, None, None
    ref = float(m[-last:].mean())
    run = np.convolve(m, np.ones(window) / window, mode="valid")  # run[k]: periods k+1 .. k+window
    out = []
    for frac in (0.2, 0.1):
        off = np.abs(run - ref) > frac * abs(ref)
        out.append(int(np.nonzero(off)[0][-1]) + 2 if off.any() else 1)
    return ref, out[0], out[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=float, default=5)
    ap.add_argument("--ratios", default="0.9,1.02,1.1")
    ap.add_argument("--periods", type=int, default=300)
    ap.add_argument("--starts", default="modal,previous,rest")
    args = ap.parse_args(argv)
    ratios = [float(r) for r in args.ratios.split(",")]
    scene = load_scene("lr1", [f"sph.resolution={args.resolution:g}"])
    cfg = _sph_config(scene, [max(ratios)])  # one c0 for all, as a sweep up to the highest would take
    out = {"scene": "lr1", "resolution": args.resolution, "sound_speed": cfg.sound_speed,
           "periods_max": args.periods, "runs": []}
    for start in args.starts.split(","):  # default: the cheapest first, a cut-short run keeps the most
        for r in ratios:
            previous = None
            if start == "previous":
                prev_row, prev_state, _, _ = point(scene, cfg, r - STEP, "modal", args.periods)
                previous = (prev_row, {k: v for k, v in prev_state.items() if k != "y"})
            row, _, wall, maxima = point(scene, cfg, r, start, args.periods, previous)
            ref, within20, within10 = settling(maxima)
            run = {"omega_ratio": r, "start": start, **{k: row[k] for k in ("periods", "steady", "valid",
                                                                           "eta_100_max", "eta_100_min")},
                   "wall_s": wall, "mean_of_last_50": ref, "within_20pct_from": within20,
                   "within_10pct_from": within10, "maxima": maxima}
            out["runs"].append(run)
            print({k: v for k, v in run.items() if k != "maxima"}, flush=True)
            write_results("sph_start", out)


if __name__ == "__main__":
    main()
