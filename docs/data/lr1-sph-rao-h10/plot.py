"""rao.png of this folder: the SPH points of rao.csv over the modal RAO of the
same scene (both branches, 0.8:1.3:0.01, computed here in ~15 s).
    .venv/bin/python docs/data/lr1-sph-rao-h10/plot.py"""

import csv
import tempfile
from pathlib import Path

from fmus.rao import parse_range, sweep
from scene.parse import load_scene
from slosh.figures import rao

HERE = Path(__file__).resolve().parent

scene = load_scene("lr1", ["output.plots=false"])
with open(HERE / "rao.csv", newline="") as f:
    sph = [{k: (v if k == "direction" else float(v)) for k, v in r.items()} for r in csv.DictReader(f)]
with tempfile.TemporaryDirectory() as tmp:
    modal = sweep(scene, parse_range("0.8:1.3:0.01"), "both", tmp, 300, 5, "modal", scheduler="serial")
rao(HERE / "rao.png", "lr1: response amplitude operator at x/L = 1",
    [("modal, N = 32", modal), ("SPH h/dx = 10", sph)], "eta_100_max", scene.fluid.depth,
    f"lr1 (A = 3.9 mm, h = 0.06 m); modal: at most 300 periods a point, steady over 5; SPH: h/dx = 10, modal start, "
    f"100 periods a point, {len(sph)} of 52 points so far")
