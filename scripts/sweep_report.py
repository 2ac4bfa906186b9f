"""A sweep folder against the modal system: the Markdown table of its
points (as the data folders' READMEs give them), DIR/rao_vs_modal.png and
the jump frequencies of each branch.

    python scripts/sweep_report.py SCENE DIR --omega-ratio 0.8:1.3:0.02 [--set key=value ...]

Per point: the crest at x/L = 1 with its 95% interval and the trough [mm],
the periods run, steady, the wall time (DIR/walls.csv) and the modal
system's crest and trough at the same frequency and branch, with the
point's difference from them. The modal RAO is swept here over the whole
--omega-ratio range with continuation on both branches (the chains the
SPH's modal starts came from), at the modal defaults (300 periods, tol
0.005). Crests and troughs are from each period's mean level in both."""

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cosim.plots import draw_rao, legend_rao  # noqa: E402  (it chooses the Agg backend)
import matplotlib.pyplot as plt  # noqa: E402
from scene import load_scene  # noqa: E402
from studies.rao import _csv_rows, parse_range, read_sweep, sweep  # noqa: E402
from studies.reproduce import bifurcation  # noqa: E402


def _order(r):
    return (r["direction"] != "up", r["omega_ratio"] if r["direction"] == "up" else -r["omega_ratio"])


def report(scene, folder, omega_ratio: str) -> tuple:
    """(Markdown table, {branch: (ratio before, ratio after) of its largest jump, ("missing", before,
    after) where the folder lacks points between them, or None below 3 points}, png path)."""
    folder = Path(folder)
    _, rows = read_sweep(folder)
    grid = parse_range(omega_ratio)
    with tempfile.TemporaryDirectory() as tmp:
        modal = sweep(scene, grid, "both", tmp, solver="modal", scheduler="serial")
    ref = {(m["direction"], f"{m['omega_ratio']:.6g}"): m for m in modal}
    walls = {(w["direction"], w["omega_ratio"]): w for w in _csv_rows(folder / "walls.csv")}
    lines = ["| omega/omega_r | branch | crest at x/L = 1 [mm] (95% interval) | trough [mm] | periods | steady | "
             "wall | modal crest / trough [mm] | against modal |", "| --- " * 9 + "|"]
    for r in sorted(rows, key=_order):
        key = (r["direction"], f"{r['omega_ratio']:.6g}")
        m, w = ref.get(key), walls.get(key)
        crest, lo, hi, trough = (1e3 * r[k] for k in ("eta_100_max", "eta_100_max_lo", "eta_100_max_hi",
                                                       "eta_100_min"))
        wall = "" if w is None else f"{float(w['wall_s']) / 60:.0f} min"
        modal_cells = " | " if m is None else (
            f"{1e3 * m['eta_100_max']:.3f} / {1e3 * m['eta_100_min']:.3f} | "
            f"{100 * (r['eta_100_max'] / m['eta_100_max'] - 1):+.1f}% / "
            f"{100 * (r['eta_100_min'] / m['eta_100_min'] - 1):+.1f}%")
        lines.append(f"| {key[1]} | {key[0]}{' (shared)' if r['shared'] else ''} | {crest:.3f} ({lo:.3f} - {hi:.3f}) "
                     f"| {trough:.3f} | {r['periods']} | {'yes' if r['steady'] else 'no'} | {wall} | {modal_cells} |")
    step = float(grid[1] - grid[0]) if grid.size > 1 else 0.0
    jumps = {d: bifurcation(sorted(rows, key=_order), d) for d in ("up", "down")}
    jumps = {d: j if j is None or abs(j[1] - j[0]) < 1.5 * step else ("missing", *j) for d, j in jumps.items()}
    fig, ax = plt.subplots(figsize=(10, 5))
    kinds = draw_rao(ax, modal, "eta_100_max", scene.fluid.depth, "modal", marker="s", ls="--")
    kinds |= draw_rao(ax, rows, "eta_100_max", scene.fluid.depth, folder.name)
    ax.set_xlabel("omega/omega_r [-]")
    ax.set_ylabel("steady crest eta/h [-] at x/L = 1, from the mean level")
    ax.set_title(f"{scene.name}: {folder.name} against the modal system")
    ax.grid(alpha=0.3)
    legend_rao(ax, kinds)
    fig.tight_layout()
    fig.savefig(folder / "rao_vs_modal.png", dpi=110)
    plt.close(fig)
    return "\n".join(lines), jumps, folder / "rao_vs_modal.png"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("folder")
    ap.add_argument("--omega-ratio", required=True, help="the sweep's range, start:stop:step")
    ap.add_argument("--set", action="append", default=[], help="scene overrides, as slosh rao's --set")
    a = ap.parse_args(argv)
    scene = load_scene(a.scene, [*a.set, "output.plots=false"])
    table, jumps, png = report(scene, a.folder, a.omega_ratio)
    print(table)
    for d, j in jumps.items():
        where = ("fewer than 3 points" if j is None else f"not resolved: points missing between {j[1]:g} and "
                 f"{j[2]:g}" if j[0] == "missing" else f"between {j[0]:g} and {j[1]:g}")
        print(f"jump along the {d} branch: {where}")
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
