"""slosh: FMI co-simulation components for liquid sloshing in ship tanks.

The Python API (slosh.api, docs/api.md): `scene`, `run`, `rao`,
`build_fmus`, `stability`; bad scene input raises `SceneError`."""

from slosh.api import Run, SceneError, build_fmus, rao, run, scene, stability

__version__ = "0.1.0"
__all__ = ["SceneError", "Run", "scene", "run", "rao", "build_fmus", "stability"]
