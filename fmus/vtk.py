"""Particle snapshots as legacy VTK polydata (ParaView opens them directly)."""

from pathlib import Path

import numpy as np


def write_particles(path, snap: dict, time: float) -> Path:
    """Write x, y (z = 0) with point data velocity, pressure and free_surface."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = snap["x"].size
    pts = np.column_stack([snap["x"], snap["y"], np.zeros(n)])
    vel = np.column_stack([snap["u"], snap["v"], np.zeros(n)])
    with open(path, "w") as f:
        f.write(f"# vtk DataFile Version 3.0\nslosh SPH particles t = {time:.9g} s\nASCII\nDATASET POLYDATA\n")
        f.write(f"POINTS {n} double\n")
        np.savetxt(f, pts, fmt="%.9g")
        f.write(f"VERTICES {n} {2 * n}\n")
        np.savetxt(f, np.column_stack([np.ones(n, int), np.arange(n)]), fmt="%d")
        f.write(f"POINT_DATA {n}\nVECTORS velocity double\n")
        np.savetxt(f, vel, fmt="%.9g")
        f.write("SCALARS pressure double 1\nLOOKUP_TABLE default\n")
        np.savetxt(f, snap["p"], fmt="%.9g")
        f.write("SCALARS free_surface int 1\nLOOKUP_TABLE default\n")
        np.savetxt(f, snap["free_surface"].astype(int), fmt="%d")
    return path
