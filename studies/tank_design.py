"""Sizing a passive free-surface anti-roll tank (docs/ship.md, "Sizing a
tank"): a map of the ship's roll over fill depth and tank length (and
breadth) with the modal tank, and the linear theory it is checked against.

**Linear theory.** Linearized about rest on a ship rolling by phi about
(x0, y0) = (L/2, y0), the modal system (DESIGN section 4; paper eq.
III.3-III.9 with F1 = -g phi at the axis, F2 = -g and Keulegan's beta_m,
eq. II.2) is for each odd mode m a forced oscillator

    H_m'' + beta_m H_m' + omega_m^2 H_m = omega_m^2 (M_m / (m k)) phi,
    omega_m^2 = g h (m k)^2 / (1 + (m k h)^2 / 3),   M_m = 4 / (m pi),

and its moment about the axis (modal_core.observe.liquid_loads,
linearized) is sum_m K_m H_m - I_l phi'' with
K_m = 2 rho g D (h (h/2 - y0) + 1/(m k)^2). With ShipRoll (docs/ship.md) the
roll per wave moment is

    phi / A = 1 / (c - (I + I_l) omega^2 + i b omega
                   - sum_m S_m omega_m^2 / (omega_m^2 - omega^2 + i beta_m omega)),

S_m = K_m M_m / (m k) the static heeling stiffness of mode m (the S_m sum to
c_l = m g (h/2 - y0) + rho g D L^3 / 12, motion.still_liquid). Writing
S_1 omega_1^2 / (omega_1^2 - omega^2) = S_1 + S_1 omega^2 / (omega_1^2 - omega^2)
makes the first mode a tuned mass damper (Den Hartog, Mechanical
Vibrations, 1956, sec. 3.3; the first sloshing mode as the equivalent
mass-spring of Abramson, NASA SP-106, 1966, ch. 6; Frahm's anti-rolling
tanks, 1911): an absorber of inertia J_1 = S_1 / omega_1^2 and damping ratio
zeta_1 = beta_1 / (2 omega_1) on a primary of inertia I + I_l and stiffness
c - c_l, so that

    mu = J_1 / (I + I_l),   f = omega_1 / omega_p,   omega_p = sqrt((c - c_l) / (I + I_l)),

and Den Hartog's optimum is f = 1 / (1 + mu), zeta = sqrt(3 mu / (8 (1 + mu)^3)).
`two_dof_rao` keeps mode 1 alone dynamic (the higher modes as their static
stiffness); `linear_rao` keeps every mode.

**The map.** `design` runs, for every cell of a grid over depth, length and
breadth, the ship with its modal tank (the axis at the tank's bottom
centre): in a harmonic band, the largest steady roll over the wave
frequencies (studies.rao sweeps); in a JONSWAP sea, the significant roll
2 std(phi) after the ramp, mean and spread over seeds. Each against the ship
alone. Cells run on Dask like the sweeps and a rerun finishes the map."""

import csv
import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from modal_core.coefficients import keulegan_beta, omega_boussinesq
from motion.still_liquid import liquid_roll_inertia, liquid_roll_stiffness
from scene import G, SceneError
from scene.parse import check_ship

COLUMNS = ("depth_m", "length_m", "breadth_m", "mass_ratio", "tuning", "zeta_1", "den_hartog_tuning",
           "den_hartog_zeta", "roll_rad", "roll_spread_rad", "roll_alone_rad", "reduction", "at_ratio", "valid",
           "reason")


@dataclass(frozen=True)
class EquivalentTank:
    """The first sloshing mode of a tank on its ship as a tuned mass damper (module docstring)."""
    omega_1: float        # [rad/s] the modal system's first natural frequency
    zeta_1: float         # beta_1 / (2 omega_1): Keulegan's damping as a ratio
    absorber_inertia: float  # J_1 = S_1 / omega_1^2 [kg m^2]
    heeling: float        # c_l [N m/rad], every mode's static stiffness
    primary_inertia: float   # I + I_l [kg m^2]
    omega_p: float        # sqrt((c - c_l) / (I + I_l)) [rad/s]

    @property
    def mass_ratio(self) -> float:
        return self.absorber_inertia / self.primary_inertia

    @property
    def tuning(self) -> float:
        return self.omega_1 / self.omega_p


