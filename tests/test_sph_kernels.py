"""sph_core kernels: Wendland normalisation, exact renormalized gradient,
vanishing density diffusion for a hydrostatic field, exact mass."""

import numpy as np
import pytest

from sph_core import SPHConfig, SPHSolver
from sph_core import blocks as bl
from sph_core.forces import fluid_rhs
from sph_core.kernel import dw_dr_over_r, gradient_factor, w
from sph_core.renormalization import renormalize


def test_wendland_kernel_is_normalised():
    """int W dA = 1 and int r dW/dr dA = -2 (i.e. -int r (x) grad W = I) in 2D, by
    a 4000-point radial rule: tolerance 1e-6."""
    eps = 0.3
    r = (np.arange(4000) + 0.5) * (2 * eps / 4000)
    dr = 2 * eps / 4000
    assert np.sum([w(x, eps) * 2 * np.pi * x for x in r]) * dr == pytest.approx(1.0, abs=1e-6)
    assert np.sum([dw_dr_over_r(x, eps) * x * x * 2 * np.pi * x for x in r]) * dr == pytest.approx(-2.0, abs=1e-6)
    h = 1e-6 * eps  # central difference of W: truncation ~1e-12, round-off ~1e-9 relative; 1e-6 leaves margin
    fd = [(w(x + h, eps) - w(x - h, eps)) / (2 * h * x) for x in r[10:-10]]
    assert np.allclose([dw_dr_over_r(x, eps) for x in r[10:-10]], fd, rtol=1e-6)


def block_with_linear_density(n=24, dx=0.01, grad=(3.0, -7.0), rho0=1000.0):
    xs = (np.arange(n) + 0.5) * dx
    X, Y = np.meshgrid(xs, xs, indexing="ij")
    x, y = X.ravel().copy(), Y.ravel().copy()
    rng = np.random.default_rng(1)
    x += rng.uniform(-0.1, 0.1, x.size) * dx  # a disordered lattice: no help from symmetry
    y += rng.uniform(-0.1, 0.1, y.size) * dx
    rho = rho0 + grad[0] * x + grad[1] * y
    return x, y, rho, np.full(x.size, dx * dx)


def neighbour_sums(x, y, rho, vol, eps, u=None, v=None, p=None, walls=0, ghosts=False):
    """The cell blocks of a free block of particles, the last `walls` of them
    wall particles (fixed ghosts, or mirror images), with the renormalization
    done: (blocks, its outputs GX .. L22)."""
    n = x.size
    F = np.zeros((bl.FIELDS, n))
    F[bl.X], F[bl.Y], F[bl.R], F[bl.VOL], F[bl.PW], F[bl.FLUID] = x, y, rho, vol, 1.0, 1.0
    F[bl.FLUID, n - walls:] = 0.0
    for row, field in ((bl.U, u), (bl.V, v), (bl.P, p)):
        F[row] = 0.0 if field is None else field
    b = bl.CellBlocks(-0.1, -0.1, 0.4, 0.4, eps, n).load(F, n - walls, walls)
    out = {k: np.zeros(n) for k in ("LAM", "L11", "L12", "L21", "L22")}
    renormalize(*b.args, gradient_factor(eps), F, out["LAM"], out["L11"], out["L12"], out["L21"], out["L22"], ghosts)
    b.update(F, bl.GRADIENT_ROWS)
    out["GX"], out["GY"] = F[bl.GX], F[bl.GY]
    return b, out


def block_rhs(b, eps, c0, alpha, delta=0.1, ghosts=False):
    """drho, du, dv of fluid_rhs on the blocks b (no body force, no tensile control)."""
    n = b.nf
    z, drho, du, dv = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    fluid_rhs(*b.args, gradient_factor(eps), z, z, delta, c0, alpha, 1000.0, drho, du, dv, False, z, ghosts)
    return drho, du, dv


@pytest.mark.parametrize("ghosts", [True, False], ids=["fixed ghosts", "mirror images"])
def test_no_diffusive_flux_crosses_a_wall_of_fixed_ghosts(ghosts):
    """The block's bottom rows as wall particles whose density is off the linear
    field by 1 kg/m^3 (a ghost's smoothed MLS value): as fixed ghosts they change
    neither the fluid's density gradient nor its diffusion (no flux through the
    wall, sph_core.forces), as mirror images both (their density is their
    source's, and kept)."""
    x, y, rho, vol = block_with_linear_density()
    order = np.argsort(y >= 0.03)  # the particles below y = 0.03 last: the walls
    x, y, rho = x[order][::-1].copy(), y[order][::-1].copy(), rho[order][::-1].copy()
    walls = int(np.sum(y < 0.03))
    drho_wall = rho.copy()
    drho_wall[-walls:] += 1.0
    runs = []
    for field in (rho, drho_wall):
        b, o = neighbour_sums(x, y, field, vol, 0.02, walls=walls, ghosts=ghosts)
        runs.append((o["GX"][:-walls].copy(), o["GY"][:-walls].copy(), block_rhs(b, 0.02, 20.0, 0.0, ghosts=ghosts)[0]))
    changed = [np.max(np.abs(a - b)) for a, b in zip(*runs)]
    if ghosts:
        assert changed == [0.0, 0.0, 0.0]
    else:
        assert min(changed) > 0.0


