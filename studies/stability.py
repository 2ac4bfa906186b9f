"""Stability at the extremes: scenes at the edges of the input ranges run
through the solvers directly (no FMI), each with its measured outcome.

For every case: no non-finite value, no SPH particle outside the tank, SPH
mass bitwise unchanged (fixed particle masses), the modal validity flag and
the range warnings, the largest |eta|/h at the probes, and the energy growth
E_max(last quarter) / E_max(second quarter) (kinetic + potential in the tank
frame for SPH, the linear modal energy for the modal system; above 1.5 on a
run of >= 20 periods means it is not bounded). `slosh stability` writes the
table (Markdown and JSON); tests/test_stability.py runs QUICK and checks it.

The violent set (VIOLENT, `slosh stability --violent`; issue 15) holds the
paper's breaking INSEAN cases and the extremes of sway, roll, heave and a dam
break at the default sound speed; each is judged on: completed, no particle
outside, mass exact, finite, the largest Mach below sph_core.config.MACH_MAX,
and the energy excess (stored energy gained beyond the body force's work,
SPHSolver.diagnostics) below EXCESS_LIMIT of the liquid's potential energy
M g h/2 (h the filling or the block height).
The wall safety net's uses and the smallest step are reported."""

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from scene import load_scene
from scene.solvers import modal_config, modal_warnings, sph_config

GROWTH_LIMIT = 1.5  # energy growth ratio beyond which a long run counts as unbounded
EXCESS_LIMIT = 0.05  # energy made by the scheme, of the liquid's potential energy M g h/2 above the bottom


@dataclass(frozen=True)
class Case:
    name: str
    solver: str          # "modal" or "sph"
    scene: str
    overrides: tuple
    periods: float       # of the first harmonic of the motion (sway, roll, heave)
    expect: str = "stable"  # "stable", "flagged" (modal leaves its range), "warned" (outside Boussinesq range),
    #                         "known failure" (README, Known limitations: recorded, expected to fail)
    seconds: float = 0.0    # > 0: run this long [s] instead (a dam break has no forcing period)
    violent: bool = False   # judged as the violent set (Mach, energy excess)


@dataclass
class Outcome:
    case: Case
    periods: float = 0.0
    seconds: float = 0.0       # simulated
    wall: float = 0.0
    finite: bool = True
    completed: bool = True
    message: str = ""
    outside: int = 0
    mass_exact: bool = True
    max_eta_over_h: float = 0.0
    energy_growth: float = float("nan")
    flagged_at: float = None   # modal: first time the validity flag dropped
    flag_reason: str = ""
    warnings: list = field(default_factory=list)
    probe_rms: float = 0.0      # m, RMS of eta at x/L = 0.95 over the run
    mach: float = 0.0           # SPH: largest particle speed / c0 met
    reflections: int = 0        # SPH: uses of the wall safety net
    dt_min: float = 0.0         # SPH: smallest step [s]
    steps: int = 0              # SPH: steps taken
    energy_excess: float = 0.0  # SPH: largest energy made by the scheme, of the run's energy scale

    @property
    def verdict(self) -> str:
        if self.passed:
            return "pass"
        return "FAIL (known)" if self.case.expect == "known failure" else "FAIL"

    @property
    def passed(self) -> bool:
        long = self.case.periods >= 20
        bounded = not long or not (self.energy_growth > GROWTH_LIMIT)
        ok = self.finite or self.flagged_at is not None  # the modal state may diverge only after its flag
        if self.case.solver == "sph":
            ok = ok and self.completed and self.outside == 0 and self.mass_exact
        if self.case.expect == "flagged":
            ok = ok and self.flagged_at is not None
        if self.case.expect == "warned":
            ok = ok and bool(self.warnings)
        if self.case.violent:
            from sph_core.config import MACH_MAX
            ok = ok and self.mach < MACH_MAX and self.energy_excess < EXCESS_LIMIT
        return ok and bounded


def _period(scene) -> float:
    """Period of the first harmonic present (sway, roll, heave); 2 pi/omega_r at rest."""
    m = scene.motion
    for d in (m.sway, m.roll, m.heave):
        if d is not None and d.amplitude > 0:
            return 2 * math.pi / d.omega
    return 2 * math.pi / scene.omega_r


