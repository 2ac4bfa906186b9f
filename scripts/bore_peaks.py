"""The bore's per-period peak at the probes of SPH runs of one scene (issue
46, item 2: INSEAN at omega/omega_r = 1.231 at several resolutions): for
each run folder (`slosh run` output, signals.csv) and each forcing period k
in --periods, the largest eta at x/L = 0.95 and 0.99 over (k - 1) T <= t <
k T and its time t/T, as a Markdown table; with two or more folders, how
far the last moves from the one before.

    python scripts/bore_peaks.py DIR [DIR ...] [--periods 6:11] [--solver sph]

T = 2 pi / the scene's sway omega (the folder's comparison.json)."""

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

PROBES = ("eta_095", "eta_099")


def peaks(folder: Path, solver: str, periods) -> dict:
    """{probe: [(k, peak [m], t/T at the peak)]} of one run folder."""
    omega = json.loads((folder / "comparison.json").read_text())["forcing_omega_rad_s"]
    period = 2 * math.pi / omega
    with open(folder / "signals.csv", newline="") as f:
        rows = list(csv.reader(f))
    head, data = rows[0], np.array(rows[1:], dtype=float)
    t = data[:, head.index("time")]
    out = {}
    for p in PROBES:
        eta = data[:, head.index(f"{solver}.{p}")]
        out[p] = []
        for k in periods:
            sel = (t >= (k - 1) * period) & (t < k * period)
            if sel.any():
                i = np.argmax(np.where(sel, eta, -np.inf))
                out[p].append((k, float(eta[i]), float(t[i] / period)))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+")
    ap.add_argument("--periods", default="6:11", help="first:last forcing period")
    ap.add_argument("--solver", default="sph")
    args = ap.parse_args(argv)
    first, last = (int(v) for v in args.periods.split(":"))
    runs = {f: peaks(Path(f), args.solver, range(first, last + 1)) for f in args.folders}
    print("| run | period | peak at x/L = 0.95 [mm] (t/T) | peak at x/L = 0.99 [mm] (t/T) |")
    print("| --- | --- | --- | --- |")
    for f, r in runs.items():
        for a, b in zip(r["eta_095"], r["eta_099"]):
            print(f"| {Path(f).name} | {a[0]} | {1e3 * a[1]:.2f} ({a[2]:.3f}) | {1e3 * b[1]:.2f} ({b[2]:.3f}) |")
    names = list(runs)
    for before, after in zip(names, names[1:]):
        for p in PROBES:
            d = [abs(x[1] - y[1]) / abs(x[1]) for x, y in zip(runs[before][p], runs[after][p])]
            dt = [abs(x[2] - y[2]) for x, y in zip(runs[before][p], runs[after][p])]
            if d:
                print(f"{Path(before).name} -> {Path(after).name}, {p}: peaks move {100 * max(d):.1f}% at most, "
                      f"their times {max(dt):.3f} T")


if __name__ == "__main__":
    main()
