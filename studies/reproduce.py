"""`slosh reproduce`: the paper's comparisons (Figs. 3-13) regenerated as PNG
and a Markdown report with a table of metrics.

RAOs come from the sweeps of studies/rao.py (both branches, modal and SPH);
snapshots and time series from the two solvers driven in lockstep by the
same kinematics (exact at each SPH step; the modal system holds them over
the step and sub-steps). QUICK is coarse (h/dx = 4, a few SPH periods per
point) and is run by a test; FULL is the setting of a production run, and
takes the SPH RAOs from the sweep folders committed in a clone's docs/data
(COMMITTED) where they exist, instead of recomputing them for days."""

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from studies import figures
from scene import load_scene
from scene.solvers import modal_config, sph_config


@dataclass(frozen=True)
class Settings:
    name: str
    sph_resolution: float
    modes: int
    modal_ratios: dict        # scene -> (start, stop, step) of the modal RAO
    modal_periods: int        # most periods per modal RAO point
    sph_ratios: dict          # scene -> ratios of the SPH RAO
    sph_periods: int          # most periods per SPH RAO point
    window: int               # steady periods / extremes window
    snapshot_periods: float   # forcing periods run before the snapshot period
    beating_periods: tuple    # (modal, SPH) periods of Fig. 7
    general_t_end: float      # [s] of Figs. 8-9
    insean_periods: int       # forcing periods after the ramp of the INSEAN runs (Figs. 12-13: the last one)
    committed: bool = False   # take the SPH RAOs from committed sweep folders (COMMITTED) where they exist


QUICK = Settings("quick", 4.0, 32,
                 {"lr1": (0.8, 1.3, 0.02), "lr2": (0.8, 1.3, 0.02), "insean": (0.9, 1.5, 0.05)}, 100,
                 {"lr1": (0.95, 1.1), "lr2": (0.95, 1.1), "insean": (1.231, 1.319)}, 3, 2,
                 2.0, (200, 8), 20.0, 4)
FULL = Settings("full", 20.0, 64,
                {"lr1": (0.8, 1.3, 0.01), "lr2": (0.8, 1.3, 0.01), "insean": (0.9, 1.5, 0.01)}, 400,
                {"lr1": tuple(np.round(np.arange(0.8, 1.301, 0.02), 3)),
                 "lr2": tuple(np.round(np.arange(0.8, 1.301, 0.02), 3)),
                 "insean": tuple(np.round(np.arange(0.9, 1.501, 0.04), 3))}, 100, 5,
                 20.0, (2000, 400), 120.0, 12, committed=True)

FIGURES = tuple(range(3, 14))  # the paper's figures that reproduce makes


def parse_figures(value):
    """--figures "3,10,11" (or [3, 10, 11]) -> (3, 10, 11); None or "" -> every
    figure. ValueError (one line, naming the option) for a number outside FIGURES."""
    if value is None or value == "":
        return FIGURES
    try:
        wanted = sorted({int(v) for v in (value.split(",") if isinstance(value, str) else value)})
    except (TypeError, ValueError):
        raise ValueError(f"--figures: = {value!r} is not a list of figure numbers: allowed "
                         f"{FIGURES[0]}-{FIGURES[-1]}, comma-separated") from None
    bad = [n for n in wanted if n not in FIGURES]
    if bad:
        raise ValueError(f"--figures: {bad[0]} is out of range: allowed {FIGURES[0]}-{FIGURES[-1]}")
    return tuple(wanted)


DATA = Path(__file__).resolve().parents[1] / "docs" / "data"  # a clone's committed sweeps (not in an installed wheel)
COMMITTED = {"lr1": "lr1-sph-rao-h10-mirror", "insean": "insean-sph-rao-h6-shifting"}  # scene -> its SPH sweep folder