def den_hartog(mu: float) -> tuple:
    """(tuning f, damping ratio zeta) of Den Hartog's optimal absorber for mass ratio mu (sec. 3.3)."""
    return 1.0 / (1.0 + mu), math.sqrt(3.0 * mu / (8.0 * (1.0 + mu) ** 3))


def _modes(scene, modes=None):
    """(m, omega_m, beta_m, S_m) of the odd modes of the scene's tank (module docstring)."""
    t, f = scene.tank, scene.fluid
    n = scene.modal.modes if modes is None else modes
    m = np.arange(1, n + 1, 2, dtype=float)
    mk = m * np.pi / t.length
    y0 = scene.motion.axis[1]
    K = 2.0 * f.density * G * t.breadth * (f.depth * (f.depth / 2.0 - y0) + 1.0 / mk**2)
    S = K * (4.0 / (m * np.pi)) / mk
    return (m, omega_boussinesq(m, t.length, f.depth, G), keulegan_beta(m, t.length, t.breadth, f.depth, f.viscosity, G),
            S)


def equivalent_tank(scene) -> EquivalentTank:
    """The EquivalentTank of a scene with [ship] and a tank centred on the roll axis."""
    _, omega, beta, S = _modes(scene)
    inertia = _primary_inertia(scene)
    heeling = liquid_roll_stiffness(**scene.liquid, g=G)
    return EquivalentTank(float(omega[0]), float(beta[0] / (2.0 * omega[0])), float(S[0] / omega[0] ** 2),
                          float(heeling), float(inertia), math.sqrt((scene.ship.roll_stiffness - heeling) / inertia))


def _primary_inertia(scene) -> float:
    """I + I_l [kg m^2]: the ship's roll inertia and its liquid's frozen one (motion.still_liquid)."""
    return scene.ship.roll_inertia + liquid_roll_inertia(**scene.liquid)


def _impedance(scene, omega, dynamic: int):
    """c - (I + I_l) omega^2 + i b omega - the tank's modes, the first `dynamic` odd modes resonant and the
    rest as their static stiffness [N m/rad]."""
    s = scene.ship
    w = np.asarray(omega, dtype=float)[:, None]
    _, om, beta, S = _modes(scene)
    resonant = S * om**2 / (om**2 - w**2 + 1j * beta * w)
    tank = np.where(np.arange(S.size) < dynamic, resonant, S).sum(axis=1)
    return s.roll_stiffness - _primary_inertia(scene) * w[:, 0] ** 2 + 1j * s.roll_damping * w[:, 0] - tank


def linear_rao(scene, omega) -> np.ndarray:
    """|phi / A| [rad/(N m)] of the linearized modal tank on its ship, every mode resonant."""
    return 1.0 / np.abs(_impedance(scene, omega, dynamic=10**9))


def two_dof_rao(scene, omega) -> np.ndarray:
    """|phi / A| [rad/(N m)] of the two-degree-of-freedom system: the ship and the first mode (the
    EquivalentTank), the higher modes static."""
    return 1.0 / np.abs(_impedance(scene, omega, dynamic=1))


def alone_rao(scene, omega) -> np.ndarray:
    """|phi / A| of the ship without its tank."""
    s, w = scene.ship, np.asarray(omega, dtype=float)
    return 1.0 / np.abs(s.roll_stiffness - s.roll_inertia * w**2 + 1j * s.roll_damping * w)


def linear_roll(scene, ratios, seeds=(1,)) -> float:
    """The linear theory's roll of a scene [rad] (two_dof_rao): for a harmonic wave moment its largest
    amplitude over the band of the ratios (4001 frequencies from the first ratio to the last, so that the
    side peaks of a lightly damped tank are not missed); for a JONSWAP sea the significant roll 2 sqrt(sum_j a_j^2 R(w_j)^2 / 2)
    of each seed's components (motion.wave_moment), averaged over the seeds."""
    from motion.wave_moment import jonswap_components

    s = scene.ship
    if s.sea is None:
        band = np.linspace(np.min(ratios), np.max(ratios), 4001)
        return float(s.wave_moment.amplitude * two_dof_rao(scene, band * s.natural_frequency).max())
    out = []
    for seed in seeds:
        a, w, _ = jonswap_components(s.sea.significant_amplitude, s.sea.peak_omega, s.sea.peak_enhancement,
                                     int(seed), s.sea.components)
        out.append(2.0 * math.sqrt(float(np.sum(a**2 * two_dof_rao(scene, w) ** 2)) / 2.0))
    return float(np.mean(out))


