"""Plots of a co-simulation and of a frequency sweep (matplotlib, PNG)."""

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PROBE_LABELS = {"eta_095": "x/L = 0.95", "eta_099": "x/L = 0.99", "eta_100": "x/L = 1"}


def _panels(t, panels, title, path, marks=()):
    """One figure of stacked panels; panels: [(ylabel, [(label, y), ...]), ...];
    marks: [(time, label)] drawn as vertical lines on every panel. The legend
    lies outside the axes, right of the top panel."""
    fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(10, 2.3 * len(panels)))
    for ax, (ylabel, curves) in zip(axes, panels):
        for label, y in curves:
            ax.plot(t, y, label=label, lw=0.9)
        for i, (tm, label) in enumerate(marks):
            ax.axvline(tm, color="k", ls="--", lw=0.8, label=label if ax is axes[0] else None)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    if any(label for _, curves in panels for label, _ in curves) or marks:
        axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    return _save(fig, path)


def plot_run(scene, result, out_dir, report=None) -> list:
    """probes.png, motion.png, loads.png (and with [sensors] pressures.png,
    and impacts.png from the report's impact statistics); a solver's curves
    end at its flag (cosim.master.Flag), which is marked by a dashed line."""
    out_dir = Path(out_dir)
    t = result.time
    solvers = [s for s in scene.run.solvers if f"{s}.eta_095" in result.columns]
    marks = [(f.time, f"{f.solver} invalid, t = {f.time:.4g} s") for f in result.flags]

    def valid(s, q):
        y = result.signal(f"{s}.{q}").copy()
        flag = result.flag(s)
        if flag is not None:
            y[t >= flag.time - 1e-9] = np.nan
        return y

    h = scene.fluid.depth
    who = f"{scene.name} ({', '.join(solvers) or ('ship alone' if scene.ship else 'motion only')})"
    probes = [(f"eta/h [-], {label}", [(s, valid(s, p) / h) for s in solvers])
              for p, label in PROBE_LABELS.items()]
    motion = [(f"{q} [{unit}]", [(who_, result.signal(f"{who_}.{q}"))
                                 for who_ in ("motion", "ship") if f"{who_}.{q}" in result.columns])
              for q, unit in (("sway", "m"), ("heave", "m"), ("roll", "rad"), ("tank_moment", "N m"))]
    motion = [panel for panel in motion if panel[1]]  # the ship computes the roll: roll and tank_moment from it
    loads = [(f"{q} [{unit}]", [(s, valid(s, q)) for s in solvers])
             for q, unit in (("force_x", "N"), ("force_y", "N"), ("moment", "N m"))]
    figures = [(probes, f"{who}: free-surface elevation at the probes (h = {h:g} m)", "probes.png", marks),
               (motion, f"{who}: tank motion" + (" (ship roll)" if scene.ship else ""), "motion.png", ()),
               (loads, f"{who}: liquid loads on the tank (tank axes)", "loads.png", marks)]
    if scene.sensors:  # a panel a sensor: each solver's pressure at the communication points, the SPH's peaks
        sensors = [(f"p [Pa], {p.name} ({p.x:g}, {p.y:g}) m",
                    [(s + label, valid(s, q)) for s in solvers for q, label in
                     ((f"p_{p.name}", ""), (f"p_{p.name}_peak", ", peak in step"))
                     if f"{s}.{q}" in result.columns]) for p in scene.sensors]
        figures.append((sensors, f"{who}: pressure at the sensors", "pressures.png", marks))
    files = [_panels(t, panels, title, out_dir / name, m) for panels, title, name, m in figures
             if solvers or name == "motion.png"]  # a ship alone: no liquid
    if report and report.get("sensors"):
        files.append(plot_impacts(report["sensors"], f"{who}: impact peaks at the sensors", out_dir / "impacts.png"))
    return files


def plot_impacts(sensors, title, path):
    """Exceedance probability of the impact peaks, one panel a sensor: each
    solver's peaks (Weibull plotting positions) and its generalized Pareto
    fit where it has one (cosim.impacts)."""
    from cosim.impacts import exceedance_model

    fig, axes = plt.subplots(1, len(sensors), figsize=(4.2 * len(sensors), 3.6), squeeze=False)
    for ax, (name, per) in zip(axes[0], sensors.items()):
        unmodelled = [k for k, v in per.items() if isinstance(v, dict) and v.get("impacts", {}).get("modelled") is False]
        for solver, st in ((k, v["impacts"]) for k, v in per.items() if isinstance(v, dict) and "impacts" in v):
            if solver in unmodelled or not st["count"]:
                continue
            peak, prob = np.array(st["exceedance"]).T
            line, = ax.semilogy(peak, prob, "o", ms=3, label=f"{solver}: {st['count']} impacts")
            fit = st["generalized_pareto"]
            if fit is not None:
                p = np.linspace(st["threshold_pa"], peak.max() * 1.2, 100)
                ax.semilogy(p, exceedance_model(fit, st["threshold_pa"], p), color=line.get_color(), lw=1,
                            label=f"GPD xi = {fit['xi']:.2f}, sigma = {fit['sigma_pa']:.3g} Pa")
        ax.set_title(f"{name} ({per['x_m']:g}, {per['y_m']:g}) m", fontsize="small")
        ax.set_xlabel("peak pressure [Pa]")
        ax.grid(alpha=0.3, which="both")
        if ax.has_data():
            ax.legend(fontsize="x-small")
        else:
            thresholds = {v["impacts"]["threshold_pa"] for k, v in per.items()
                          if isinstance(v, dict) and "impacts" in v and k not in unmodelled}
            ax.text(0.5, 0.5, "no impact peak above the threshold" + (
                f"\n{min(thresholds):g} Pa" if thresholds else ""), transform=ax.transAxes, ha="center",
                    va="center", fontsize="small")
        if unmodelled:
            ax.text(0.02, 0.02, f"{', '.join(unmodelled)}: no impact pressure (hydrostatic), not counted",
                    transform=ax.transAxes, fontsize="x-small", va="bottom")
    axes[0][0].set_ylabel("P(peak > p)")
    fig.suptitle(title)
    return _save(fig, path)