def test_renormalized_gradient_is_exact_for_a_linear_field():
    """<grad rho>_i = L_i sum (rho_j - rho_i) grad W V_j reproduces a linear field's
    gradient at every particle with a regular matrix, the block's edges included
    (round-off: 1e-9 relative)."""
    x, y, rho, vol = block_with_linear_density()
    _, o = neighbour_sums(x, y, rho, vol, 0.02)
    assert np.allclose(o["GX"], 3.0, rtol=1e-9) and np.allclose(o["GY"], -7.0, rtol=1e-9)
    inner = (x > 0.06) & (x < 0.18) & (y > 0.06) & (y < 0.18)
    corner = (x < 0.015) & (y < 0.015)
    assert np.all(np.abs(o["LAM"][inner] - 1) < 0.05) and np.all(o["LAM"][corner] < 0.75)


def test_density_diffusion_vanishes_for_a_linear_density():
    """With u = 0 the continuity equation reduces to the diffusion term, which
    vanishes pair by pair for a linear density with exact gradients (DESIGN
    section 5): |drho/dt| below 1e-10 of the term's scale delta eps c0 |grad rho|/eps
    (double round-off of terms 2 (rho_j - rho_i)/r^2 ~ 1e3 times the sum:
    measured 4.7e-12; the bump below, where the term must act, gives 0.13 of it)."""
    x, y, rho, vol = block_with_linear_density()
    eps, c0 = 0.02, 10.0
    b, _ = neighbour_sums(x, y, rho, vol, eps, p=c0**2 * (rho - 1000))
    drho, _, _ = block_rhs(b, eps, c0, 0.0)
    scale = 0.1 * eps * c0 * np.hypot(3.0, 7.0) / eps
    print("MEASURED max |drho/dt| / scale:", np.abs(drho).max() / scale)
    assert np.abs(drho).max() < 1e-10 * scale
    # and it is not zero for a density bump: the term really diffuses
    bump = rho + 5.0 * np.exp(-((x - 0.12) ** 2 + (y - 0.12) ** 2) / 0.02**2)
    b, _ = neighbour_sums(x, y, bump, vol, eps, p=c0**2 * (bump - 1000))
    drho, _, _ = block_rhs(b, eps, c0, 0.0)
    assert drho[np.argmax(bump)] < -1.0


def direct_sums(x, y, u, v, rho, p, vol, eps, delta, c0, alpha, rho0):
    """Eq. II.1 and the renormalization summed over every pair of a free block
    (no walls, no body force) in double precision, by dense matrices."""
    rx, ry = x[None, :] - x[:, None], y[None, :] - y[:, None]   # r_j - r_i, row i
    r = np.hypot(rx, ry)
    f = np.vectorize(dw_dr_over_r)(r, eps)                    # (dW/dr)/r, sph_core.kernel
    np.fill_diagonal(f, 0.0)
    gx, gy = -f * rx * vol[None, :], -f * ry * vol[None, :]    # grad_i W_ij V_j
    m = np.array([[(gx * rx).sum(1), (gx * ry).sum(1)], [(gy * rx).sum(1), (gy * ry).sum(1)]])
    drho = rho[None, :] - rho[:, None]
    sx, sy = (drho * gx).sum(1), (drho * gy).sum(1)
    det = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    GX, GY = (m[1, 1] * sx - m[0, 1] * sy) / det, (-m[1, 0] * sx + m[0, 0] * sy) / det
    np.fill_diagonal(r, np.inf)  # no self pair
    inv_r2 = 1.0 / r**2
    ux, uy = u[None, :] - u[:, None], v[None, :] - v[:, None]
    psi_x = 2.0 * drho * rx * inv_r2 - (GX[:, None] + GX[None, :])
    psi_y = 2.0 * drho * ry * inv_r2 - (GY[:, None] + GY[None, :])
    pi = (ux * rx + uy * ry) * inv_r2
    pp = p[:, None] + p[None, :]
    d_rho = -rho * (ux * gx + uy * gy).sum(1) + delta * eps * c0 * (psi_x * gx + psi_y * gy).sum(1)
    kv = alpha * eps * c0 * rho0
    du = (-(pp * gx).sum(1) + kv * (pi * gx).sum(1)) / rho
    dv = (-(pp * gy).sum(1) + kv * (pi * gy).sum(1)) / rho
    return GX, GY, d_rho, du, dv