# --- the map -------------------------------------------------------------------------------


def cell_scene(scene, depth: float, length: float, breadth: float):
    """The scene with this tank, centred on the roll axis (x0 = L/2, y0 kept), checked as a scene is."""
    tank = replace(scene.tank, length=length, breadth=breadth)
    fluid = replace(scene.fluid, depth=depth)
    axis = (length / 2.0, scene.motion.axis[1])
    ship = replace(scene.ship, roll_axis=axis)
    out = replace(scene, tank=tank, fluid=fluid, ship=ship, motion=replace(scene.motion, axis=axis), plots=False)
    check_ship(ship, out.motion, out.run.solvers, tank, fluid, out.run.inputs, out.run.comm_step)
    return out


def check_grid(scene, depths, lengths, breadths) -> None:
    """Refuse, before any run, a grid whose liquid would not fit the tank or whose ship would capsize."""
    if scene.ship is None:
        raise SceneError("ship", "slosh design sizes the tank of a ship: the scene needs [ship]")
    if "modal" not in scene.run.solvers and scene.run.solvers:
        raise SceneError("run.solvers", f"slosh design runs the modal tank, got {list(scene.run.solvers)}")
    height = scene.tank.height
    for field, values, lo, hi, rng in (("design.depths", depths, 0.0, height, f"(0, tank.height = {height:g}) m"),
                                       ("design.lengths", lengths, 0.0, math.inf, "(0, inf) m"),
                                       ("design.breadths", breadths, 0.0, math.inf, "(0, inf) m")):
        if len(values) == 0:
            raise SceneError(field, "must hold at least one value")
        for v in values:
            if not (math.isfinite(v) and lo < v < hi):
                raise SceneError(field, f"= {v:g} is out of range: allowed in {rng}")
    for d in depths:
        for L in lengths:
            for D in breadths:
                cell_scene(scene, d, L, D)  # a ship that capsizes with its tank: named by scene.parse


def _harmonic_cell(scene, ratios, folder) -> dict:
    """The largest steady roll over the band (a studies.rao sweep into folder), its ratio, validity."""
    from studies.rao import sweep

    rows = sweep(scene, ratios, "up", folder, solver="modal" if scene.run.solvers else "none",
                 scheduler="serial")
    roll = np.array([r["roll_max"] for r in rows])
    valid = all(int(r["valid"]) == 1 for r in rows)
    k = int(np.argmax(roll))
    bad = [r["omega_ratio"] for r in rows if int(r["valid"]) != 1]
    return {"roll_rad": float(roll[k]), "roll_spread_rad": 0.0, "at_ratio": float(rows[k]["omega_ratio"]),
            "valid": int(valid), "reason": "" if valid else f"the modal state left its range at omega ratio "
                                                           f"{min(bad):g}"}


def sea_roll(scene) -> tuple:
    """(significant roll 2 std(phi) after the ramp [rad], "" or why the run stopped) of one ship-tank run in
    the scene's sea (cosim.ship_loop, the master's exchange)."""
    from cosim.ship_loop import ShipLoop, roll_ship

    loop, h = ShipLoop(scene, roll_ship(scene)), scene.run.comm_step
    n = int(math.ceil(scene.run.t_end / h - 1e-9))
    start = scene.motion.ramp_start + scene.motion.ramp_duration
    roll, why = [], ""
    for k in range(n):
        loop.step(k * h, h)
        roll.append(loop.ship.phi)
        if loop.solver is not None and not (v := loop.solver.validity()).ok:
            why = f"the modal state left its range at t = {(k + 1) * h:.4g} s ({v.reason})"
            break
    t = h * np.arange(1, len(roll) + 1)
    return float(2.0 * np.std(np.asarray(roll)[t >= start])), why


def _sea_cell(scene, seeds) -> dict:
    """Significant roll over the seeds: mean and standard deviation, validity."""
    values, reasons = [], []
    for seed in seeds:
        sea = replace(scene.ship.sea, seed=int(seed))
        roll, why = sea_roll(replace(scene, ship=replace(scene.ship, sea=sea)))
        values.append(roll)
        if why:
            reasons.append(f"seed {seed}: {why}")
    return {"roll_rad": float(np.mean(values)), "roll_spread_rad": float(np.std(values)), "at_ratio": 0.0,
            "valid": int(not reasons), "reason": "; ".join(reasons)}


