"""The SPH validation figures of this checkout beside a baseline commit, each
tree measured by its own tests and benchmarks in its own processes (a change
to the SPH step reports every validation figure before and after it):

- the MEASURED lines of the validation tests (still water, the standing wave,
  the Martin & Moyce front, lr1 against the modal system, the stability
  matrix and the violent set, the pressure gauges): `pytest -s` in each tree;
- the Lobovsky dam break (sph_validation.lobovsky: impact time, peak,
  plateau at the probe);
- the demo (the default scene through the FMUs, `slosh demo`): the probe
  comparison of its comparison.json.

    python benchmarks/validation_figures.py [--baseline REV] [--only tests,lobovsky,demo]
Writes benchmarks/results/validation_figures_REV.json. Figures only."""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from common import write_results
from sph_speedup import baseline_tree

ROOT = Path(__file__).resolve().parent.parent
BASELINE = "dcd01a3"  # the commit before the cluster-pair work (issue 28)
TESTS = ["tests/test_sph_validation.py", "tests/test_stability.py", "tests/test_sensors.py"]
LOBOVSKY = r"""
import json, sys
sys.path.insert(0, sys.argv[1] + "/benchmarks")
import sph_validation
print(json.dumps(sph_validation.lobovsky()))
"""


def run(tree: Path, args, **kw) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(tree))
    return subprocess.run(args, cwd=tree, env=env, capture_output=True, text=True, **kw)


def measured_blocks(stdout: str) -> list:
    """The MEASURED blocks of a test run's output: each MEASURED line (from the
    word on) with the table rows that follow it."""
    blocks, current = [], None
    for line in stdout.splitlines():
        if "MEASURED" in line:
            current = [line[line.index("MEASURED"):]]
            blocks.append(current)
        elif current is not None and line.startswith("|"):
            current.append(line)
        else:
            current = None
    return ["\n".join(b) for b in blocks]


def measured_lines(tree: Path) -> dict:
    """The MEASURED blocks of the validation tests that the tree has, and pytest's summary line."""
    tests = [t for t in TESTS if (tree / t).exists()]
    out = run(tree, [sys.executable, "-m", "pytest", "-q", "-s", "-p", "no:cacheprovider", *tests])
    return {"measured": measured_blocks(out.stdout), "summary": out.stdout.strip().splitlines()[-1:]}


def lobovsky(tree: Path) -> dict:
    out = run(tree, [sys.executable, "-c", LOBOVSKY, str(tree)], check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def demo(tree: Path, where: Path) -> dict:
    cli = "import sys; from slosh.cli import main; sys.exit(main(sys.argv[1:]))"
    done = run(tree, [sys.executable, "-c", cli, "demo", "--out", str(where)])
    if done.returncode:
        return {"error": done.stderr.strip().splitlines()[-3:]}
    return json.loads((where / "comparison.json").read_text())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=BASELINE)
    ap.add_argument("--only", default="tests,lobovsky,demo")
    a = ap.parse_args(argv)
    parts = a.only.split(",")
    out = {"baseline": a.baseline, "baseline_tree": {}, "this_checkout": {}}
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "tree").mkdir()
        trees = {"baseline_tree": baseline_tree(a.baseline, Path(tmp) / "tree"), "this_checkout": ROOT}
        steps = {"tests": measured_lines, "lobovsky": lobovsky,
                 "demo": lambda tree: demo(tree, Path(tmp) / f"demo-{tree.name}")}
        for part in parts:  # part by part, both trees: a long run that stops keeps what it measured
            for name, tree in trees.items():
                out[name][part] = steps[part](tree)
                print(name, part, json.dumps(out[name][part], indent=1), flush=True)
                write_results(f"validation_figures_{a.baseline}", out)


if __name__ == "__main__":
    main()