def test_pair_sums_match_the_direct_double_sum_of_eq_II_1():
    """renormalize and fluid_rhs on the cell blocks against the dense double
    sum over all pairs, on a disordered block with random velocities and
    densities: within 1e-12 of each field's largest value (double round-off,
    1e-16 a term, over ~100 candidates whose sums partly cancel: measured
    2-6e-16). The pair forces cancel: total momentum change below 1e-12 of
    sum |m du| (measured 1e-17: round-off)."""
    x, y, rho, vol = block_with_linear_density()
    n, eps, c0 = x.size, 0.02, 10.0
    rng = np.random.default_rng(3)
    u, v = rng.normal(0.0, 0.1, n), rng.normal(0.0, 0.1, n)
    rho = rho + rng.normal(0.0, 1.0, n)
    p = c0**2 * (rho - 1000.0)
    b, o = neighbour_sums(x, y, rho, vol, eps, u, v, p)
    drho, du, dv = block_rhs(b, eps, c0, 0.05)
    want = direct_sums(x, y, u, v, rho, p, vol, eps, 0.1, c0, 0.05, 1000.0)
    got = (o["GX"], o["GY"], drho, du, dv)
    err = [np.abs(g - w_).max() / np.abs(w_).max() for g, w_ in zip(got, want)]
    m = rho * vol
    net = [abs(np.sum(m * a)) / np.sum(np.abs(m * a)) for a in (du, dv)]
    print("MEASURED blocks against the direct sum (GX, GY, drho, du, dv):", err, "net force:", net)
    assert max(err) < 1e-12
    assert abs(np.sum(m * du)) < 1e-12 * np.sum(np.abs(m * du))
    assert abs(np.sum(m * dv)) < 1e-12 * np.sum(np.abs(m * dv))


def test_sums_do_not_depend_on_the_thread_count():
    """Each particle sums its own neighbours in a fixed order (no shared
    accumulators), so the right-hand side is the same bit for bit on one
    thread and on all: a sweep's numbers do not depend on its workers."""
    import numba

    most = numba.config.NUMBA_NUM_THREADS  # what the process may use (an earlier test may have set fewer)
    if most < 2:
        pytest.skip("one thread only: nothing to compare")
    cfg = SPHConfig(length=0.4, height=0.2, depth=0.05, breadth=0.1, resolution=8)
    s = SPHSolver(cfg)
    s.S[2] = 0.1 * np.sin(7.0 * s.S[0])
    s.S[4] += np.random.default_rng(5).normal(0.0, 0.5, s.nf)
    d = []
    for t in (1, most):  # the count is restored after the test (conftest._numba_threads_restored)
        numba.set_num_threads(t)
        s.rhs(s.S, s.D)
        d.append(s.D.copy())
    assert np.array_equal(d[0], d[1])


def test_mass_is_exact_and_particles_are_kept():
    """Particles carry fixed masses: after 200 steps of forced sway, the masses are
    bitwise the initial ones and their sum is the initial fluid mass."""
    cfg = SPHConfig(length=0.4, height=0.2, depth=0.05, breadth=0.1, resolution=8)
    s = SPHSolver(cfg)
    m0 = s.mass.copy()
    kin = np.zeros(9)
    for k in range(200):
        kin[2] = 2.0 * np.sin(10 * k * s.dt)
        s.advance(k * s.dt, s.dt, kin)
    assert s.S.shape[1] == m0.size and np.array_equal(s.mass, m0)
    assert s.diagnostics()["mass"] == pytest.approx(cfg.breadth * m0.sum(), rel=1e-15)


