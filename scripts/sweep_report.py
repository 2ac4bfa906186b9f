"""A sweep folder against the modal system: the Markdown table of its
points (as the data folders' READMEs give them), DIR/rao_vs_modal.png and
the jump frequencies of each branch.

    python scripts/sweep_report.py SCENE DIR --omega-ratio 0.8:1.3:0.02 [--probe 0.99] [--set key=value ...]

Per point: the crest at the probe (x/L = 1 unless --probe names 0.95 or
0.99, rao.csv's other crests; then the plot is
DIR/rao_vs_modal_x<probe>.png) with its 95% interval, the trough [mm] (at
x/L = 1 only, the one trough rao.csv keeps), the periods run, steady, the
wall time (DIR/walls.csv) and the modal system's crest and trough at the
same frequency and branch, with the point's difference from them ("left
its range" where the modal point is not valid; it is left out of the plot
too). The modal RAO is swept here over the whole --omega-ratio range with
continuation on both branches (the chains the SPH's modal starts came
from), at the modal defaults (300 periods, tol
0.005). Crests and troughs are from each period's mean level in both.

Where the folder keeps its points' series (DIR/series/, SPH points), the
table also gives the mean of each such point's last 10 periods (the fitted
limit of a point that is not steady extrapolates its drift), and the
script draws the series, period by period: the mean level at the probe and the
crest from it, one line a point (DIR/series_x<probe>.png)."""

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cosim.plots import draw_rao, legend_rao  # noqa: E402  (it chooses the Agg backend)
import matplotlib.pyplot as plt  # noqa: E402
from scene import load_scene  # noqa: E402
from studies.rao import _csv_rows, crest_column, parse_range, read_series, read_sweep, sweep  # noqa: E402
from studies.reproduce import bifurcation  # noqa: E402


LAST = 10  # periods: the mean of a point's last periods, beside its fitted limit, where its series is kept


def _order(r):
    return (r["direction"] != "up", r["omega_ratio"] if r["direction"] == "up" else -r["omega_ratio"])


def report(scene, folder, omega_ratio: str, probe: float = 1.0) -> tuple:
    """(Markdown table, {branch: (ratio before, ratio after) of its largest jump, ("missing", before,
    after) where the folder lacks points between them, or None below 3 points}, png path), for the
    crest at x/L = probe."""
    folder = Path(folder)
    crest = crest_column(probe)
    with_trough = probe == 1.0  # rao.csv keeps the trough at x/L = 1 only
    _, rows = read_sweep(folder)
    grid = parse_range(omega_ratio)
    with tempfile.TemporaryDirectory() as tmp:
        modal = sweep(scene, grid, "both", tmp, solver="modal", scheduler="serial")
    ref = {(m["direction"], f"{m['omega_ratio']:.6g}"): m for m in modal}
    walls = {(w["direction"], w["omega_ratio"]): w for w in _csv_rows(folder / "walls.csv")}
    series = read_series(folder)
    last = [f"mean of its last {LAST} periods [mm]"] if series else []
    head = [f"crest at x/L = {probe:g} [mm] (95% interval)", *last, *(["trough [mm]"] if with_trough else []), "periods",
            "steady", "wall", "modal crest" + (" / trough" if with_trough else "") + " [mm]", "against modal"]
    lines = ["| omega/omega_r | branch | " + " | ".join(head) + " |", "| --- " * (len(head) + 2) + "|"]
    for r in sorted(rows, key=_order):
        key = (r["direction"], f"{r['omega_ratio']:.6g}")
        m, w = ref.get(key), walls.get(key)
        cols = [crest, "eta_100_min"] if with_trough else [crest]
        run = series.get(key if not r["shared"] else ({"up": "down", "down": "up"}[key[0]], key[1]))
        tail = [f"{1e3 * run[crest][-LAST:].mean():.3f}" if run is not None else ""] if series else []
        cells = [f"{1e3 * r[crest]:.3f} ({1e3 * r[crest + '_lo']:.3f} - {1e3 * r[crest + '_hi']:.3f})", *tail,
                 *([f"{1e3 * r['eta_100_min']:.3f}"] if with_trough else []), str(r["periods"]),
                 "yes" if r["steady"] else "no", "" if w is None else f"{float(w['wall_s']) / 60:.0f} min"]
        if m is None:
            cells += ["", ""]
        elif not m["valid"]:
            cells += ["left its range", ""]
        else:
            cells += [" / ".join(f"{1e3 * m[c]:.3f}" for c in cols),
                      " / ".join(f"{100 * (r[c] / m[c] - 1):+.1f}%" for c in cols)]
        lines.append(f"| {key[1]} | {key[0]}{' (shared)' if r['shared'] else ''} | " + " | ".join(cells) + " |")
    step = float(grid[1] - grid[0]) if grid.size > 1 else 0.0
    jumps = {d: bifurcation(sorted(rows, key=_order), d) for d in ("up", "down")}
    jumps = {d: j if j is None or abs(j[1] - j[0]) < 1.5 * step else ("missing", *j) for d, j in jumps.items()}
    fig, ax = plt.subplots(figsize=(10, 5))
    kinds = draw_rao(ax, [m for m in modal if m["valid"]], crest, scene.fluid.depth, "modal", marker="s", ls="--")
    kinds |= draw_rao(ax, rows, crest, scene.fluid.depth, folder.name)
    ax.set_xlabel("omega/omega_r [-]")
    ax.set_ylabel(f"steady crest eta/h [-] at x/L = {probe:g}, from the mean level")
    ax.set_title(f"{scene.name}: {folder.name} against the modal system")
    ax.grid(alpha=0.3)
    legend_rao(ax, kinds)
    fig.tight_layout()
    png = folder / ("rao_vs_modal.png" if with_trough else f"rao_vs_modal_x{probe:g}.png")
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return "\n".join(lines), jumps, png


