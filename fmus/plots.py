"""Plots of a co-simulation and of a frequency sweep (matplotlib, PNG)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PROBE_LABELS = {"eta_095": "x/L = 0.95", "eta_099": "x/L = 0.99", "eta_100": "x/L = 1"}


def plot_run(scene, result, out_dir) -> list:
    out_dir = Path(out_dir)
    t = result.time
    solvers = [s for s in scene.run.solvers if f"{s}.eta_095" in result.columns]
    files = []
    fig, axes = plt.subplots(len(PROBE_LABELS), 1, sharex=True, figsize=(9, 7))
    for ax, (p, label) in zip(axes, PROBE_LABELS.items()):
        for s in solvers:
            ax.plot(t, result.signal(f"{s}.{p}") / scene.fluid.depth, label=s, lw=0.9)
        ax.set_ylabel(f"eta/h, {label}")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"{scene.name}: free-surface elevation at the probes (h = {scene.fluid.depth:g} m)")
    axes[-1].set_xlabel("t [s]")
    files.append(_save(fig, out_dir / "probes.png"))

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9, 6))
    for ax, (q, unit) in zip(axes, (("sway", "m"), ("heave", "m"), ("roll", "rad"))):
        ax.plot(t, result.signal(f"motion.{q}"), color="k", lw=0.9)
        ax.set_ylabel(f"{q} [{unit}]")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"{scene.name}: tank motion")
    axes[-1].set_xlabel("t [s]")
    files.append(_save(fig, out_dir / "motion.png"))

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9, 6))
    for ax, (q, unit) in zip(axes, (("force_x", "N"), ("force_y", "N"), ("moment", "N m"))):
        for s in solvers:
            ax.plot(t, result.signal(f"{s}.{q}"), label=s, lw=0.9)
        ax.set_ylabel(f"{q} [{unit}]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"{scene.name}: liquid loads on the tank (tank axes)")
    axes[-1].set_xlabel("t [s]")
    files.append(_save(fig, out_dir / "loads.png"))
    return files


def plot_rao(scene, rows, out_path, solver="modal") -> Path:
    fig, ax = plt.subplots(figsize=(8, 5))
    for direction in sorted({r["direction"] for r in rows}):
        pts = sorted((r for r in rows if r["direction"] == direction), key=lambda r: r["omega_ratio"])
        ax.plot([r["omega_ratio"] for r in pts], [r["eta_100_max"] / scene.fluid.depth for r in pts],
                "o-", ms=3, label=f"{solver}, {direction}")
    ax.set_xlabel("omega/omega_r")
    ax.set_ylabel("steady-state max eta/h at x/L = 1")
    ax.set_title(f"{scene.name}: response amplitude operator")
    ax.grid(alpha=0.3)
    ax.legend()
    return _save(fig, Path(out_path))


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