def test_wall_safety_net_puts_particles_back_and_counts_them():
    """mirror.reflect_into_tank: a particle past a wall is reflected inside with
    its normal velocity pointing inwards (past a corner: both), counted once
    per wall crossed; particles inside are untouched."""
    from sph_core.mirror import reflect_into_tank

    s = np.array([[-0.01, 0.5, 1.02, 1.01], [0.1, 0.1, 0.2, -0.02], [-1.0, 0.3, 2.0, 1.0],
                  [0.5, 0.1, 0.0, -3.0], [1000.0] * 4])
    inside = s[:, 1].copy()
    assert reflect_into_tank(s, 1.0, 0.5) == 4  # left; right; right and bottom
    assert np.allclose(s[:2, 0], [0.01, 0.1]) and s[2, 0] == 1.0
    assert np.array_equal(s[:, 1], inside)
    assert np.allclose(s[:2, 2], [0.98, 0.2]) and s[2, 2] == -2.0
    assert np.allclose(s[:2, 3], [0.99, 0.02]) and s[2, 3] == -1.0 and s[3, 3] == 3.0


def test_steps_are_sized_by_the_flow_and_land_on_the_interval():
    """timestep.stable_step: a uniform flow |u| = c0 halves the acoustic step
    cfl eps/(c0 + |u|); advance() divides an interval evenly and ends exactly
    on it, counting its steps and the smallest one."""
    from sph_core.timestep import stable_step

    cfg = SPHConfig(length=0.4, height=0.2, depth=0.05, breadth=0.1, resolution=8, nu_sph=0.0)
    s = SPHSolver(cfg)
    at_rest, _ = stable_step(s.S, np.zeros_like(s.S), cfg.eps, s.c0, 0.0, cfg.cfl)
    moving = s.S.copy()
    moving[2] = s.c0
    fast, umax = stable_step(moving, np.zeros_like(s.S), cfg.eps, s.c0, 0.0, cfg.cfl)
    assert at_rest == pytest.approx(cfg.cfl * cfg.eps / s.c0, rel=1e-14) and fast == pytest.approx(at_rest / 2)
    assert umax == s.c0
    kin = np.zeros(9)
    kin[2] = 3.0
    s.advance(0.0, 7.3 * s.dt, kin)
    assert s.t == 7.3 * s.dt and s.steps >= 8 and s.dt_min <= 7.3 * s.dt / 8


def test_callable_kinematics_are_held_over_each_step_from_its_start():
    """advance(t, dt, kin) with kin a function of time: the same numbers, to
    round-off, as one advance per step with kin(step start) held; the interval is divided
    by the state's steps, not one call per nominal step (which a moving liquid
    splits in two), and the loads at t + dt see kin(t + dt)."""
    cfg = SPHConfig(length=0.4, height=0.2, depth=0.05, breadth=0.1, resolution=8)
    a, b = SPHSolver(cfg), SPHSolver(cfg)
    calls = []

    def kin(t):
        calls.append(t)
        k = np.zeros(9)
        k[2] = 2.0 * np.sin(10.0 * t)
        return k

    a.advance(0.0, 12.0 * a.dt, kin)
    starts, end = calls[:-1], calls[-1]
    assert end == 12.0 * a.dt and len(starts) == a.steps < 24
    assert a.kin[2] == kin(end)[2]
    for t0, t1 in zip(starts, starts[1:] + [end]):
        b.advance(t0, t1 - t0, kin(t0))
    assert b.steps == a.steps
    rel = np.abs(a.S - b.S).max(axis=1) / np.abs(a.S).max(axis=1)
    print("MEASURED callable against held kinematics, per state row:", rel)
    assert rel.max() < 1e-12  # measured 5e-14: the step lengths differ in their last bit


def test_compression_energy_is_the_integral_of_p_over_rho_squared():
    """timestep.internal_energy: sum m c0^2 (ln(rho/rho0) + rho0/rho - 1) against a
    quadrature of int p/rho^2 drho for p = c0^2 (rho - rho0) (II.1), 1e-10."""
    from scipy.integrate import quad

    from sph_core.timestep import internal_energy

    rho, m, c0 = np.array([990.0, 1000.0, 1013.0]), np.array([1.0, 2.0, 0.5]), 12.0
    e = sum(mi * quad(lambda r: c0**2 * (r - 1000.0) / r**2, 1000.0, ri)[0] for mi, ri in zip(m, rho))
    assert internal_energy(m, rho, 1000.0, c0) == pytest.approx(e, rel=1e-10)