def draw_series(scene, folder, probe: float = 1.0):
    """(png path, keys drawn) of DIR/series_x<probe>.png: per period, the mean
    level [mm] at x/L = probe and the crest [mm] from it, for each point with
    a series; None where the folder keeps none."""
    folder = Path(folder)
    series = read_series(folder)
    if not series:
        return None
    crest = crest_column(probe)
    mean = crest.replace("_max", "_mean")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, len(series)))
    keys = sorted(series, key=lambda k: (k[0], float(k[1])))
    for key, colour in zip(keys, colours):
        s = series[key]
        k = s["period"]
        top.plot(k, 1e3 * s[mean], lw=0.9, color=colour, label=f"{key[0]} {key[1]}")
        bottom.plot(k, 1e3 * s[crest], lw=0.9, color=colour)
    top.set_ylabel(f"period mean of eta at x/L = {probe:g} [mm]")
    bottom.set_ylabel(f"crest from it at x/L = {probe:g} [mm]")
    bottom.set_xlabel("period")
    top.set_title(f"{scene.name}: {folder.name}, each point period by period")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    top.legend(fontsize="small", ncol=4, title="branch, omega/omega_r")
    fig.tight_layout()
    png = folder / f"series_x{probe:g}.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png, keys


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("folder")
    ap.add_argument("--omega-ratio", required=True, help="the sweep's range, start:stop:step")
    ap.add_argument("--probe", type=float, default=1.0, help="x/L of the crest reported: 0.95, 0.99 or 1")
    ap.add_argument("--set", action="append", default=[], help="scene overrides, as slosh rao's --set")
    a = ap.parse_args(argv)
    scene = load_scene(a.scene, [*a.set, "output.plots=false"])
    try:
        crest_column(a.probe)
    except ValueError as e:
        ap.error(f"--{e}")
    table, jumps, png = report(scene, a.folder, a.omega_ratio, a.probe)
    print(table)
    for d, j in jumps.items():
        where = ("fewer than 3 points" if j is None else f"not resolved: points missing between {j[1]:g} and "
                 f"{j[2]:g}" if j[0] == "missing" else f"between {j[0]:g} and {j[1]:g}")
        print(f"jump along the {d} branch: {where}")
    print(f"wrote {png}")
    drawn = draw_series(scene, a.folder, a.probe)
    if drawn is not None:
        print(f"wrote {drawn[0]} ({len(drawn[1])} points' series)")


if __name__ == "__main__":
    main()
