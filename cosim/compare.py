"""Comparison of probe signals between solvers over a time window.

Amplitude: half the peak-to-peak range in the window [m]. Phase: from a
least-squares fit of a cos(w t) + b sin(w t) + c at the forcing frequency w,
reported in forcing periods (b's phase minus a's, wrapped to [-0.5, 0.5)).
RMS difference: sqrt(mean((b - a)^2)) over the window [m], on the common
time samples of the co-simulation.

Window: the second half of the valid part of the run, moved to start at the
end of the ramp when the ramp ends before the last quarter of that part
(`window_after_ramp` says whether it does). The pair comparison's valid part
ends before the first solver's flag (cosim.master.Flag): no sample at or after
a flag is compared. Each solver is also summarised alone over its own valid
part (`solvers`), so a solver flagged early does not cut the other's
statistics; a ship scene's roll is summarised over the run (`ship`), and
each pressure sensor over each solver's valid part (`sensors`)."""

import itertools

import numpy as np

from cosim.impacts import impact_statistics


def analysis_window(scene, t_last):
    """[start, end] of the comparison: the second half of [0, t_last], and
    after the ramp when the ramp ends before the last quarter."""
    ramp_end = scene.motion.ramp_start + scene.motion.ramp_duration
    start = max(ramp_end, 0.5 * t_last) if ramp_end < 0.75 * t_last else 0.5 * t_last
    return float(start), float(t_last)


def valid_end(result, solver=None) -> float:
    """Time [s] of the last row before the first flag of any solver, or of
    `solver` alone (the last row if none)."""
    t = result.time
    if not t.size:
        return 0.0
    first = min((f.time for f in result.flags if solver in (None, f.solver)), default=np.inf)
    before = t[t < first - 1e-9]
    return float(before[-1]) if before.size else 0.0


def forcing_omega(scene):
    """Frequency of the first moving degree of freedom [rad/s], or None (still water, tables)."""
    for dof in ("sway", "heave", "roll"):
        d = getattr(scene.motion, dof)
        if d is not None and d.amplitude > 0.0:
            return d.omega
    return None