def test_a_layer_laid_under_a_modal_wave_reads_back_its_surface():
    """A sweep's modal start (SPHSolver.lay_wave): under eta = sum H_n cos(n k x)
    with u = sum U_n sin(n k x), v = -y du/dx, the layer keeps the still
    layer's volume exactly (the cosines sum to zero over the lattice columns),
    its probes read eta back within 1e-3 h (measured 2.3e-4 h at h/dx = 10:
    the probes' kernel mass) and the continuity equation sees the velocity
    field as divergence-free: median |D rho/Dt|/rho below 2% of max |du/dx|
    (measured 0.46%; laid with v = 0 it is 45%)."""
    cfg = SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=10)
    L, h = cfg.length, cfg.depth
    xp = np.array([0.05, 0.25, 0.5, 0.75, 0.95]) * L
    s = SPHSolver(cfg, xp)
    k = np.pi / L
    w = np.sqrt(cfg.g * k * np.tanh(k * h))
    a = 0.2 * h
    H, U = np.array([a, 0.3 * a]), np.array([a * w / (k * h), 0.2 * a * w / (k * h)])
    s.lay_wave(H, U)
    assert np.sum(s.mass / s.S[4]) == pytest.approx(L * h, rel=1e-12)
    eta = H[0] * np.cos(k * xp) + H[1] * np.cos(2 * k * xp)
    assert np.abs(s.elevations() - eta).max() < 1e-3 * h
    s.rhs(s.S, s.D)
    inner = ~s.free_surface() & (s.S[0] > 3 * cfg.eps) & (s.S[0] < L - 3 * cfg.eps) & (s.S[1] > 2 * cfg.eps)
    du_dx = k * abs(U[0]) + 2 * k * abs(U[1])
    assert np.median(np.abs(s.D[4][inner] / s.S[4][inner])) < 0.02 * du_dx


def _ghost_values_and_their_neighbours(s):
    """(mirror-point u, v of each fixed ghost, read back through its free-slip
    flips, and the fluid particles within the support of each mirror point)."""
    s._prepare(s.S)
    g = slice(s.nf, s.nf + s.ng)
    um = np.where(s.flip_x, -s.U[g], s.U[g])
    vm = np.where(s.flip_y, -s.V[g], s.V[g])
    r2 = (s.S[0][None, :] - s.mx[:, None]) ** 2 + (s.S[1][None, :] - s.my[:, None]) ** 2
    return um, vm, [np.nonzero(row < 4 * s.cfg.eps**2)[0] for row in r2]


def test_ghost_fit_is_exact_for_a_linear_field_and_bounded_in_a_thin_sheet():
    """boundary.update_ghosts: the first-order MLS fit at the mirror points
    reproduces a linear velocity field u = 0.3 + 2 x - y, v = -0.1 + x + 3 y
    wherever the mirror point is wet (to 1e-12 of the field's range: double
    round-off of the 3 x 3 solve; measured 8e-16), so the limiter leaves it alone; in a sheet one particle
    thick with random velocities, where the fit extrapolates, every ghost
    value stays within its neighbours' range widened by OVERSHOOT times it
    (the MLS of a sheet had put ghost pressures at 10x the neighbours' largest
    in the A/h = 3 case, docs/limitations.md)."""
    from sph_core.boundary import OVERSHOOT

    cfg = SPHConfig(length=0.4, height=0.2, depth=0.05, breadth=0.1, resolution=8)
    s = SPHSolver(cfg)
    x, y = s.S[0], s.S[1]
    s.S[2], s.S[3] = 0.3 + 2 * x - y, -0.1 + x + 3 * y
    um, vm, nbrs = _ghost_values_and_their_neighbours(s)
    full = s.my < cfg.depth - 2 * cfg.eps  # mirror points whose whole support lies below the surface
    assert full.sum() > 20
    span = np.ptp(s.S[2])
    assert np.allclose(um[full], 0.3 + 2 * s.mx[full] - s.my[full], atol=1e-12 * span)
    assert np.allclose(vm[full], -0.1 + s.mx[full] + 3 * s.my[full], atol=1e-12 * span)

    rng = np.random.default_rng(3)
    sheet = s.S[1] < s.lattice.dx_y          # keep the bottom row, lift the rest to the roof's
    s.S[1, ~sheet] = cfg.height - 0.5 * s.lattice.dx_y - rng.uniform(0, 0.3, (~sheet).sum()) * s.lattice.dx_y
    s.S[1, sheet] += rng.uniform(-0.2, 0.2, sheet.sum()) * s.lattice.dx_y
    s.S[2:4] = rng.uniform(-1.0, 1.0, s.S[2:4].shape)
    um, vm, nbrs = _ghost_values_and_their_neighbours(s)
    checked = 0
    for k, js in enumerate(nbrs):
        if js.size == 0 or um[k] == 0.0 and vm[k] == 0.0:  # no neighbours, or a dry mirror point
            continue
        for value, field in ((um[k], s.U[js]), (vm[k], s.V[js])):
            spread = OVERSHOOT * np.ptp(field)
            assert field.min() - spread - 1e-12 <= value <= field.max() + spread + 1e-12
        checked += 1
    assert checked > 20
