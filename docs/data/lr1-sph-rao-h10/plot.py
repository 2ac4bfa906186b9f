"""rao.png of this folder: the SPH points of rao.csv over the modal RAO of the
same scene (both branches, 0.8:1.3:0.01, computed here in ~15 s).
    .venv/bin/python docs/data/lr1-sph-rao-h10/plot.py"""

import csv
import json
import tempfile
from pathlib import Path

from studies.rao import parse_range, sweep
from scene.parse import load_scene
from studies.figures import rao

HERE = Path(__file__).resolve().parent
N_POINTS = 52  # 26 frequencies, both branches (README)

sweep_of = json.loads((HERE / "sweep.json").read_text())  # the scene and settings the points were run with
scene = load_scene("lr1", ["output.plots=false"])
with open(HERE / "rao.csv", newline="") as f:
    sph = [{k: (v if k == "direction" else float(v)) for k, v in r.items()} for r in csv.DictReader(f)]
with tempfile.TemporaryDirectory() as tmp:
    modal = sweep(scene, parse_range("0.8:1.3:0.01"), "both", tmp, 300, 5, "modal", scheduler="serial")
res, periods = sweep_of["sph.resolution"], sweep_of["--periods"]
rao(HERE / "rao.png", "lr1: response amplitude operator at x/L = 1",
    [(f"modal, N = {scene.modal.modes}", modal), (f"SPH h/dx = {res:g}", sph)], "eta_100_max", scene.fluid.depth,
    f"lr1 (A = {scene.motion.sway.amplitude * 1e3:g} mm, h = {scene.fluid.depth:g} m); modal: at most 300 periods "
    f"a point, steady over 5; SPH: h/dx = {res:g}, {sweep_of['--start']} start, {periods} periods a point, "
    f"{len(sph)} of {N_POINTS} points so far")