def draw_rao(ax, rows, column, depth, label, marker="o", ls="-"):
    """One sweep on ax, each branch in its sweep order: a line through every
    point; a filled marker where the point reached its steady state, a
    hollow one where it ran to --periods without, a cross where it left the
    solver's range; a bar over each point's bounds (column_lo, column_hi:
    the SPH's 95% interval, the modal distance bound) where rows have them.
    Returns the kinds drawn ({"steady", "unsteady", "invalid", "bounds"}),
    for legend_rao."""
    kinds = set()
    for direction in ("up", "down", "none"):
        pts = sorted((r for r in rows if r["direction"] == direction), key=lambda r: r["omega_ratio"])
        if not pts:
            continue
        x = np.array([r["omega_ratio"] for r in pts])
        y = np.array([r[column] / depth for r in pts])
        steady = np.array([bool(r["steady"]) and bool(r["valid"]) for r in pts])
        invalid = np.array([not r["valid"] for r in pts])
        line, = ax.plot(x, y, ls=ls, lw=0.9, label=f"{label}, {direction}")
        c = line.get_color()
        if column + "_lo" in pts[0]:
            lo = np.array([r[column + "_lo"] / depth for r in pts])
            hi = np.array([r[column + "_hi"] / depth for r in pts])
            bar = np.isfinite(lo) & np.isfinite(hi)
            ax.errorbar(x[bar], y[bar], yerr=[y[bar] - lo[bar], hi[bar] - y[bar]], fmt="none", ecolor=c,
                        elinewidth=0.8, capsize=2)
            kinds |= {"bounds"} if bar.any() else set()
        ax.plot(x[steady], y[steady], marker, ms=4, color=c, ls="none")
        ax.plot(x[~steady & ~invalid], y[~steady & ~invalid], marker, ms=4, color=c, mfc="none", ls="none")
        ax.plot(x[invalid], y[invalid], "x", ms=6, color=c, ls="none")
        kinds |= {"steady"} if steady.any() else set()
        kinds |= {"unsteady"} if (~steady & ~invalid).any() else set()
        kinds |= {"invalid"} if invalid.any() else set()
    return kinds


def legend_rao(ax, kinds) -> None:
    """Legend outside the axes: the curves, then what the markers mean."""
    from matplotlib.lines import Line2D

    meaning = {"steady": ("o", "k", "steady state reached"),
               "unsteady": ("o", "none", "not steady within --periods"),
               "invalid": ("x", "k", "left the solver's range (valid = 0)"),
               "bounds": ("|", "k", "bounds of the steady value")}
    handles, labels = ax.get_legend_handles_labels()
    for k in ("steady", "unsteady", "invalid", "bounds"):
        if k in kinds:
            m, face, text = meaning[k]
            handles.append(Line2D([], [], marker=m, color="k", mfc=face, ls="none"))
            labels.append(text)
    ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")


def plot_rao(scene, rows, out_path, solver="modal", alone=None) -> Path:
    """eta_100_max/h against omega/omega_r; with [ship], roll_max against the
    wave-moment frequency over sqrt(c/I), with the rows of the ship alone
    (alone) dashed beside it."""
    fig, ax = plt.subplots(figsize=(10, 5))
    if scene.ship is None:
        kinds = draw_rao(ax, rows, "eta_100_max", scene.fluid.depth, solver)
        ax.set_xlabel("omega/omega_r [-]")
        ax.set_ylabel("steady crest eta/h [-] at x/L = 1, from the mean level")
        ax.set_title(f"{scene.name}: response amplitude operator ({solver})")
    else:
        kinds = draw_rao(ax, rows, "roll_max", 1.0, "ship alone" if solver == "none" else f"ship + {solver} tank")
        if alone:
            kinds |= draw_rao(ax, alone, "roll_max", 1.0, "ship alone", marker="s", ls="--")
        title, ylabel = ship_rao_labels(scene, solver, bool(alone))
        ax.set_xlabel("omega/sqrt(c/I) [-] (wave moment)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
    ax.grid(alpha=0.3)
    legend_rao(ax, kinds)
    return _save(fig, Path(out_path))


def ship_rao_labels(scene, solver: str, alone: bool) -> tuple:
    """(title, y label) of a ship's sweep: the steady roll amplitude under the scene's wave moment amplitude
    (not per unit moment: with a tank the roll is not linear in it)."""
    amplitude = scene.ship.wave_moment.amplitude
    tank = "" if solver == "none" else f" with the {solver} tank" + (" and alone" if alone else "")
    return (f"{scene.name}: steady roll of the ship{tank}, wave moment amplitude {amplitude:g} N m",
            f"steady roll amplitude [rad] at A = {amplitude:g} N m")


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