def committed_sph(name, data=None):
    """(rows, label, source) of the committed SPH sweep of scene `name`, or
    None where the folder is missing or holds no point. label: the figure's
    legend; source: the folder, its resolution, walls, points and the commit
    that last changed it (git log; "not committed" outside git). A folder
    whose sweep ran in parts (part-*/, not merged yet) gives their rows together."""
    import subprocess

    from studies.rao import read_sweep

    folder = Path(DATA if data is None else data) / COMMITTED.get(name, "")
    parts = [folder] + sorted(folder.glob("part-*"))  # a sweep run in parts, not merged yet: their rows together
    if name not in COMMITTED or not any((p / "rao.csv").exists() for p in parts):
        return None
    ident, rows = {}, []
    for part in parts:
        got, part_rows = read_sweep(part)
        ident = ident or got
        rows += part_rows
    if not rows:
        return None
    try:
        commit = subprocess.run(["git", "log", "-1", "--format=commit %h of %cs", "--", "."], cwd=folder,
                                capture_output=True, text=True, timeout=30).stdout.strip() or "not committed"
    except (OSError, subprocess.SubprocessError):
        commit = "not committed"
    res = ident.get("sph.resolution")
    shifting = ", shifting" if ident.get("sph.shifting") else ""
    label = f"SPH h/dx = {res:g}{shifting}"
    source = (f"docs/data/{folder.name}: h/dx = {res:g}, walls {ident.get('sph.walls')}{shifting}, "
              f"{len(rows)} points (--periods {ident.get('--periods')}), {commit}")
    return rows, label, source


def _scene(name, settings, extra=()):
    return load_scene(name, [f"sph.resolution={settings.sph_resolution}", f"modal.modes={settings.modes}",
                             "output.plots=false", *extra])


def bifurcation(rows, direction):
    """(ratio before, ratio after) of the largest jump of eta_100_max along a branch
    (down along 'up', up along 'down') among its valid points, or None below 3 of them."""
    pts = [r for r in rows if r["direction"] == direction and r["valid"]]
    if len(pts) < 3:
        return None
    v = np.array([r["eta_100_max"] for r in pts])
    jump = v[1:] / np.maximum(v[:-1], 1e-12)
    i = int(np.argmin(jump) if direction == "up" else np.argmax(jump))
    return pts[i]["omega_ratio"], pts[i + 1]["omega_ratio"]


def _rao(name, settings, out, scheduler, metrics, times):
    from studies.rao import parse_range, sweep

    t0 = time.perf_counter()
    scene = _scene(name, settings)
    start, stop, step = settings.modal_ratios[name]
    modal = sweep(scene, parse_range(f"{start}:{stop}:{step}"), "both", out / f"rao_{name}_modal",
                  settings.modal_periods, settings.window, "modal", scheduler="serial")
    found = committed_sph(name) if settings.committed else None
    if found is None:
        sph = sweep(scene, np.array(settings.sph_ratios[name]), "both", out / f"rao_{name}_sph",
                    settings.sph_periods, settings.window, "sph", scheduler=scheduler)
        label = f"SPH h/dx = {settings.sph_resolution:g}"
        source = f"computed here, h/dx = {settings.sph_resolution:g}, <= {settings.sph_periods} periods a point"
    else:
        sph, label, source = found
    metrics.append((name, "sph", "RAO data", source))
    for solver, rows in (("modal", modal), ("sph", sph)):
        for d in ("up", "down"):
            b = bifurcation(rows, d)
            metrics.append((name, solver, f"bifurcation, {d} branch (jump between omega/omega_r)",
                            "-" if b is None else f"{b[0]:.3g} -> {b[1]:.3g}"))
        metrics.append((name, solver, "points not steady / out of range",
                        f"{sum(1 - r['steady'] for r in rows)} / {sum(1 - r['valid'] for r in rows)} of {len(rows)}"))
    by_key = {(r["direction"], round(r["omega_ratio"], 6)): r for r in modal if r["valid"]}  # in range only
    for col in ("eta_100_max", "eta_099_max", "eta_095_max"):
        diffs = [s[col] / by_key[(s["direction"], round(s["omega_ratio"], 6))][col] - 1 for s in sph
                 if (s["direction"], round(s["omega_ratio"], 6)) in by_key and s["valid"]]
        if diffs:
            metrics.append((name, "sph vs modal", f"steady {col}: SPH/modal - 1 at the SPH points",
                            f"mean {np.mean(diffs):+.1%}, range {min(diffs):+.1%} .. {max(diffs):+.1%}"))
    times[f"rao {name}"] = time.perf_counter() - t0
    return scene, modal, (sph, label, source)


