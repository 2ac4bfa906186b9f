"""Draw drift.png from the records in this folder: per period, the mean
level at x/L = 1 and the crest there measured from it, at each frequency.
    python docs/data/lr1-sph-long-h6/plot.py"""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = Path(__file__).parent


def main():
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for path in sorted(HERE.glob("up_*.json")):
        run = json.loads(path.read_text())
        mean = np.array(run["mean"])[:, 2] * 1e3
        crest = np.array(run["max"])[:, 2] * 1e3 - mean
        k = np.arange(1, mean.size + 1)
        label = f"omega/omega_r = {run['omega_ratio']:g}"
        top.plot(k, mean, lw=0.9, label=label)
        bottom.plot(k, crest / np.mean(crest[-100:]), lw=0.9, label=label)
    top.set_ylabel("period mean of eta at x/L = 1 [mm]")
    bottom.set_ylabel("crest from the mean level at x/L = 1\n/ its mean over the last 100 periods [-]")
    bottom.set_ylim(0.5, 1.6)  # the 1.2 point starts on the modal system's large wave, 20 times its own
    bottom.set_xlabel("period")
    top.set_title(f"lr1 SPH at h/dx = {run['resolution']:g}, up branch, modal start: 300 periods")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    top.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(HERE / "drift.png", dpi=110)


if __name__ == "__main__":
    main()