def harmonic_fit(t, x, omega):
    """(amplitude, phase [rad]) of the best fit x ~ A cos(omega t - phase) + c."""
    basis = np.column_stack([np.cos(omega * t), np.sin(omega * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(basis, x, rcond=None)
    return float(np.hypot(a, b)), float(np.arctan2(b, a))


def signal_stats(t, x, omega=None):
    stats = {"max": float(np.max(x)), "min": float(np.min(x)),
             "amplitude": float(0.5 * (np.max(x) - np.min(x))), "mean": float(np.mean(x)),
             "rms": float(np.sqrt(np.mean(x**2)))}
    if omega is not None:
        stats["fundamental_amplitude"], stats["fundamental_phase_rad"] = harmonic_fit(t, x, omega)
    return stats


def compare_pair(t, a, b, omega=None):
    """Differences of signal b against signal a (same samples)."""
    out = {"amplitude_ratio": float((np.max(b) - np.min(b)) / max(np.max(a) - np.min(a), 1e-300)),
           "rms_difference": float(np.sqrt(np.mean((b - a) ** 2)))}
    if omega is not None:
        _, pa = harmonic_fit(t, a, omega)
        _, pb = harmonic_fit(t, b, omega)
        out["phase_difference_periods"] = float(((pb - pa) / (2 * np.pi) + 0.5) % 1.0 - 0.5)
    return out


def _window(scene, result, solver=None):
    """(start, end, the samples inside) of the comparison window of the valid
    part: that of every solver, or of `solver` alone."""
    w0, w1 = analysis_window(scene, valid_end(result, solver))
    t = result.time
    return w0, w1, (t >= w0) & (t <= w1)


def compare_run(scene, result, probes=("eta_095", "eta_099", "eta_100")) -> dict:
    t = result.time
    w0, w1, sel = _window(scene, result)
    omega = forcing_omega(scene)
    solvers = [s for s in scene.run.solvers if f"{s}.{probes[0]}" in result.columns]
    ramp_end = scene.motion.ramp_start + scene.motion.ramp_duration
    report = {"scene": scene.name, "completed": result.completed, "message": result.message,
              "flags": {f.solver: {"invalid_at_s": f.time, "reason": f.reason, "action": f.action}
                        for f in result.flags},
              "window_s": [w0, w1], "window_after_ramp": bool(w0 >= ramp_end - 1e-9),
              "forcing_omega_rad_s": omega, "probes": {}, "pairs": []}
    report["solvers"] = {s: _alone(scene, result, s, probes, omega) for s in solvers}
    if scene.sensors:
        report["sensors"] = {p.name: {"x_m": p.x, "y_m": p.y, **{s: _sensor(scene, result, s, p.name)
                                                                  for s in solvers}} for p in scene.sensors}
    if "ship.roll" in result.columns:
        report["ship"] = _roll(scene, t, result.signal("ship.roll"), omega, (w0, w1)) if t.size > 1 else {}
    if sel.sum() < 2:
        return report
    ts = t[sel]
    for p in probes:
        report["probes"][p] = {s: signal_stats(ts, result.signal(f"{s}.{p}")[sel], omega) for s in solvers}
    for a, b in itertools.combinations(solvers, 2):
        for p in probes:
            d = compare_pair(ts, result.signal(f"{a}.{p}")[sel], result.signal(f"{b}.{p}")[sel], omega)
            report["pairs"].append({"a": a, "b": b, "probe": p, **d})
    return report


def _roll(scene, t, roll, omega, window) -> dict:
    """The ship's roll: its statistics over the comparison window (`roll_rad`,
    the steady part: after the ramp, the second half of the valid run; the
    window in `roll_window_s`) and, after the ramp (`significant_window_s`),
    the significant roll amplitude 2 std(roll) [rad] (the naval
    convention, as the sea's significant amplitude is 2 sqrt(m0)), the
    significant double amplitude 4 std(roll) (as the significant wave height
    is 4 sqrt(m0)), the samples they rest on, and the roll's
    spectrum S(omega) [rad^2 s/rad] (Welch, segments of 1/8 of the record,
    Hann window: scipy.signal.welch; one-sided, int S d omega = variance)."""
    from scipy.signal import welch

    inside = (t >= window[0]) & (t <= window[1])
    out = {"roll_rad": signal_stats(t[inside], roll[inside], omega) if inside.sum() >= 2 else {},
           "roll_window_s": [float(window[0]), float(window[1])]}
    after = t >= scene.motion.ramp_start + scene.motion.ramp_duration
    x = roll[after]
    if after.any():
        out["significant_window_s"] = [float(t[after][0]), float(t[after][-1])]
    if x.size >= 16:
        dt = float(np.median(np.diff(t)))
        f, s = welch(x - x.mean(), fs=1.0 / dt, nperseg=max(16, x.size // 8))
        out["significant_roll_rad"] = float(2.0 * np.std(x))
        out["significant_roll_double_amplitude_rad"] = float(4.0 * np.std(x))
        out["significant_roll_samples"] = int(x.size)
        out["roll_spectrum"] = {"omega_rad_s": (2 * np.pi * f).tolist(), "s_rad2_s": (s / (2 * np.pi)).tolist()}
    return out


def _sensor(scene, result, solver, name) -> dict:
    """One sensor of one solver over the solver's whole valid part: the
    largest and mean pressure [Pa] at the communication points, the largest
    peak within a step where the solver gives one, the samples counted, and
    the impacts above scene.impact_threshold (cosim.impacts; for the modal
    system, which has no impact pressure, `modelled` false and why)."""
    t = result.time
    sel = t <= valid_end(result, solver) + 1e-9 if result.flag(solver) else np.ones(t.size, dtype=bool)
    p = result.signal(f"{solver}.p_{name}")[sel]
    out = {"samples": int(p.size), "max_pa": float(np.max(p)) if p.size else None,
           "mean_pa": float(np.mean(p)) if p.size else None}
    peaks = result.signal(f"{solver}.p_{name}_peak")[sel] if f"{solver}.p_{name}_peak" in result.columns else None
    if peaks is not None and p.size:
        out["peak_in_step_max_pa"] = float(np.max(peaks))
    if solver == "modal":  # its pressure is hydrostatic under its surface (modal_core.observe.pressures)
        out["impacts"] = {"modelled": False, "why": NO_MODAL_IMPACTS}
    else:
        out["impacts"] = impact_statistics(t[sel], p, scene.impact_threshold, peaks, scene.impact_separation)
    return out


NO_MODAL_IMPACTS = ("the modal system's pressure is hydrostatic under its surface: it has no impact pressure, so "
                    "its impacts are not counted")


def _alone(scene, result, solver, probes, omega) -> dict:
    """One solver's statistics over the window of its own valid part."""
    w0, w1, sel = _window(scene, result, solver)
    out = {"window_s": [w0, w1], "probes": {}}
    if sel.sum() >= 2:
        ts = result.time[sel]
        out["probes"] = {p: signal_stats(ts, result.signal(f"{solver}.{p}")[sel], omega) for p in probes}
    return out


def largest_difference(a, b) -> dict:
    """Column -> max |a - b| / max |a| of two RunResults of the same scene
    (the same columns), 0 where both are identically zero and inf where only
    a is: how far a second chain (native FMUs, another host) is from the first."""
    A, B = a.array(), b.array()
    if A.shape != B.shape or list(a.columns) != list(b.columns):
        raise ValueError(f"the runs differ in shape: {A.shape} {B.shape}")
    out = {}
    for j, name in enumerate(a.columns):
        scale, d = np.max(np.abs(A[:, j])), np.max(np.abs(A[:, j] - B[:, j]))
        out[name] = float(d / scale) if scale > 0 else (0.0 if d == 0 else float("inf"))
    return out
