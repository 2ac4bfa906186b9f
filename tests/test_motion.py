"""motion/: ramp (III.10), exact derivatives, table splines, body force (DESIGN 2-3)."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from motion import G, Harmonic, Motion, MotionConfig, MotionTable, body_force_field
from motion.ramp import ramp


def away_from_ramp_ends(cfg, t, h=1e-3):
    """The ramp is C2 only (its third derivative jumps at both ends), so the FD
    stencil (+-4h) must not straddle an end."""
    return min(abs(t - cfg.ramp_start), abs(t - cfg.ramp_start - cfg.ramp_duration)) > 5 * h


def fd_derivatives(f, t, h):
    """First and second derivatives by 8th-order central differences (error ~ h^8 f^(9))."""
    c1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])
    c2 = np.array([-1 / 560, 8 / 315, -1 / 5, 8 / 5, -205 / 72, 8 / 5, -1 / 5, 8 / 315, -1 / 560])
    vals = np.array([f(t + k * h) for k in range(-4, 5)])
    return np.tensordot(c1, vals, 1) / h, np.tensordot(c2, vals, 1) / h**2


def test_ramp_end_conditions():
    # r(0) = r'(0) = r''(0) = 0, r(1) = 1, r'(1) = r''(1) = 0 (III.10); exact polynomial values
    assert ramp(2.0, 2.0, 3.0) == (0.0, 0.0, 0.0)
    r, dr, d2r = ramp(5.0, 2.0, 3.0)
    assert (r, dr, d2r) == (1.0, 0.0, 0.0)
    r, dr, d2r = ramp(3.5, 2.0, 3.0)  # tau = 1/2: r = 1/2 by symmetry, r' = 30/16 /Td
    assert r == pytest.approx(0.5, abs=1e-15)
    assert dr == pytest.approx(30.0 / 16.0 / 3.0, rel=1e-14)
    assert d2r == pytest.approx(0.0, abs=1e-14)
    # monotone between the ends
    ts = np.linspace(2.0, 5.0, 301)
    rs = np.array([ramp(t, 2.0, 3.0)[0] for t in ts])
    assert np.all(np.diff(rs) >= 0)
    # zero duration: no ramp at all
    assert ramp(-1.0, 0.0, 0.0) == (1.0, 0.0, 0.0)


def test_ramp_derivatives_are_smooth_across_the_ends():
    # C2 at tau = 0 and 1: the one-sided second derivatives agree to FD accuracy (O(h) here)
    for t_end in (2.0, 5.0):
        for side in (-1, 1):
            assert abs(ramp(t_end + side * 1e-4, 2.0, 3.0)[2]) < 60.0 * 1e-4 / 9.0 * 1.01


motions = st.builds(
    lambda a1, w1, p1, a2, w2, p2, a0, w0, p0, t0, td: MotionConfig(
        sway=Harmonic(a1, w1, p1), heave=Harmonic(a2, w2, p2), roll=Harmonic(a0, w0, p0),
        axis=(0.5, 0.1), ramp_start=t0, ramp_duration=td),
    st.floats(0, 0.1), st.floats(0.1, 6), st.floats(-3, 3),
    st.floats(0, 0.1), st.floats(0.1, 6), st.floats(-3, 3),
    st.floats(0, 0.5), st.floats(0.1, 6), st.floats(-3, 3),
    st.floats(0, 2), st.floats(0, 5))


@settings(max_examples=40, deadline=None)
@given(motions, st.floats(0.0, 10.0))
def test_derivatives_match_finite_differences(cfg, t):
    """Velocities and accelerations are exact derivatives of the ramped positions.
    Tolerance: 8th-order FD with h = 1e-3 s has truncation ~ (w h)^8 ~ 1e-19 and
    round-off ~ 1e-16 |q|/h^2 ~ 1e-10 |q|; 1e-7 of the scale covers both."""
    assume(away_from_ramp_ends(cfg, t))
    m = Motion(cfg)
    k = m(t)
    for dof in range(3):
        d1, d2 = fd_derivatives(lambda s: m(s)[3 * dof], t, 1e-3)
        scale = 1e-3 + abs(k[3 * dof + 1]) + abs(k[3 * dof + 2])
        assert abs(d1 - k[3 * dof + 1]) < 1e-7 * scale
        assert abs(d2 - k[3 * dof + 2]) < 1e-6 * scale


def inertial_position(m, r, t, axis):
    """Inertial position of the tank-frame point r(t): X = X_T + r0 + R(theta)(r - r0)."""
    k = m(t)
    c, s = np.cos(k[6]), np.sin(k[6])
    rx, ry = r(t)[0] - axis[0], r(t)[1] - axis[1]
    return np.array([k[0] + axis[0] + c * rx - s * ry, k[3] + axis[1] + s * rx + c * ry])


@settings(max_examples=40, deadline=None)
@given(motions, st.floats(0.0, 10.0), st.floats(0, 1), st.floats(0, 0.3), st.floats(-0.5, 0.5),
       st.floats(-0.5, 0.5))
def test_body_force_is_gravity_minus_inertial_acceleration(cfg, t, x, y, u, v):
    """For a point moving at constant velocity (u, v) in the tank frame (zero
    tank-frame acceleration), f = R^T (g - X'') (DESIGN section 3), X'' by FD.
    Tolerance 1e-6 of (g + |X''|) covers the FD round-off at h = 1e-3 s."""
    assume(away_from_ramp_ends(cfg, t))
    m = Motion(cfg)
    axis = cfg.axis
    path = lambda s: np.array([x + u * (s - t), y + v * (s - t)])  # noqa: E731
    _, acc = fd_derivatives(lambda s: inertial_position(m, path, s, axis), t, 1e-3)
    th = m(t)[6]
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    expected = R.T @ (np.array([0.0, -G]) - acc)
    fx, fy = body_force_field(m(t), [x], [y], [u], [v], axis=axis)
    assert np.allclose([fx[0], fy[0]], expected, atol=1e-6 * (G + np.abs(acc).max()))


def test_no_roll_scene_skips_rotational_terms():
    """Without roll the rotational terms are not evaluated: NaN roll rate and
    acceleration (never produced by a real motion) leave the force finite."""
    kin = np.zeros(9)
    kin[2], kin[5] = 0.3, -0.2
    kin[7] = kin[8] = np.nan
    x = np.linspace(0, 1, 5)
    fx, fy = body_force_field(kin, x, x, axis=(0.5, 0.0), with_roll=False)
    assert np.allclose(fx, -0.3) and np.allclose(fy, -G + 0.2)
    fx, _ = body_force_field(kin, x, x, axis=(0.5, 0.0), with_roll=True)
    assert np.all(np.isnan(fx))
    assert not Motion(MotionConfig(sway=Harmonic(0.01, 2.0))).has_roll
    assert Motion(MotionConfig(roll=Harmonic(0.01, 2.0))).has_roll


def test_table_motion_reproduces_a_sampled_harmonic():
    """A table sampled from A sin(w t) at 200 points per period: the cubic spline's
    derivatives match the exact ones to its O((w dt)^2) accuracy for the second
    derivative (relative (2 pi/200)^2 ~ 1e-3; 5e-3 allowed, spline ends excluded)."""
    w, a = 2.0, 0.05
    t = np.linspace(0, 20, 2001)
    tab = MotionTable(t, a * np.sin(w * t), 0.5 * a * np.sin(w * t), 0.1 * np.sin(w * t))
    m = Motion(MotionConfig(table=tab))
    for s in np.linspace(2, 18, 37):
        k = m(s)
        assert k[0] == pytest.approx(a * np.sin(w * s), abs=1e-8)
        assert k[1] == pytest.approx(a * w * np.cos(w * s), abs=1e-5 * a * w)
        assert k[2] == pytest.approx(-a * w * w * np.sin(w * s), abs=5e-3 * a * w * w)
    assert m.has_roll