def _growth(e) -> float:
    e = np.asarray(e)
    q = max(1, e.size // 4)
    second, last = e[q:2 * q].max(initial=0.0), e[-q:].max(initial=0.0)
    return float(last / second) if second > 0 else float("nan")


def run_modal(case: Case, scene) -> Outcome:
    from modal_core import ModalSolver
    from motion import Motion

    out = Outcome(case, warnings=modal_warnings(scene))
    motion, solver = Motion(scene.motion_config()), ModalSolver(modal_config(scene))
    T = _period(scene)
    dt, n = T / 40, int(round(case.periods * 40))
    x = [p * scene.tank.length for p in scene.probes]
    energy, eta95 = [], []
    t0 = time.perf_counter()
    for i in range(n):
        t = i * dt
        solver.advance(t, dt, motion(t))
        eta = solver.elevation(x)
        if not np.all(np.isfinite(solver.y)):
            out.finite, out.completed = False, False
            out.message = f"diverged at t = {t + dt:.4g} s"
            break
        v = solver.validity()
        if not v.ok and out.flagged_at is None:
            out.flagged_at, out.flag_reason = t + dt, v.reason
        energy.append(solver.energy())
        eta95.append(eta[0])
        out.max_eta_over_h = max(out.max_eta_over_h, float(np.abs(eta).max() / scene.fluid.depth))
        out.seconds = t + dt
    out.wall = time.perf_counter() - t0
    out.periods = out.seconds / T
    out.energy_growth = _growth(energy)
    out.probe_rms = float(np.sqrt(np.mean(np.square(eta95)))) if eta95 else 0.0
    return out


def run_sph(case: Case, scene) -> Outcome:
    from motion import Motion
    from sph_core import SPHFailure, SPHSolver

    out = Outcome(case)
    motion = Motion(scene.motion_config())
    t0 = time.perf_counter()
    solver = SPHSolver(sph_config(scene), [p * scene.tank.length for p in scene.probes])
    mass0, nf = solver.mass.copy(), solver.nf
    T = _period(scene)
    t_end = case.seconds or case.periods * T
    n = max(20, int(math.ceil(20 * t_end / T - 1e-9)))  # 20 readings a period, at least 20 in all
    dt = t_end / n  # the solver divides each reading interval into its own steps
    energy, eta95 = [], []
    excess = 0.0
    try:
        for i in range(n):
            solver.advance(i * dt, dt, motion)
            d = solver.diagnostics()
            eta = solver.elevations()
            energy.append(d["kinetic_energy"] + d["potential_energy"])
            excess = max(excess, d["energy_excess"])
            out.mach = max(out.mach, d["mach"])
            eta95.append(eta[0])
            out.max_eta_over_h = max(out.max_eta_over_h, float(np.abs(eta).max() / scene.fluid.depth))
            out.seconds = (i + 1) * dt
    except SPHFailure as exc:
        out.completed, out.message, out.seconds = False, str(exc), solver.t
        out.finite = bool(np.all(np.isfinite(solver.S)))
        L, H = scene.tank.length, scene.tank.height
        x, y = solver.S[0], solver.S[1]
        out.outside = int(np.sum(~((x >= 0) & (x <= L) & (y >= 0) & (y <= H))))
    out.wall = time.perf_counter() - t0
    out.periods = out.seconds / T
    out.reflections, out.dt_min, out.steps = solver.reflections, solver.dt_min, solver.steps
    h = solver.cfg.block_height or solver.cfg.depth
    out.energy_excess = excess / (0.5 * solver.diagnostics()["mass"] * solver.cfg.g * h)
    out.mass_exact = solver.nf == nf and np.array_equal(solver.mass, mass0)
    out.energy_growth = _growth(energy)
    out.probe_rms = float(np.sqrt(np.mean(np.square(eta95)))) if eta95 else 0.0
    return out


def run_case(case: Case) -> Outcome:
    scene = load_scene(case.scene, list(case.overrides))
    return (run_modal if case.solver == "modal" else run_sph)(case, scene)


_TINY = ("motion.sway.amplitude=1.175e-6", "motion.sway.omega_ratio=0.9")
_HUGE = ("motion.sway.amplitude=0.18", "motion.sway.omega_ratio=1.0")  # A/h = 3
_SHALLOW = ("fluid.depth=0.01175",)   # h/L = 0.01
_DEEP = ("fluid.depth=0.5875", "tank.height=1.2")  # h/L = 0.5
_ROLL30 = ("motion.sway.amplitude=0", "motion.roll.amplitude=0.5236", "motion.roll.omega_ratio=0.5",
           "motion.ramp.duration=6.0", "tank.height=0.8")
_SPH = ("sph.resolution=5",)


def _ratio(r):
    return ("motion.sway.amplitude=0.001175", f"motion.sway.omega_ratio={r}")


QUICK = (
    Case("tiny amplitude A/L = 1e-6", "modal", "lr1", _TINY, 50),
    Case("A/L = 1e-5 (linear reference of the line above)", "modal", "lr1",
         ("motion.sway.amplitude=1.175e-5", "motion.sway.omega_ratio=0.9"), 50),
    Case("tiny amplitude A/L = 1e-6", "sph", "lr1", _TINY + _SPH, 3),
    Case("at rest (noise floor of the line above)", "sph", "lr1", ("motion.sway.amplitude=0",) + _SPH, 3),
    Case("huge amplitude A/h = 3, omega/omega_r = 1", "modal", "lr1", _HUGE, 10, "flagged"),
    Case("very shallow h/L = 0.01", "modal", "lr1", _SHALLOW, 20, "warned"),
    Case("huge amplitude A/h = 3, omega/omega_r = 1, c0 = 25 m/s", "sph", "lr1",
         _HUGE + _SPH + ("sph.sound_speed=25",), 3),
    Case("very shallow h/L = 0.01", "sph", "lr1", _SHALLOW + _SPH, 0.15),
    Case("deep h/L = 0.5", "modal", "lr1", _DEEP, 20, "warned"),
    Case("deep h/L = 0.5", "sph", "lr1", _DEEP + _SPH, 10),
    *[Case(f"omega/omega_r = {r}, A/L = 1e-3", "modal", "lr1", _ratio(r), 20) for r in (0.1, 0.5, 2, 5)],
    Case("omega/omega_r = 0.1, A/L = 1e-3", "sph", "lr1", _ratio(0.1) + _SPH, 0.3),
    Case("omega/omega_r = 5, A/L = 1e-3", "sph", "lr1", _ratio(5) + _SPH, 10),
    Case("roll 30 deg, omega/omega_r = 0.5", "modal", "lr1", _ROLL30, 5, "flagged"),
    Case("roll 30 deg, omega/omega_r = 0.5, c0 = 20 m/s", "sph", "lr1", _ROLL30 + _SPH + ("sph.sound_speed=20",), 1.4),
    Case("sway + heave + roll (general2d)", "modal", "general2d", (), 100),
    Case("sway + heave + roll (general2d)", "sph", "general2d", _SPH, 4),
    Case("long: lr1 omega/omega_r = 0.9", "modal", "lr1", ("motion.sway.omega_ratio=0.9",), 200),
    Case("long: lr1 omega/omega_r = 0.9", "sph", "lr1", ("motion.sway.omega_ratio=0.9",) + _SPH, 20),
)
_A = 2.25 * 0.0254  # Martin & Moyce (1952) column width a [m]
_DAM = ("tank.length=%g" % (8 * _A), "tank.height=%g" % (3 * _A), "fluid.depth=%g" % (2 * _A),
        "sph.block=[%g, %g]" % (_A, 2 * _A), "sph.settle=0", "sph.viscosity=0", "sph.resolution=%d")
_HEAVE90 = ("motion.sway.amplitude=0", "motion.heave.omega_ratio=2.0", "motion.ramp.duration=1.54")


def _heave90():
    """Heave at twice omega_r (parametric resonance of mode 1) whose acceleration
    amplitude is 90% of g, the effective-gravity limit of the validator."""
    w = 2.0 * load_scene("lr1").omega_r
    return _HEAVE90 + (f"motion.heave.amplitude={0.9 * 9.81 / w**2:.6g}",)


def violent(resolutions=(6, 10), lr1_resolution=5, dam_resolution=40, scale=1.0, ratios=(1.231, 1.319)):
    """The violent set of issue 15 (periods times `scale`, the dam break always
    to T = 8: the tests run it shorter and coarser)."""
    ins = tuple(Case(f"INSEAN omega/omega_r = {r}, h/dx = {n}", "sph", "insean",
                     (f"motion.sway.omega_ratio={r}", f"sph.resolution={n}"), 12 * scale, violent=True)
                for r in ratios for n in resolutions)
    res = (f"sph.resolution={lr1_resolution}",)
    return ins + (
        Case("huge amplitude A/h = 3, omega/omega_r = 1", "sph", "lr1", _HUGE + res, 10 * scale, violent=True),
        Case("roll 30 deg, omega/omega_r = 0.5", "sph", "lr1", _ROLL30 + res, 5 * scale, violent=True),
        Case("heave at 90% of the effective-gravity limit, omega = 2 omega_r", "sph", "lr1", _heave90() + res,
             5 * scale, violent=True),
        Case(f"dam break to the far wall, T = t sqrt(2 g/a) = 8, block h/dx = {dam_resolution}",
             "sph", "still", _DAM[:-1] + (_DAM[-1] % dam_resolution,), 0,
             seconds=8 / math.sqrt(2 * 9.81 / _A), violent=True),
    )


LONG = (
    Case("huge amplitude A/h = 3, omega/omega_r = 1, c0 = 25 m/s", "sph", "lr1",
         _HUGE + _SPH + ("sph.sound_speed=25",), 10, "known failure"),
    Case("long: lr1 omega/omega_r = 0.9", "modal", "lr1", ("motion.sway.omega_ratio=0.9",), 2000),
    Case("long: lr1 omega/omega_r = 0.9", "sph", "lr1", ("motion.sway.omega_ratio=0.9",) + _SPH, 200),
)


def markdown(outcomes) -> str:
    head = ("| case | solver | periods (s) | wall [s] | outcome | max abs(eta)/h | energy growth | "
            "eta RMS at 0.95 [m] | Mach | notes |\n|---|---|---|---|---|---|---|---|---|---|\n")
    rows = []
    wild = [o for o in outcomes if o.case.violent]
    outcomes = [o for o in outcomes if not o.case.violent]
    for o in outcomes:
        notes = [o.message] if o.message else []
        if o.flagged_at is not None:
            notes.append(f"modal flag at t = {o.flagged_at:.3g} s: {o.flag_reason}")
        notes += o.warnings
        if o.case.solver == "sph":
            notes.append(f"{o.outside} outside, mass {'exact' if o.mass_exact else 'CHANGED'}")
        rows.append(f"| {o.case.name} | {o.case.solver} | {o.periods:.3g} ({o.seconds:.4g}) | {o.wall:.1f} | "
                    f"{o.verdict} | {o.max_eta_over_h:.3g} | {o.energy_growth:.3g} | "
                    f"{o.probe_rms:.3g} | {f'{o.mach:.2g}' if o.case.solver == 'sph' else '-'} | {'; '.join(notes)} |")
    table = head + "\n".join(rows) + "\n" if outcomes else ""
    return table + ("\n" if table and wild else "") + (_violent_markdown(wild) if wild else "")


def _violent_markdown(outcomes) -> str:
    head = ("| case | time reached [s] (periods) | wall [s] | outcome | particles outside | safety-net uses | "
            "smallest dt [s] | steps | largest Mach | energy excess | max abs(eta)/h | notes |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    rows = [f"| {o.case.name} | {o.seconds:.4g} ({o.periods:.3g}) | {o.wall:.1f} | {o.verdict} | {o.outside} | "
            f"{o.reflections} | {o.dt_min:.3g} | {o.steps} | {o.mach:.3g} | {o.energy_excess:.2g} | "
            f"{o.max_eta_over_h:.3g} | {o.message or ('mass exact' if o.mass_exact else 'mass CHANGED')} |"
            for o in outcomes]
    return head + "\n".join(rows) + "\n"


def as_json(outcomes) -> list:
    return [{**asdict(o), "case": asdict(o.case), "passed": o.passed} for o in outcomes]
