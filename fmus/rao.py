"""Response amplitude operators by frequency sweeps of the modal solver
(modal_core.sweep); never starts the SPH. Writes rao.csv and rao.png."""

import csv
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from fmus.progress import Progress
from modal_core.sweep import run_branch

COLUMNS = ("omega_ratio", "direction", "eta_095_max", "eta_099_max", "eta_100_max", "eta_100_min", "valid")
PROBES = (0.95, 0.99, 1.0)


def parse_range(text: str):
    """START:STOP:STEP (STOP included when on the grid) -> array of ratios."""
    try:
        start, stop, step = (float(x) for x in text.split(":"))
    except ValueError:
        raise ValueError(f"--omega-ratio must be START:STOP:STEP, got {text!r}") from None
    if not (start > 0 and stop >= start and step > 0 and np.isfinite([start, stop, step]).all()):
        raise ValueError(f"--omega-ratio needs 0 < START <= STOP and STEP > 0, got {text!r}")
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    if n > 10000:
        raise ValueError(f"--omega-ratio gives {n} frequencies; at most 10000")
    return start + step * np.arange(n)


def sweep(scene, ratios, direction="up", out_dir=".", n_periods=100, window=10) -> list:
    if scene.motion.sway is None or scene.motion.table is not None:
        raise ValueError("slosh rao sweeps the sway frequency: the scene needs [motion.sway]")
    if not (1 <= window <= n_periods):
        raise ValueError(f"--window must be in [1, --periods = {n_periods}], got {window}")
    branches = {"up": ["up"], "down": ["down"], "both": ["up", "down"], "none": ["none"]}[direction]
    cfg, mot = scene.modal_config(), scene.motion_config()
    x = [p * scene.tank.length for p in PROBES]
    progress = Progress(len(ratios) * len(branches), label="points", unit="")
    done = []

    def on_point(p):
        done.append(p)
        progress.update(len(done))

    def branch(d):
        order = ratios[::-1] if d == "down" else ratios
        return run_branch(cfg, mot, scene.omega_r, order, d, x, n_periods, window, on_point)

    with ThreadPoolExecutor(max_workers=len(branches)) as pool:
        results = list(pool.map(branch, branches))
    progress.close()
    rows = [{"omega_ratio": p.omega_ratio, "direction": p.direction,
             "eta_095_max": p.extremes[0, 0], "eta_099_max": p.extremes[1, 0],
             "eta_100_max": p.extremes[2, 0], "eta_100_min": p.extremes[2, 1], "valid": int(p.validity == 0)}
            for pts in results for p in pts]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "rao.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if k == "omega_ratio" else repr(float(v)) if k.startswith("eta") else v)
                        for k, v in r.items()})
    if scene.plots:
        from fmus.plots import plot_rao
        plot_rao(scene, rows, out / "rao.png")
    return rows
