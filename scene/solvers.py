"""A Scene's solver configurations. Kept apart from the scene model so that
code which needs only the scene (the TankMotion FMU) does not import the
solvers."""

from scene.model import G, Scene


def modal_warnings(scene: Scene) -> list:
    """Why this tank and filling lie outside the range of the modal system (modal_core)."""
    from modal_core.coefficients import range_warnings

    return range_warnings(scene.tank.length, scene.tank.breadth, scene.fluid.depth, scene.fluid.viscosity, G)


def sph_config(scene: Scene):
    """sph_core.SPHConfig of the scene (c0 from its gravity bound when sph.sound_speed = 0)."""
    from sph_core import SPHConfig

    sp, blk = scene.sph, scene.sph.block
    return SPHConfig(length=scene.tank.length, height=scene.tank.height, depth=scene.fluid.depth,
                     breadth=scene.tank.breadth, density=scene.fluid.density, nu_sph=sp.viscosity,
                     resolution=sp.resolution, eps_over_dx=sp.eps_over_dx, cfl=sp.cfl,
                     c0=sp.sound_speed, g_max=scene.gravity_bound(), axis=scene.motion.axis,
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
