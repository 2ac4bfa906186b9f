"""The main job of a scene: build the FMUs it needs, co-simulate, compare the
probe signals, write signals.csv, comparison.json and the plots (or, with no
output folder, keep everything in memory)."""

import json
import tempfile
from contextlib import nullcontext
from dataclasses import replace
from pathlib import Path

from fmus.build import build_fmus, fmu_kind
from cosim.compare import compare_run
from cosim.master import check_solvers_available, cosimulate, instances


def run_scene(scene, out_dir=None, t_end=None, resume=False, should_stop=None) -> dict:
    """{"result": RunResult, "report": compare_run's dict, "files": what was written}.
    out_dir None: the FMUs are built in a temporary folder that is removed,
    and nothing else is written (no signals.csv, checkpoint, plots or snapshots)."""
    check_solvers_available(scene.run.solvers)
    if out_dir is None and scene.sph.snapshot_interval > 0:  # nowhere to write them
        scene = replace(scene, sph=replace(scene.sph, snapshot_interval=0.0))
    names = sorted({fmu for _, fmu, _ in instances(scene)})
    with (nullcontext(None) if out_dir is not None else tempfile.TemporaryDirectory(prefix="slosh_run_")) as tmp:
        out = Path(out_dir) if out_dir is not None else None
        if out is not None:
            out.mkdir(parents=True, exist_ok=True)
        fmus = build_fmus(out / "fmus" if out else Path(tmp), names, fmi=scene.run.fmi,
                          kind=fmu_kind(scene.run.fmu_kind, "fmpy"))
        snapshots = out / "snapshots" if out and scene.sph.snapshot_interval > 0 else ""
        if snapshots and not resume:
            for old in Path(snapshots).glob("sph_*.vtk"):  # a fresh run does not mix with a previous one's
                old.unlink()
        result = cosimulate(scene, fmus, signals_csv=out / "signals.csv" if out else None, t_end=t_end,
                            snapshot_dir=snapshots, resume=resume, should_stop=should_stop)
    if result.output_error:
        raise OSError(result.output_error)
    report = compare_run(scene, result)
    files = {}
    if out is not None:
        (out / "comparison.json").write_text(json.dumps(report, indent=2))
        files = {"signals": out / "signals.csv", "comparison": out / "comparison.json"}
        if scene.plots and len(result.rows) > 1:
            from cosim.plots import plot_run
            files["plots"] = plot_run(scene, result, out, report)
    return {"result": result, "report": report, "files": files}
