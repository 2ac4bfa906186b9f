"""Mirror particles on the four walls of the rectangular tank (Colagrossi &
Landrini 2003, J. Comput. Phys. 191; the fixed ghosts of Marrone et al. 2011
generalise them to other shapes).

Every fluid particle i closer to a wall than the kernel support 2 eps has an
image reflected through that wall (through both walls near a corner: three
images), rebuilt at every stage:
  - position: the reflection of r_i; mass m_i;
  - free slip: the velocity component normal to the wall reversed, the
    tangential one kept;
  - Neumann dp/dn = rho f.n (paper section II): p_image = p_i + rho_i f_w.(r_image - r_i),
    f_w the body force at the wall point (the midpoint of r_i and its image),
    rho_image from the EOS, volume m_i/rho_image;
  - density gradient (for the diffusion term): tangential part that of i, the
    normal part rho_i f_w.n/c0^2 (grad rho = grad p/c0^2).
An approaching particle therefore always meets its own image moving towards
it at twice its normal speed: the continuity equation compresses the pair and
its pressure pushes it back, whatever the state of the fluid around it.
Images exist only where there is liquid, so a free surface meeting a wall
sees a complete kernel on the wall side and a free one above, like any free
surface.

The safety net `reflect_into_tank` puts back a particle that a step would
still carry through a wall (position reflected, normal velocity reversed);
the solver counts and reports every use."""

import numba as nb

from motion.body_force import body_force_at, translational_force
from sph_core.eos import density


@nb.njit(cache=True, inline="always")
def _image(k, i, x, y, flip_x, flip_y, X, Y, U, V, R, P, VOL, mass, kin, f0x, f0y, x0, y0, with_roll, rho0, c0,
           src, FLX, FLY, FWX, FWY):
    """Write image k of particle i at (x, y), with the reversal flags."""
    fx, fy = f0x, f0y
    if with_roll:
        fx, fy = body_force_at(kin, f0x, f0y, 0.5 * (x + X[i]), 0.5 * (y + Y[i]), 0.0, 0.0, x0, y0)
    p = P[i] + R[i] * (fx * (x - X[i]) + fy * (y - Y[i]))  # Neumann dp/dn = rho f.n
    X[k] = x
    Y[k] = y
    U[k] = -U[i] if flip_x else U[i]
    V[k] = -V[i] if flip_y else V[i]
    P[k] = p
    R[k] = density(p, rho0, c0)
    VOL[k] = mass[i] / R[k]
    src[k] = i
    FLX[k] = flip_x
    FLY[k] = flip_y
    FWX[k] = fx
    FWY[k] = fy


@nb.njit(cache=True)
def make_images(nf, L, H, reach, X, Y, U, V, R, P, VOL, mass, kin, x0, y0, g, with_roll, rho0, c0,
                src, FLX, FLY, FWX, FWY):
    """Images of the fluid particles i < nf (X..VOL filled for them) within
    `reach` (2 eps) of a wall, written from index nf on; src[k] is the source
    of entry k (arrays indexed like X). Returns the number of images."""
    f0x, f0y = translational_force(kin, g)
    k = nf
    for i in range(nf):
        x = X[i]
        y = Y[i]
        near_x = x < reach or x > L - reach
        near_y = y < reach or y > H - reach
        mx = -x if x < reach else 2.0 * L - x
        my = -y if y < reach else 2.0 * H - y
        if near_x:
            _image(k, i, mx, y, True, False, X, Y, U, V, R, P, VOL, mass, kin, f0x, f0y, x0, y0, with_roll,
                   rho0, c0, src, FLX, FLY, FWX, FWY)
            k += 1
        if near_y:
            _image(k, i, x, my, False, True, X, Y, U, V, R, P, VOL, mass, kin, f0x, f0y, x0, y0, with_roll,
                   rho0, c0, src, FLX, FLY, FWX, FWY)
            k += 1
        if near_x and near_y:
            _image(k, i, mx, my, True, True, X, Y, U, V, R, P, VOL, mass, kin, f0x, f0y, x0, y0, with_roll,
                   rho0, c0, src, FLX, FLY, FWX, FWY)
            k += 1
    return k - nf


@nb.njit(cache=True, parallel=True)
def image_gradients(nf, ni, src, FLX, FLY, FWX, FWY, R, c0, GX, GY):
    """<grad rho> of the images from their sources (after the fluid's renormalization):
    normal part rho f_w.n/c0^2 (Neumann), tangential part that of the source."""
    for k in nb.prange(nf, nf + ni):
        i = src[k]
        GX[k] = R[i] * FWX[k] / (c0 * c0) if FLX[k] else GX[i]
        GY[k] = R[i] * FWY[k] / (c0 * c0) if FLY[k] else GY[i]


@nb.njit(cache=True)
def reflect_into_tank(s, L, H):
    """Safety net: reflect every particle of the state s = [x, y, u, v, rho]
    that lies outside [0, L] x [0, H] back inside, its normal velocity
    reversed if it points out. Returns the number of reflections."""
    n = 0
    for i in range(s.shape[1]):
        for a in range(2):  # a = 0: x in [0, L], velocity row 2; a = 1: y in [0, H], row 3
            top = L if a == 0 else H
            if s[a, i] < 0.0:
                s[a, i] = -s[a, i]
                s[a + 2, i] = abs(s[a + 2, i])
                n += 1
            elif s[a, i] > top:
                s[a, i] = 2.0 * top - s[a, i]
                s[a + 2, i] = -abs(s[a + 2, i])
                n += 1
    return n