def lockstep(scene, t_end, snap_times=(), probe=0.95, profile_points=49, probes=(), record_dt=0.02):
    """SPH and modal driven by the same kinematics to t_end. Returns the time
    series of eta at x/L = probe (both, every record_dt and at each snap time)
    and of SPH eta at x/L = probes ("sph_probes", one column each) and, at each
    snap time, the particles with their pressure, the modal profile and the SPH
    surface profile. Between two records the SPH takes its own steps and the
    modal system sub-steps of at most the SPH's nominal step, the kinematics
    exact at each step's start."""
    from modal_core import ModalSolver
    from motion import Motion
    from sph_core import SPHFailure, SPHSolver

    L = scene.tank.length
    grid = np.linspace(0.0, L, profile_points)
    xs = np.concatenate([[probe * L], np.asarray(probes, dtype=float) * L])
    sph = SPHSolver(sph_config(scene), np.concatenate([xs, grid]))
    modal, motion = ModalSolver(modal_config(scene)), Motion(scene.motion_config())
    snap_times = sorted(t for t in snap_times if t <= t_end)
    nodes = np.unique(np.concatenate([np.arange(0.0, t_end, record_dt), snap_times, [t_end]]))
    nodes = nodes[np.concatenate([[True], np.diff(nodes) > 1e-9])]
    t_rec, e_sph, e_modal, e_probes, snaps = [], [], [], [], []

    def snap(t, eta, valid):
        return {"t": t, "x": sph.S[0].copy(), "y": sph.S[1].copy(), "p": sph.snapshot()["p"], "grid": grid,
                "modal": modal.elevation(grid) if valid else None, "sph": eta[xs.size:].copy()}

    pending = list(snap_times)
    failure = ""
    for k, t in enumerate(nodes):
        eta = sph.elevations()
        valid = modal.validity().ok
        t_rec.append(t)
        e_sph.append(eta[0])
        e_probes.append(eta[1:xs.size].copy())
        e_modal.append(modal.elevation([probe * L])[0] if valid else np.nan)
        if pending and t >= pending[0] - 1e-9:
            pending.pop(0)
            snaps.append(snap(t, eta, valid))
        if k + 1 == nodes.size:
            break
        dt = nodes[k + 1] - t
        try:
            sph.advance(t, dt, motion)
        except SPHFailure as exc:  # keep the state it failed in as the last panel
            failure = str(exc)
            snaps.append(snap(sph.t, sph.elevations(), modal.validity().ok))
            break
        m = int(math.ceil(dt / sph.dt - 1e-9))
        for j in range(m):
            modal.advance(t + j * dt / m, dt / m, motion(t + j * dt / m))
    return {"t": np.array(t_rec), "sph": np.array(e_sph), "modal": np.array(e_modal), "snaps": snaps,
            "sph_probes": np.array(e_probes).reshape(len(t_rec), len(probes)),
            "failure": failure, "particles": sph.nf, "t_reached": sph.t}


def bore_table(t, eta, period, depth):
    """Per forcing period k (t in [k T, (k+1) T)) and probe (columns of eta):
    the arrival of the bore front, the time of the steepest rise of eta
    there (largest d eta/dt, central differences of the record), counted
    from the period's start [s], and the peak eta/h. Periods the run did
    not complete are left out."""
    rate = np.gradient(eta, t, axis=0)
    rows = []
    for k in range(int(np.floor(t[-1] / period + 1e-9))):
        inside = (t >= k * period) & (t < (k + 1) * period)
        cells = [(float(t[inside][np.argmax(r)] - k * period), float(e.max()) / depth)
                 for e, r in zip(eta[inside].T, rate[inside].T)]
        rows.append((k + 1, cells))
    return rows


def _snap_times(scene, periods_before, n_panels=4):
    """n_panels instants of the sway period that starts periods_before periods
    after the ramp, and the end of that period [s]."""
    T = 2 * math.pi / scene.motion.sway.omega
    t0 = scene.motion.ramp_duration + periods_before * T
    return [t0 + i * T / n_panels for i in range(n_panels)], t0 + T


