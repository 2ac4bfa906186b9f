"""Build the FMUs with pythonfmu and complete their model descriptions.

pythonfmu writes ModelStructure/Outputs but no InitialUnknowns; FMI 2.0
requires every output with initial="calculated" (the default for outputs) to
be listed there, so `fmpy validate` fails until we add them. pythonfmu has
no units either: they are added here, with the default experiment. Each
FMU carries the project code it imports and its requirements.txt (fmus.bundle)."""

import sys
import tempfile
import zipfile
from pathlib import Path
from xml.dom import minidom
from xml.etree import ElementTree as ET

from fmus.bundle import prepare
from fmus.strict import add_strict_layer, strict_library
from scene.model import FMI_VERSIONS

HERE = Path(__file__).parent
MODELS = {  # FMU name -> (module of fmus/, model class)
    "TankMotion": ("tank_motion", "TankMotionModel"),
    "ModalSloshing": ("modal_sloshing", "ModalSloshingModel"),
    "SPHSloshing": ("sph_sloshing", "SPHSloshingModel"),
    "ShipRoll": ("ship_roll", "ShipRollModel"),
}



def _add_units_and_experiment(root) -> None:
    """Units on every Real variable that has one (fmus.parameters.unit_of), their
    UnitDefinitions, and the default scene's DefaultExperiment."""
    from fmus.parameters import BASE_UNITS, default_experiment, unit_of

    used = set()
    for v in root.find("ModelVariables").findall("ScalarVariable"):
        real, unit = v.find("Real"), unit_of(v.get("name"))
        if real is not None and unit:
            real.set("unit", unit)
            used.add(unit)
    children = list(root)
    at = [c.tag for c in children].index("CoSimulation") + 1
    if used:
        units = ET.Element("UnitDefinitions")
        for name in sorted(used):
            ET.SubElement(ET.SubElement(units, "Unit", name=name), "BaseUnit",
                          {k: str(e) for k, e in BASE_UNITS[name].items()})
        root.insert(at, units)
    if root.find("DefaultExperiment") is None:
        start, stop, step = default_experiment()
        root.insert([c.tag for c in root].index("ModelVariables"),
                    ET.Element("DefaultExperiment", startTime=repr(start), stopTime=repr(stop), stepSize=repr(step)))


def complete_model_description(xml_text: str) -> str:
    """Add ModelStructure/InitialUnknowns listing every output (1-based
    indices), the units and the default experiment."""
    root = ET.fromstring(xml_text)
    _add_units_and_experiment(root)
    variables = root.find("ModelVariables").findall("ScalarVariable")
    outputs = [str(i + 1) for i, v in enumerate(variables) if v.get("causality") == "output"]
    structure = root.find("ModelStructure")
    for old in structure.findall("InitialUnknowns"):
        structure.remove(old)
    if outputs:
        initial = ET.SubElement(structure, "InitialUnknowns")
        for idx in outputs:
            ET.SubElement(initial, "Unknown", index=idx)
    return minidom.parseString(ET.tostring(root, encoding="unicode")).toprettyxml(indent="  ")


def _rewrite_description(fmu: Path) -> None:
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = "\n".join(l for l in complete_model_description(data.decode()).splitlines() if l.strip())
                data = text.encode("utf-8")
            dst.writestr(item.filename, data)
    tmp.replace(fmu)


def fmu_kind(scene_kind: str, host: str) -> str:
    """The FMU kind a run builds: the scene's run.fmu_kind, or for "auto" the
    host's own: "python" for fmpy (slosh run, the API), "native" for the C++
    hosts (libcosim: slosh osp; ecos: slosh ssp)."""
    if scene_kind != "auto":
        return scene_kind
    return "python" if host == "fmpy" else "native"


def build_fmus(out_dir, names=tuple(MODELS), fmi: int = 2, kind: str = "python", targets=("x86_64-linux",)) -> dict:
    """Build the named FMUs into out_dir for FMI 2.0 (pythonfmu) or 3.0
    (pythonfmu3), each carrying its own code (fmus.bundle); return {name: path}.
    kind "native": the FMUs in C (fmus.native, for the platforms `targets`,
    None: every one zig cc builds here; SPHSloshing's C layer runs the SPH in
    a child Python)."""
    if fmi not in FMI_VERSIONS:
        raise ValueError(f"fmi: = {fmi!r} is not one of {list(FMI_VERSIONS)}")
    if kind not in ("python", "native"):
        raise ValueError(f"kind: = {kind!r} is not one of ['python', 'native']")
    if kind == "native":
        from fmus.native import build_native

        return build_native(out_dir, names, fmi, targets=targets)
    if fmi == 2:
        from pythonfmu.builder import FmuBuilder
    else:
        from pythonfmu3.builder import FmuBuilder

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="slosh_strict_") as tmp:
        strict = strict_library(fmi, tmp)
        return {name: _build_one(name, out, fmi, FmuBuilder, strict) for name in names}


def _build_one(name, out, fmi, FmuBuilder, strict):
    """One FMU (build_fmus), with the strict layer `strict` where it is given."""
    if name not in MODELS:
        raise ValueError(f"unknown FMU {name!r}; available: {', '.join(MODELS)}")
    with tempfile.TemporaryDirectory(prefix="slosh_fmu_") as tmp:
        entry, project_files, package = prepare(*MODELS[name], name, tmp, fmi)
        options = ({"canGetAndSetFMUstate": True, "canSerializeFMUstate": True} if fmi == 2 else
                   {"canGetAndSetFMUState": True, "canSerializeFMUState": True,
                    "canHandleVariableCommunicationStepSize": True})
        try:
            fmu = Path(FmuBuilder.build_FMU(entry, dest=out, project_files=project_files, **options))
        finally:  # the builder imported the FMU class here: forget it, a host loads its own copy
            _forget(tmp, (entry.stem, package))
    if fmi == 2:
        _rewrite_description(fmu)
    if strict is not None:
        add_strict_layer(fmu, fmi, strict)
    return fmu


def _forget(folder, modules) -> None:
    """Drop the builder's imports of a bundle from this process (sys.path and sys.modules)."""
    while folder in sys.path:
        sys.path.remove(folder)
    for key in [k for k in sys.modules if any(k == m or k.startswith(m + ".") for m in modules)]:
        del sys.modules[key]
