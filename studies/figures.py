"""Figures of `slosh reproduce` (PNG, matplotlib Agg): RAOs, free-surface
snapshots with the modal solution over the SPH particles, probe time
series. Each figure carries a caption line saying which solver, resolution
and number of periods produced it."""

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def _save(fig, path: Path, caption: str) -> Path:
    fig.text(0.01, 0.005, caption, fontsize=7, ha="left", va="bottom", wrap=True)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def rao(path, title, curves, column, depth, caption) -> Path:
    """curves: [(label, rows of rao.csv)]; markers as in cosim.plots.draw_rao."""
    from cosim.plots import draw_rao, legend_rao

    fig, ax = plt.subplots(figsize=(10, 4.8))
    kinds = set()
    for (label, rows), (marker, ls) in zip(curves, [("o", "-"), ("s", "--"), ("^", ":")] * 4):
        kinds |= draw_rao(ax, rows, column, depth, label, marker, ls)
    ax.set_xlabel("omega/omega_r [-]")
    ax.set_ylabel(f"steady crest eta/h [-] ({column}), from the mean level")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    legend_rao(ax, kinds)
    return _save(fig, Path(path), caption)


def snapshots(path, title, panels, length, depth, caption, density=1000.0, g=9.81) -> Path:
    """panels: [(t, sph_x, sph_y, modal_x, modal_eta or None, sph_p)]: particles
    coloured by p / (rho g h) (one colour scale for all panels, from the 1st
    to the 99th percentile of all their pressures) and, as diamonds, the
    modal free surface h + eta."""
    fig = plt.figure(figsize=(9.4, 1.6 * len(panels) + 0.6))
    grid = fig.add_gridspec(len(panels), 2, width_ratios=(60, 1))
    axes = [fig.add_subplot(grid[0, 0])]
    axes += [fig.add_subplot(grid[i, 0], sharex=axes[0]) for i in range(1, len(panels))]
    scale = density * g * depth
    lo, hi = np.percentile(np.concatenate([p for *_, p in panels]) / scale, (1, 99))
    for ax, (t, x, y, mx, meta, p) in zip(axes, panels):
        dots = ax.scatter(x, y, s=min(8.0, max(1.5, 4000 / x.size)), c=p / scale, cmap="viridis", vmin=lo, vmax=hi,
                          lw=0, label="SPH particles")
        if meta is not None:
            ax.plot(mx, depth + meta, "kd", ms=3, mfc="none", label="modal h + eta")
        ax.set_ylabel("y [m]")
        ax.set_xlim(0, length)
        ax.set_ylim(0, max(2.2 * depth, float(max(y.max(), (depth + meta).max() if meta is not None else 0)) * 1.05))
        ax.text(0.01, 0.85, f"t = {t:.2f} s", transform=ax.transAxes, fontsize=8)
        if ax is not axes[-1]:
            ax.tick_params(labelbottom=False)
    ax.set_xlabel("x [m]")
    axes[0].set_title(title)
    axes[0].legend(fontsize=7, loc="upper right")
    fig.colorbar(dots, cax=fig.add_subplot(grid[:, 1]), label="p / (rho g h) [-]")
    return _save(fig, Path(path), caption)


def series(path, title, curves, depth, caption) -> Path:
    """curves: [(label, t, eta)] at one probe."""
    fig, ax = plt.subplots(figsize=(9, 4))
    for label, t, eta in curves:
        ax.plot(t, eta / depth, lw=0.8, label=label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("eta/h [-]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, Path(path), caption)
