"""Scenes: the TOML file that is the single source of truth of a run, and its
typed, validated model. Imported by the FMUs, the master and the CLI; it
imports motion (for the effective-gravity check) and, in scene.solvers
only, the solvers' configuration classes.

  scene.fields   one TOML table read with types and ranges (SceneError)
  scene.model    the dataclasses (Tank, Fluid, MotionSpec, ..., Scene)
  scene.parse    TOML -> Scene: load_scene, --set overrides, built-in scenes
  scene.solvers  Scene -> modal_core.ModalConfig / sph_core.SPHConfig
"""

from scene.fields import SceneError
from scene.model import (BUILTIN, COUPLINGS, G, ON_INVALID, SHIP_COUPLINGS, SOLVERS, SUMS, WALLS, Dof, Fluid, ModalSpec,
                         MotionSpec, RunSpec, Scene, ShipSpec, SphSpec, Tank, first_natural_frequency, motion_config,
                         read_motion_table)
from scene.parse import (apply_override, fluid_from_dict, load_scene, modal_from_dict, motion_from_dict,
                         read_raw, scene_from_dict, ship_from_dict, sph_from_dict, tank_from_dict)

__all__ = ["BUILTIN", "COUPLINGS", "G", "ON_INVALID", "SHIP_COUPLINGS", "SOLVERS", "SUMS", "WALLS", "Dof", "Fluid", "ModalSpec",
           "MotionSpec", "RunSpec", "Scene", "SceneError", "ShipSpec", "SphSpec", "Tank", "apply_override",
           "first_natural_frequency", "fluid_from_dict", "load_scene", "modal_from_dict", "motion_config",
           "motion_from_dict", "read_motion_table", "read_raw", "scene_from_dict", "ship_from_dict", "sph_from_dict",
           "tank_from_dict"]
