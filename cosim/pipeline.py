"""The main job of a scene: build the FMUs it needs, co-simulate, compare the
probe signals, write signals.csv, comparison.json and the plots."""

import json
from pathlib import Path

from fmus.build import build_fmus
from cosim.compare import compare_run
from cosim.master import check_solvers_available, cosimulate, instances


def run_scene(scene, out_dir, t_end=None, resume=False, should_stop=None) -> dict:
    check_solvers_available(scene.run.solvers)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fmus = build_fmus(out / "fmus", sorted({fmu for _, fmu, _ in instances(scene)}), fmi=scene.run.fmi)
    snapshots = out / "snapshots" if scene.sph.snapshot_interval > 0 else ""
    if snapshots and not resume:
        for old in Path(snapshots).glob("sph_*.vtk"):  # a fresh run does not mix with a previous one's
            old.unlink()
    result = cosimulate(scene, fmus, signals_csv=out / "signals.csv", t_end=t_end, snapshot_dir=snapshots,
                        resume=resume, should_stop=should_stop)
    if result.output_error:
        raise OSError(result.output_error)
    report = compare_run(scene, result)
    (out / "comparison.json").write_text(json.dumps(report, indent=2))
    files = {"signals": out / "signals.csv", "comparison": out / "comparison.json"}
    if scene.plots and len(result.rows) > 1:
        from cosim.plots import plot_run
        files["plots"] = plot_run(scene, result, out)
    return {"result": result, "report": report, "files": files}