def run_cell(scene, depth, length, breadth, ratios, seeds, folder) -> dict:
    """One cell of the map (a Dask task): the modal tank's roll and its equivalent tank."""
    cell = cell_scene(scene, depth, length, breadth)
    eq = equivalent_tank(cell)
    f_opt, z_opt = den_hartog(eq.mass_ratio)
    roll = _harmonic_cell(cell, ratios, folder) if scene.ship.sea is None else _sea_cell(cell, seeds)
    return {"depth_m": depth, "length_m": length, "breadth_m": breadth, "mass_ratio": eq.mass_ratio,
            "tuning": eq.tuning, "zeta_1": eq.zeta_1, "den_hartog_tuning": f_opt, "den_hartog_zeta": z_opt, **roll}


def _alone(scene, ratios, seeds, folder) -> float:
    """The ship without its tank: the band's largest steady roll, or the mean significant roll."""
    bare = replace(scene, run=replace(scene.run, solvers=()), plots=False)
    if scene.ship.sea is None:
        return _harmonic_cell(bare, ratios, folder)["roll_rad"]
    return _sea_cell(bare, seeds)["roll_rad"]


def _key(depth, length, breadth) -> str:
    return f"h{depth!r}_L{length!r}_D{breadth!r}"


def default_grid(scene) -> tuple:
    """(depths, lengths) of a map when none are given: the scene's h x 0.5 ... 1.5 and L x 0.8 ... 1.2."""
    return ([round(scene.fluid.depth * f, 6) for f in (0.5, 0.75, 1.0, 1.25, 1.5)],
            [round(scene.tank.length * f, 6) for f in (0.8, 0.9, 1.0, 1.1, 1.2)])


def design(scene, depths, lengths, breadths=None, omega_ratio="0.5:1.5:0.025", seeds=(1, 2, 3),
           out_dir="design", scheduler="local", workers=None, force=False) -> list:
    """The map into out_dir (design.csv, design.json, map.png, cells/): one row a cell (COLUMNS, and
    linear_roll_rad, the linear theory's, which design.csv leaves out), the ship alone's roll in every row's
    roll_alone_rad. omega_ratio: the band of omega / sqrt(c/I) of a harmonic wave
    moment (START:STOP:STEP or the ratios); seeds: of a JONSWAP sea (the scene's [ship.wave_moment] decides
    which). A rerun computes the missing cells only; a folder of another scene or settings is refused unless
    force."""
    from studies.cluster import dask_client
    from studies.rao import parse_range

    breadths = [scene.tank.breadth] if breadths is None else [float(D) for D in breadths]
    depths, lengths = [float(d) for d in depths], [float(L) for L in lengths]
    check_grid(scene, depths, lengths, breadths)
    ratios = parse_range(omega_ratio) if isinstance(omega_ratio, str) else np.asarray(omega_ratio, dtype=float)
    out = Path(out_dir)
    (out / "cells").mkdir(parents=True, exist_ok=True)
    identity = {"scene": scene.name, "ship": repr(scene.ship), "tank": repr(scene.tank), "fluid": repr(scene.fluid),
                "modal": repr(scene.modal), "run": repr(scene.run),
                "omega_ratio": [float(r) for r in ratios] if scene.ship.sea is None else None,
                "seeds": [int(s) for s in seeds] if scene.ship.sea is not None else None}
    _check_identity(out, identity, force)
    done = _read_rows(out / "design.csv")
    alone_file = out / "alone.json"
    if alone_file.exists():
        alone = json.loads(alone_file.read_text())["roll_rad"]
    else:
        alone = _alone(scene, ratios, seeds, out / "cells" / "alone")
        alone_file.write_text(json.dumps({"roll_rad": alone}))
    todo = [(d, L, D) for D in breadths for L in lengths for d in depths if _key(d, L, D) not in done]

    def finish(row):
        row = {**row, "roll_alone_rad": alone, "reduction": 1.0 - row["roll_rad"] / alone}
        _append(out / "design.csv", row)
        done[_key(row["depth_m"], row["length_m"], row["breadth_m"])] = row

    if todo and scheduler == "serial":
        for d, L, D in todo:
            finish(run_cell(scene, d, L, D, ratios, seeds, out / "cells" / _key(d, L, D)))
    elif todo:
        with dask_client(scheduler, min(workers or 2, len(todo))) as client:
            from dask.distributed import as_completed

            futures = [client.submit(run_cell, scene, d, L, D, ratios, seeds, str(out / "cells" / _key(d, L, D)),
                                     pure=False) for d, L, D in todo]
            for fut in as_completed(futures):
                finish(fut.result())
    rows = [{**done[_key(d, L, D)], "linear_roll_rad": linear_roll(cell_scene(scene, d, L, D), ratios, seeds)}
            for D in breadths for L in lengths for d in depths]
    plot_map(rows, out / "map.png", scene)
    return rows


