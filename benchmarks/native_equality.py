"""How far the native FMUs' chain is from the pythonfmu chain (issue 44):
for each scene, coupling and FMI version, the largest difference of any
recorded signal over its largest value (cosim.compare.largest_difference),
the table of docs/fmus.md "Native FMUs". tests/test_native.py asserts the
same comparisons stay within 1e-10.

    python benchmarks/native_equality.py  -> benchmarks/results/native_equality.json"""

import tempfile

from common import write_results

from cosim.compare import largest_difference
from cosim.master import cosimulate
from fmus.build import build_fmus
from scene import load_scene

CHAINS = [("lr1", ["run.solvers=['modal']", "run.t_end=20"]),
          ("lr2", ["run.solvers=['modal']", "run.t_end=10"]),
          ("general2d", ["run.solvers=['modal']", "run.t_end=10"]),
          ("antiroll", ["run.t_end=30"]),
          ("antiroll_sea", ["run.t_end=30"]),
          ("lr1 sensors", ["run.solvers=['modal']", "run.t_end=20",
                           "sensors.pressure=[{name='wall', x=1.175, y=0.01}, {name='bottom', x=0.6, y=0.0}]"]),
          ("insean", ["run.solvers=['modal']", "run.t_end=10", "run.on_invalid='continue'"])]


def main():
    out = {"what": "max over signals of max|native - python| / max|python|, the same scene run by cosim.master",
           "rows": []}
    names = ("TankMotion", "ModalSloshing", "ShipRoll")
    with tempfile.TemporaryDirectory() as tmp:
        for fmi in (2, 3):
            python = build_fmus(f"{tmp}/p{fmi}", names, fmi)
            native = build_fmus(f"{tmp}/n{fmi}", names, fmi, kind="native")
            for scene_name, sets in CHAINS:
                for coupling in ("gauss-seidel", "jacobi"):
                    scene = load_scene(scene_name.split()[0], sets + [f"run.coupling='{coupling}'"])
                    diff = largest_difference(cosimulate(scene, python), cosimulate(scene, native))
                    worst = max(diff, key=diff.get)
                    row = {"scene": scene_name, "t_end": scene.run.t_end, "coupling": coupling, "fmi": fmi,
                           "signals": len(diff) - 1, "largest": diff[worst], "signal": worst}
                    out["rows"].append(row)
                    print(f"| {scene_name} | {scene.run.t_end:g} s | {coupling} | {fmi}.0 | {row['signals']} | "
                          f"{row['largest']:.1e} ({worst}) |", flush=True)
    write_results("native_equality", out)


if __name__ == "__main__":
    main()
