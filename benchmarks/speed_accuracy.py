"""Price and error of each knob that costs time (issue 5, item 1; the FFT
sums of the modal system are in modal_sums.py). The finest SPH resolution is
h/dx = 20, the finest that fits in an hour: h/dx = 40 has 4 times the
particles and half the time step, ~8 x 10 min here.

Case: lr1 sway at omega/omega_r = 0.9 (non-breaking), 6 s ramp, then
`periods` forcing periods; error = RMS over the last two periods of the
eta(x/L = 0.95) difference to the reference, over the reference's RMS.
- modal modes N = 4..64 against N = 128 (comm step 0.005 s, solver step automatic);
- modal communication step 0.005..0.08 s through the FMUs against DOP853
  with the exact forcing (N = 32), with the inputs extrapolated linearly
  (the default) and held over each step (run.inputs = "hold");
- SPH h/dx = 5, 10, 20 against h/dx = 20 and against the modal system
  (N = 128), and the observed order from the three;
- SPH communication step 0.005..0.04 s through the FMUs (h/dx = 5) against 0.005 s;
- dam break (Martin & Moyce, a = 2.25 in) at block h/dx = 10..80: front
  error against the experiment and against the finest, wall time.
Writes benchmarks/results/speed_accuracy.json and speed_accuracy.png (the
Pareto plot: error against wall time, every setting). Figures only.
    python benchmarks/speed_accuracy.py [--quick]"""

import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from common import mm_dam_break, mm_front_error
from scene import load_scene
from scene.solvers import modal_config, sph_config

BASE = ["motion.sway.omega_ratio=0.9", "output.plots=false"]


def rel_rms(t, x, t_ref, ref, window):
    m = t >= t[-1] - window
    r = np.interp(t[m], t_ref, ref)
    return float(np.sqrt(np.mean((x[m] - r) ** 2)) / np.sqrt(np.mean(r ** 2)))


def modal_series(modes, comm, t_end):
    from modal_core import ModalSolver
    from motion import Motion

    scene = load_scene("lr1", BASE + [f"modal.modes={modes}"])
    s, m = ModalSolver(modal_config(scene)), Motion(scene.motion_config())
    n = int(round(t_end / comm))
    t = comm * np.arange(n + 1)
    eta = np.empty(n + 1)
    x = [0.95 * scene.tank.length]
    t0 = time.perf_counter()
    for k in range(n + 1):
        eta[k] = s.elevation(x)[0]
        if k < n:
            s.advance(t[k], comm, m(t[k] + 0.5 * comm))  # midpoint hold: the N study sees no comm-step error
    return t, eta, time.perf_counter() - t0


def sph_series(resolution, t_end):
    from motion import Motion
    from sph_core import SPHSolver

    scene = load_scene("lr1", BASE + [f"sph.resolution={resolution}"])
    t0 = time.perf_counter()
    s, m = SPHSolver(sph_config(scene), [0.95 * scene.tank.length]), Motion(scene.motion_config())
    read = 0.01  # [s] between readings; the solver sizes its own steps in each (the motion passed exact)
    t, eta = [0.0], [s.elevations()[0]]
    for k in range(int(np.ceil(t_end / read - 1e-9))):
        s.advance(k * read, read, m)
        t.append((k + 1) * read)
        eta.append(s.elevations()[0])
    return np.array(t), np.array(eta), time.perf_counter() - t0, s.nf


def cosim_series(solver, comm, t_end, fmus, extra=()):
    from cosim.master import cosimulate

    scene = load_scene("lr1", BASE + [f"run.solvers=['{solver}']", f"run.t_end={t_end}", f"run.comm_step={comm}",
                                      "run.checkpoint_interval=0", *extra])
    t0 = time.perf_counter()
    r = cosimulate(scene, fmus)
    return r.time, r.signal(f"{solver}.eta_095"), time.perf_counter() - t0


