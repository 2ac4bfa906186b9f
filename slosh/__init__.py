"""slosh: FMI co-simulation components for liquid sloshing in ship tanks.

The Python API (slosh.api, docs/api.md): `scene`, `run`, `rao`,
`rao_merge`, `design`, `build_fmus`, `osp`, `ssp`, `reproduce`, `stability`; bad
scene input raises `SceneError`."""

from slosh.api import (Run, SceneError, build_fmus, design, osp, rao, rao_merge, reproduce, run, scene, ssp,
                       stability)

__version__ = "0.1.0"
__all__ = ["SceneError", "Run", "scene", "run", "rao", "rao_merge", "design", "build_fmus", "osp", "ssp",
           "reproduce", "stability"]
