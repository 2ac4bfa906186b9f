"""Body force per unit mass in the tank frame (DESIGN section 3).

With c = cos(theta), s = sin(theta), (rx, ry) = (x - x0, y - y0):
    f_x = -g s - sway_acc c - heave_acc s + roll_acc ry + roll_rate^2 rx + 2 roll_rate v
    f_y = -g c + sway_acc s - heave_acc c - roll_acc rx + roll_rate^2 ry - 2 roll_rate u
i.e. gravity and the translational acceleration rotated into tank axes, plus
the Euler, centrifugal and Coriolis terms of a frame rotating about r0.
Units: m/s^2. `kin` is the 9-vector of motion.KINEMATICS_NAMES.
"""

import numba as nb
import numpy as np

G = 9.81  # m/s^2, DESIGN section 1


@nb.njit(cache=True)
def translational_force(kin, g):
    """Uniform part (gravity + translation) of f in tank axes: (fx, fy)."""
    c = np.cos(kin[6])
    s = np.sin(kin[6])
    fx = -g * s - kin[2] * c - kin[5] * s
    fy = -g * c + kin[2] * s - kin[5] * c
    return fx, fy


@nb.njit(cache=True)
def effective_gravity(kin, g):
    """Effective gravity normal to the tank bottom at the roll axis [m/s^2]:
    -f_y = g cos(theta) + heave_acc cos(theta) - sway_acc sin(theta); <= 0
    means the liquid would leave the bottom."""
    return -translational_force(kin, g)[1]


@nb.njit(cache=True, inline="always")
def body_force_at(kin, f0x, f0y, x, y, u, v, x0, y0):
    """f at one point (x, y) moving at (u, v), given the uniform part (f0x, f0y)
    of translational_force: adds the Euler, centrifugal and Coriolis terms."""
    w = kin[7]
    dw = kin[8]
    rx = x - x0
    ry = y - y0
    return f0x + dw * ry + w * w * rx + 2.0 * w * v, f0y - dw * rx + w * w * ry - 2.0 * w * u


@nb.njit(cache=True)
def body_force(kin, x, y, u, v, x0, y0, g, with_roll, fx, fy):
    """Fill fx, fy (arrays like x) with the body force at points (x, y) moving
    at (u, v) in the tank frame. with_roll=False skips the rotational terms
    (and never reads roll_rate or roll_acc), for scenes without roll."""
    f0x, f0y = translational_force(kin, g)
    if not with_roll:
        for i in range(x.size):
            fx[i] = f0x
            fy[i] = f0y
        return
    for i in range(x.size):
        fx[i], fy[i] = body_force_at(kin, f0x, f0y, x[i], y[i], u[i], v[i], x0, y0)


@nb.njit(cache=True)
def body_force_at_axis(kin, g):
    """Uniform forcing of the modal system: F1 = f_x(r0), F2 = f_y(r0) at zero
    velocity (DESIGN section 3); the rotational terms vanish at the axis."""
    return translational_force(kin, g)


def body_force_field(kin, x, y, u=None, v=None, axis=(0.0, 0.0), g=G, with_roll=True):
    """Vectorised convenience wrapper: returns (fx, fy) arrays."""
    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    u = np.zeros_like(x) if u is None else np.ascontiguousarray(u, dtype=float)
    v = np.zeros_like(x) if v is None else np.ascontiguousarray(v, dtype=float)
    fx = np.empty_like(x)
    fy = np.empty_like(x)
    body_force(np.asarray(kin, dtype=float), x, y, u, v, float(axis[0]), float(axis[1]),
               g, with_roll, fx, fy)
    return fx, fy
