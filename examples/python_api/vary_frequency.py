"""Vary the sway frequency of lr1, run the modal system and the SPH on each,
and plot the crest at the wall from both (slosh's Python API, docs/api.md).

    python examples/python_api/vary_frequency.py [--out DIR] [--resolution 4] [--t-end 4]

Writes DIR/crest.png and prints one line per frequency."""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import slosh  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/python_api")
    ap.add_argument("--resolution", type=float, default=4, help="SPH h/dx")
    ap.add_argument("--t-end", type=float, default=4.0, help="simulated time [s]")
    ap.add_argument("--ratios", default="0.9,1.0,1.1", help="omega/omega_r, comma-separated")
    a = ap.parse_args(argv)
    ratios = [float(r) for r in a.ratios.split(",")]
    crest = {"modal": [], "sph": []}
    for ratio in ratios:
        sc = slosh.scene("lr1", **{"motion.sway.omega_ratio": ratio, "sph.resolution": a.resolution})
        r = slosh.run(sc, solvers=["modal", "sph"], t_end=a.t_end)  # nothing written to disk
        for solver in crest:
            crest[solver].append(r.comparison["solvers"][solver]["probes"]["eta_100"]["max"])
        pair = next(p for p in r.comparison["pairs"] if p["probe"] == "eta_100")
        print(f"omega/omega_r = {ratio:g}: crest at x/L = 1, modal {1e3 * crest['modal'][-1]:.2f} mm, "
              f"SPH {1e3 * crest['sph'][-1]:.2f} mm; SPH/modal amplitude {pair['amplitude_ratio']:.3f}")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for solver, values in crest.items():
        ax.plot(ratios, [1e3 * v for v in values], "o-", label=solver)
    ax.set_xlabel("omega / omega_r")
    ax.set_ylabel("crest at x/L = 1 [mm]")
    ax.set_title(f"lr1, {a.t_end:g} s, SPH h/dx = {a.resolution:g}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "crest.png", dpi=120)
    print(f"wrote {out / 'crest.png'}")
    return crest


if __name__ == "__main__":
    main()