def _profile_metric(snaps, depth):
    d = [np.sqrt(np.mean((s["sph"] - s["modal"]) ** 2)) / depth for s in snaps if s["modal"] is not None]
    return f"{np.mean(d):.3f}" if d else "modal out of range"


def _caption(scene, settings, what, particles=None):
    s = f"{settings.name} settings: {what}; modal N = {settings.modes}"
    if particles is not None:
        s += f"; SPH h/dx = {settings.sph_resolution:g} ({particles} particles), nu_sph = {scene.sph.viscosity:g} m^2/s"
    return s


def reproduce(settings: Settings, out_dir, scheduler="local", figures_wanted=FIGURES) -> dict:
    """The figures numbered in figures_wanted (parse_figures), report.md and
    report.json on what they computed. A pair of figures from one run (8-9,
    10-11) is made together."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    metrics, times, files, bores = [], {}, {}, {}
    want = {f"fig{n:02d}" for n in figures_wanted}

    # Figs. 3 and 6: RAO at x/L = 1, L&R configurations 1 and 2
    for name, fig in (("lr1", "fig03"), ("lr2", "fig06")):
        if fig not in want:
            continue
        scene, modal, (sph, label, source) = _rao(name, settings, out, scheduler, metrics, times)
        files[fig] = figures.rao(
            out / f"{fig}_rao_{name}.png", f"{name}: response amplitude operator at x/L = 1",
            [("modal", modal), (label, sph)], "eta_100_max", scene.fluid.depth,
            _caption(scene, settings, f"modal <= {settings.modal_periods} periods a point; SPH: {source}"))
        times[fig] = times[f"rao {name}"]

    # Figs. 4 and 5: lr1 snapshots at omega/omega_r = 1.02 and 1.08
    for ratio, fig in ((1.02, "fig04"), (1.08, "fig05")):
        if fig not in want:
            continue
        files[fig], run, scene = _snapshot_case("lr1", ratio, fig, settings, out, times)
        metrics.append(("lr1", "sph vs modal", f"surface profile RMS difference / h, omega/omega_r = {ratio}",
                        _profile_metric(run["snaps"], scene.fluid.depth)))

    # Fig. 7: subharmonic beating, lr2 at omega/omega_r = 0.99, x/L = 0.95
    if "fig07" in want:
        t0 = time.perf_counter()
        scene = _scene("lr2", settings, ["motion.sway.omega_ratio=0.99"])
        T = 2 * math.pi / scene.motion.sway.omega
        long_modal = _modal_series(scene, settings.beating_periods[0] * T)
        run = lockstep(scene, settings.beating_periods[1] * T)
        files["fig07"] = figures.series(
            out / "fig07_beating_lr2_0.99.png", "lr2, omega/omega_r = 0.99: eta at x/L = 0.95",
            [("modal", *long_modal), (f"SPH h/dx = {settings.sph_resolution:g}", run["t"], run["sph"])],
            scene.fluid.depth, _caption(scene, settings, f"modal {settings.beating_periods[0]} periods, SPH "
                                        f"{settings.beating_periods[1]} periods", run["particles"]))
        metrics.append(("lr2", "modal", "modulation period of the per-period maxima at x/L = 0.95 [forcing periods]",
                        _modulation(long_modal, T, scene.motion.ramp_duration)))
        times["fig07"] = time.perf_counter() - t0

    # Figs. 8 and 9: general 2D motion
    if want & {"fig08", "fig09"}:
        t0 = time.perf_counter()
        scene = _scene("general2d", settings)
        T = 2 * math.pi / scene.motion.sway.omega
        t_end = settings.general_t_end
        snap = [t_end - T + i * T / 4 for i in range(4)]
        run = lockstep(scene, t_end, snap)
        files["fig08"] = figures.series(
            out / "fig08_general2d_095.png", "general 2D motion: eta at x/L = 0.95",
            [("modal", run["t"], run["modal"]), (f"SPH h/dx = {settings.sph_resolution:g}", run["t"], run["sph"])],
            scene.fluid.depth, _caption(scene, settings, f"{t_end:g} s", run["particles"]))
        files["fig09"] = figures.snapshots(
            out / "fig09_snapshots_general2d.png", "general 2D motion: SPH particles, modal h + eta",
            [(s["t"], s["x"], s["y"], s["grid"], s["modal"], s["p"]) for s in run["snaps"]], scene.tank.length,
            scene.fluid.depth, _caption(scene, settings, f"last period of {t_end:g} s", run["particles"]),
            density=scene.fluid.density)
        half = run["t"] >= 0.5 * t_end
        diff = run["sph"][half] - run["modal"][half]
        metrics.append(("general2d", "sph vs modal", "RMS difference / RMS of modal at x/L = 0.95, second half",
                        f"{np.sqrt(np.nanmean(diff ** 2)) / np.sqrt(np.nanmean(run['modal'][half] ** 2)):.3f}"))
        metrics.append(("general2d", "sph vs modal", "surface profile RMS difference / h, last period",
                        _profile_metric(run["snaps"], scene.fluid.depth)))
        times["fig08"] = times["fig09"] = time.perf_counter() - t0

    # Figs. 10-13: INSEAN, RAOs at x/L = 0.99 and 0.95, snapshots at 1.231 and 1.319
    if want & {"fig10", "fig11"}:
        scene, modal, (sph, label, source) = _rao("insean", settings, out, scheduler, metrics, times)
        for fig, col, x in (("fig10", "eta_099_max", "0.99"), ("fig11", "eta_095_max", "0.95")):
            files[fig] = figures.rao(
                out / f"{fig}_rao_insean_{x}.png", f"INSEAN: response amplitude operator at x/L = {x}",
                [("modal", [r for r in modal if r["valid"]]), (label, sph)],
                col, scene.fluid.depth,
                _caption(scene, settings, f"modal points out of range left out "
                         f"({sum(1 - r['valid'] for r in modal)} of {len(modal)}); SPH: {source}"))
            times[fig] = times["rao insean"]
    for ratio, fig in ((1.231, "fig12"), (1.319, "fig13")):
        if fig not in want:
            continue
        files[fig], run, scene = _snapshot_case("insean", ratio, fig, settings, out, times,
                                                periods=settings.insean_periods, probes=BORE_PROBES)
        flagged = sum(s["modal"] is None for s in run["snaps"])
        metrics.append(("insean", "modal", f"snapshots at omega/omega_r = {ratio} where the modal state left its range",
                        f"{flagged} of {len(run['snaps'])}"))
        metrics.append(("insean", "sph", f"omega/omega_r = {ratio}: time reached of ramp + {settings.insean_periods} "
                        f"periods", f"{run['t_reached']:.2f} of {run['t_end']:.2f} s"
                        + (f" (stopped: {run['failure']})" if run["failure"] else "")))
        bores[ratio] = (run, bore_table(run["t"], run["sph_probes"], run["period"], scene.fluid.depth))

    report = _report(settings, files, metrics, times) + (_bore_report(settings, bores) if bores else "")
    (out / "report.md").write_text(report)
    (out / "report.json").write_text(json.dumps({"settings": asdict(settings), "metrics": metrics,
                                                 "wall_s": times, "files": {k: str(v) for k, v in files.items()}},
                                                indent=2, default=str))
    return {"files": files, "metrics": metrics, "times": times}


def _snapshot_case(name, ratio, fig, settings, out, times, periods=None, probes=()):
    """Four instants of one period after the ramp and settings.snapshot_periods
    (or in the last of `periods` after the ramp): SPH particles coloured by
    pressure, with the modal free surface where the modal state is in range;
    the run also records SPH eta at x/L = probes."""
    t0 = time.perf_counter()
    scene = _scene(name, settings, [f"motion.sway.omega_ratio={ratio}"])
    T = 2 * math.pi / scene.motion.sway.omega
    snap, t_end = _snap_times(scene, settings.snapshot_periods if periods is None else periods - 1)
    run = lockstep(scene, t_end, snap, probes=probes, record_dt=min(0.02, T / 200))
    run["t_end"], run["period"] = t_end, T
    path = figures.snapshots(
        out / f"{fig}_snapshots_{name}_{ratio}.png",
        f"{name}, omega/omega_r = {ratio}: SPH particles, modal h + eta (where in range)",
        [(s["t"], s["x"], s["y"], s["grid"], s["modal"], s["p"]) for s in run["snaps"]], scene.tank.length,
        scene.fluid.depth, _caption(scene, settings, (f"ramp + {settings.snapshot_periods:g} periods" if periods is None
                                                      else f"the last of ramp + {periods} periods")
                                    + (f"; SPH stopped: {run['failure']}" if run["failure"] else ""),
                                    run["particles"]), density=scene.fluid.density)
    times[fig] = time.perf_counter() - t0
    return path, run, scene


def _modal_series(scene, t_end):
    """eta at x/L = 0.95 of the modal system alone (exact forcing at each solver step)."""
    from modal_core import ModalSolver
    from motion import Motion

    s, m = ModalSolver(modal_config(scene)), Motion(scene.motion_config())
    dt = 0.02
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    out = np.empty_like(t)
    x = [0.95 * scene.tank.length]
    for i, ti in enumerate(t):
        out[i] = s.elevation(x)[0]
        s.advance(ti, dt, m(ti + 0.5 * dt))
    return t, out


def _modulation(series, T, ramp):
    """Dominant period (in forcing periods) of the sequence of per-period maxima after the ramp."""
    t, eta = series
    k = np.floor((t - ramp) / T).astype(int)
    maxima = np.array([eta[k == i].max() for i in range(1, k.max()) if np.any(k == i)])
    if maxima.size < 16:
        return "run too short"
    spec = np.abs(np.fft.rfft(maxima - maxima.mean()))
    f = np.fft.rfftfreq(maxima.size)
    i = int(np.argmax(spec[1:]) + 1)
    return f"{1 / f[i]:.1f} (paper: 18)"


BORE_PROBES = (0.95, 0.99, 1.0)  # x/L of the bore table (the paper's probes)


def _bore_report(settings, bores) -> str:
    """report.md section: per INSEAN case and forcing period, bore arrival and peak at the probes."""
    lines = ["", f"## INSEAN bores (SPH, h/dx = {settings.sph_resolution:g})", "",
             "Per forcing period k (t from (k-1) T to k T, the ramp included): the arrival of the bore "
             "front at each probe (the time of the steepest rise of eta there), counted from the start of "
             "the period, and the peak eta/h."]
    for ratio, (run, rows) in bores.items():
        lines += ["", f"omega/omega_r = {ratio}: T = {run['period']:.3f} s, run to t = {run['t_reached']:.2f} s "
                  f"of {run['t_end']:.2f} s, {run['particles']} particles"
                  + (f"; stopped: {run['failure']}" if run["failure"] else ""), "",
                  "| period | " + " | ".join(f"x/L = {x:g}: arrival [s], peak eta/h" for x in BORE_PROBES) + " |",
                  "|---|" + "---|" * len(BORE_PROBES)]
        lines += [f"| {k} | " + " | ".join(f"{a:.3f}, {p:.2f}" for a, p in cells) + " |" for k, cells in rows]
    return "\n".join(lines) + "\n"


def _report(settings, files, metrics, times) -> str:
    lines = [f"# slosh reproduce ({settings.name})", "",
             f"SPH h/dx = {settings.sph_resolution:g}, modal N = {settings.modes}; modal RAO <= "
             f"{settings.modal_periods} periods per point, SPH RAO <= {settings.sph_periods}, steady over "
             f"{settings.window} periods. Wall times on this machine.", "",
             "| figure | file | wall [s] |", "|---|---|---|"]
    for fig in sorted(files):
        lines.append(f"| {fig} | {Path(files[fig]).name} | {times.get(fig, float('nan')):.1f} |")
    lines += ["", "## Metrics", "", "| case | solver | metric | value |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in metrics]
    lines += ["", "Points out of range are those where the modal state left its range (breaking, dry bed) "
              "or the SPH run failed: there the two solvers part and the RAO figures leave the modal points "
              "out. SPH/modal differences at points that are not steady compare transients, not the solvers."]
    return "\n".join(lines) + "\n"