def best(rows) -> dict:
    """The valid cell of the least roll (None if no cell is valid)."""
    valid = [r for r in rows if int(r["valid"]) == 1]
    return min(valid, key=lambda r: r["roll_rad"]) if valid else None


def _check_identity(out: Path, identity: dict, force: bool) -> None:
    path = out / "design.json"
    if path.exists() and not force:
        old = json.loads(path.read_text())
        if old != identity:
            changed = sorted(k for k in identity if old.get(k) != identity[k])
            raise ValueError(f"{out} holds a design of other settings ({', '.join(changed)} differ); "
                             f"give another folder, or force=True (--force) to start over")
    if force:
        for f in ("design.csv", "alone.json"):
            (out / f).unlink(missing_ok=True)
    path.write_text(json.dumps(identity, indent=1))


def _read_rows(path: Path) -> dict:
    if not path.exists():
        return {}
    with open(path, newline="") as f:
        rows = [{k: (v if k == "reason" else float(v)) for k, v in r.items()} for r in csv.DictReader(f)]
    return {_key(r["depth_m"], r["length_m"], r["breadth_m"]): r for r in rows}


def _append(path: Path, row: dict) -> None:
    new = not path.exists()
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        if new:
            w.writeheader()
        w.writerow({k: (row[k] if k == "reason" else repr(float(row[k]))) for k in COLUMNS})


def plot_map(rows, path: Path, scene) -> Path:
    """Contours of the roll reduction over depth and length (the first breadth), the best cell marked, the
    invalid cells crossed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    D = rows[0]["breadth_m"]
    rows = [r for r in rows if r["breadth_m"] == D]
    depths = sorted({r["depth_m"] for r in rows})
    lengths = sorted({r["length_m"] for r in rows})
    grid = np.full((len(depths), len(lengths)), np.nan)
    for r in rows:
        grid[depths.index(r["depth_m"]), lengths.index(r["length_m"])] = 100.0 * r["reduction"]
    fig, ax = plt.subplots(figsize=(7, 5))
    if len(depths) > 1 and len(lengths) > 1:
        cs = ax.contourf(lengths, depths, grid, levels=12, cmap="viridis")
        fig.colorbar(cs, ax=ax, label="roll reduction against the ship alone [%]")
    else:
        ax.scatter([r["length_m"] for r in rows], [r["depth_m"] for r in rows], c=grid.ravel(), cmap="viridis")
    bad = [r for r in rows if int(r["valid"]) != 1]
    if bad:
        ax.plot([r["length_m"] for r in bad], [r["depth_m"] for r in bad], "rx", ms=9, clip_on=False,
                label="modal state out of range")
    b = best(rows)
    if b is not None:
        ax.plot(b["length_m"], b["depth_m"], "w*", ms=16, mec="k", clip_on=False,
                label=f"best: L = {b['length_m']:g} m, h = {b['depth_m']:g} m, {100 * b['reduction']:.1f}% less")
    if "linear_roll_rad" in rows[0]:
        lin = min(rows, key=lambda r: r["linear_roll_rad"])
        ax.plot(lin["length_m"], lin["depth_m"], "r+", ms=14, mew=2, clip_on=False, label="best of the linear theory")
    ax.plot(scene.tank.length, scene.fluid.depth, "ko", mfc="none", ms=10, clip_on=False, label="the scene's tank")
    what = ("largest steady roll over the band" if scene.ship.sea is None else "mean significant roll over seeds")
    ax.set(xlabel="tank length L [m]", ylabel="fill depth h [m]",
           title=f"{scene.name}: {what}, breadth {D:g} m")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