def main(quick=False):
    from fmus.build import build_fmus
    from modal_core import solve_reference
    from motion import Motion

    scene = load_scene("lr1", BASE)
    T = 2 * np.pi / scene.motion.sway.omega
    periods = 1 if quick else 4
    t_end = scene.motion.ramp_duration + periods * T
    window = min(2 * T, periods * T)
    out = {"case": f"lr1, omega/omega_r = 0.9, ramp 6 s + {periods} periods; error: RMS over the last "
                   f"{window:.3g} s of eta(0.95) - reference, over the reference's RMS", "settings": []}

    def add(family, setting, err, wall, **extra):
        out["settings"].append({"family": family, "setting": setting, "error": err, "wall_s": wall, **extra})
        print(f"{family:18s} {setting:>10}: error {err:.3e}, wall {wall:.2f} s {extra or ''}", flush=True)

    # modal modes
    t_ref, ref, _ = modal_series(128, 0.005, t_end)
    for n in (4, 8, 16, 32, 64):
        t, e, w = modal_series(n, 0.005, t_end)
        add("modal modes", f"N={n}", rel_rms(t, e, t_ref, ref, window), w)
    # modal and SPH communication step through the FMUs
    with tempfile.TemporaryDirectory() as tmp:
        fmus = build_fmus(tmp)
        exact = solve_reference(modal_config(scene), Motion(scene.motion_config()),
                                np.linspace(0.0, t_end, int(t_end / 0.005) + 1))
        from modal_core import ModalSolver
        probe = ModalSolver(modal_config(scene))
        t_ex = np.linspace(0.0, t_end, len(exact))
        eta_ex = []
        for y in exact:
            probe.y[:] = y
            eta_ex.append(probe.elevation([0.95 * scene.tank.length])[0])
        eta_ex = np.array(eta_ex)
        for comm in (0.08, 0.04, 0.02, 0.01, 0.005):
            t, e, w = cosim_series("modal", comm, t_end, fmus)
            add("modal comm step", f"{comm}s", rel_rms(t, e, t_ex, eta_ex, window), w)
        for comm in (0.08, 0.04, 0.02, 0.01, 0.005):
            t, e, w = cosim_series("modal", comm, t_end, fmus, ["run.inputs='hold'"])
            add("modal comm step, held inputs", f"{comm}s", rel_rms(t, e, t_ex, eta_ex, window), w)
        sph_comm = {}
        for comm in ((0.02, 0.005) if quick else (0.04, 0.02, 0.01, 0.005)):
            sph_comm[comm] = cosim_series("sph", comm, t_end, fmus, ["sph.resolution=5"])
        t5, e5, _ = sph_comm[0.005]
        for comm, (t, e, w) in sph_comm.items():
            if comm != 0.005:
                add("sph comm step", f"{comm}s", rel_rms(t, e, t5, e5, window), w, reference="0.005 s")
    # SPH resolution
    runs = {r: sph_series(r, t_end) for r in ((5, 10) if quick else (5, 10, 20))}
    finest = max(runs)
    tf, ef, _, _ = runs[finest]
    for r, (t, e, w, nf) in runs.items():
        add("sph resolution", f"h/dx={r}", rel_rms(t, e, t_ref, ref, window), w, particles=nf,
            error_vs_finest=rel_rms(t, e, tf, ef, window) if r != finest else 0.0)
    if len(runs) == 3:
        amp = {r: np.sqrt(np.mean(runs[r][1][runs[r][0] >= runs[r][0][-1] - window] ** 2)) for r in runs}
        d1, d2 = abs(amp[5] - amp[10]), abs(amp[10] - amp[20])
        out["sph_observed_order_rms_amplitude"] = float(np.log2(d1 / d2)) if d2 > 0 else None
    # dam break
    dams = {r: mm_dam_break(r)[:4] for r in ((10, 20) if quick else (10, 20, 40, 80))}
    Tf, Zf, _, _ = dams[max(dams)]
    for r, (T_, Z, w, nf) in dams.items():
        add("dam break", f"h/dx={r}", mm_front_error(T_, Z), w, particles=nf,
            error_vs_finest=mm_front_error(T_, Z, (Tf, Zf)))
    res = Path(__file__).parent / "results"
    res.mkdir(exist_ok=True)
    name = "speed_accuracy_quick" if quick else "speed_accuracy"
    (res / f"{name}.json").write_text(json.dumps(out, indent=2))
    pareto(out, res / f"{name}.png")
    print(f"wrote {res / (name + '.json')} and {res / (name + '.png')}")
    return out


def pareto(out, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5.5))
    for fam in dict.fromkeys(s["family"] for s in out["settings"]):
        pts = [s for s in out["settings"] if s["family"] == fam and s["error"] > 0]
        ax.loglog([s["wall_s"] for s in pts], [s["error"] for s in pts], "o-", label=fam)
        for s in pts:
            ax.annotate(s["setting"], (s["wall_s"], s["error"]), fontsize=7)
    ax.set_xlabel("wall time [s] (2 cores)")
    ax.set_ylabel("relative RMS error of eta(0.95)")
    ax.set_title("speed against accuracy (lr1, omega/omega_r = 0.9; dam break: front)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
