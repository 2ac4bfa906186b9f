"""A Scene's solver configurations. Kept apart from the scene model so that
code which needs only the scene (the TankMotion FMU) does not import the
solvers."""

import math
from dataclasses import replace
from functools import lru_cache

from scene.model import G, Scene, SphSpec

VIOLENT_C0_FACTOR = 2.5  # c0 = 25 sqrt(g_max h) where the flow throws jets (sph_sound_speed)


def modal_warnings(scene: Scene) -> list:
    """Why this tank and filling lie outside the range of the modal system (modal_core)."""
    from modal_core.coefficients import range_warnings

    return range_warnings(scene.tank.length, scene.tank.breadth, scene.fluid.depth, scene.fluid.viscosity, G)


def modal_exit(scene: Scene):
    """(t [s], reason) where the modal system, run over the scene's
    prescribed motion to run.t_end, first leaves its range (breaking slope or
    dry bed, ModalSolver.validity, read at every run.comm_step, the inputs
    linear over the step), or None if it stays in range. Costs 0.01-0.5 s
    for the built-in scenes. A ship's roll is computed, not
    prescribed: cosim.ship_loop.modal_exit runs the coupled loop instead."""
    if scene.ship is not None:
        raise ValueError("a scene with [ship] leaves the modal range by its coupled roll: cosim.ship_loop.modal_exit")
    return _modal_exit(modal_only(scene))


def modal_only(scene: Scene) -> Scene:
    """The scene as the modal system alone sees it (the SPH settings left at
    their defaults), so that SPH runs of one scene share one modal_exit."""
    return replace(scene, sph=SphSpec(), run=replace(scene.run, solvers=("modal",)))


@lru_cache(maxsize=64)
def _modal_exit(scene: Scene):
    from modal_core import ModalSolver
    from motion import Motion

    solver, motion, dt = ModalSolver(modal_config(scene)), Motion(scene.motion_config()), scene.run.comm_step
    for i in range(int(math.ceil(scene.run.t_end / dt - 1e-9))):  # read at every communication point, as the FMU
        solver.advance(i * dt, dt, motion(i * dt), motion((i + 1) * dt))
        v = solver.validity()
        if not v.ok:
            return float((i + 1) * dt), v.reason
    return None


def sph_sound_speed(scene: Scene, find_exit=None):
    """(c0 [m/s], why) of the scene: sph.sound_speed if set, else the
    paper's c0 = 10 sqrt(g_max h) (section II: Mach 0.2 at the speed
    2 sqrt(g h) of a bore or dam-break front), raised to 25 sqrt(g_max h)
    where the flow throws run-up jets and splash faster than that against
    the walls: the modal system of the scene leaves its range (breaking or
    a dry bed; find_exit() gives modal_exit's answer, called only where the
    rule needs it; default: modal_exit of the scene), or the liquid
    starts as a block (a dam break). In the violent set (docs/limitations.md)
    the largest particle speed reached 1.3-2.1 times 2 sqrt(g_max h), so
    25 sqrt(g_max h) = 5 x 2.5 x 2 sqrt(g_max h) keeps Mach below 0.2 with
    a margin of 2.5/2.1. g_max: Scene.gravity_bound; h the filling or the
    block height."""
    sp = scene.sph
    if sp.sound_speed > 0.0:
        return sp.sound_speed, "sph.sound_speed"
    h = sp.block[1] if sp.block else scene.fluid.depth
    c0 = 10.0 * math.sqrt(scene.gravity_bound() * h)
    if sp.block:
        return VIOLENT_C0_FACTOR * c0, "25 sqrt(g_max h): the liquid starts as a block (a dam break)"
    exit_ = find_exit() if find_exit is not None else modal_exit(scene)
    if exit_ is not None:
        return VIOLENT_C0_FACTOR * c0, (f"25 sqrt(g_max h): the modal system of the scene leaves its range "
                                        f"at t = {exit_[0]:.4g} s ({exit_[1]})")
    return c0, "10 sqrt(g_max h): the modal system of the scene stays in its range"


def sph_config(scene: Scene, find_exit=None):
    """sph_core.SPHConfig of the scene, c0 from sph_sound_speed(scene, find_exit)."""
    from sph_core import SPHConfig

    sp, blk = scene.sph, scene.sph.block
    return SPHConfig(length=scene.tank.length, height=scene.tank.height, depth=scene.fluid.depth,
                     breadth=scene.tank.breadth, density=scene.fluid.density, nu_sph=sp.viscosity,
                     resolution=sp.resolution, eps_over_dx=sp.eps_over_dx, cfl=sp.cfl,
                     c0=sph_sound_speed(scene, find_exit)[0], g_max=scene.gravity_bound(), axis=scene.motion.axis,
                     with_roll=scene.rolls,
                     block_width=blk[0] if blk else 0.0, block_height=blk[1] if blk else 0.0,
                     settle=sp.settle, walls=sp.walls, shifting=sp.shifting)


def modal_config(scene: Scene):
    """modal_core.ModalConfig of the scene."""
    from modal_core import ModalConfig

    return ModalConfig(length=scene.tank.length, breadth=scene.tank.breadth, depth=scene.fluid.depth,
                       viscosity=scene.fluid.viscosity, density=scene.fluid.density,
                       modes=scene.modal.modes, dt=scene.modal.dt, axis=scene.motion.axis,
                       steepness_limit=scene.modal.steepness_limit, sums=scene.modal.sums)
