"""Build the FMUs with pythonfmu and complete their model descriptions.

pythonfmu writes ModelStructure/Outputs but no InitialUnknowns; FMI 2.0
requires every output with initial="calculated" (the default for outputs) to
be listed there, so `fmpy validate` fails until we add them."""

import shutil
import tempfile
import zipfile
from pathlib import Path
from xml.dom import minidom
from xml.etree import ElementTree as ET

HERE = Path(__file__).parent
SCRIPTS = {
    "TankMotion": "tank_motion_fmu.py",
    "ModalSloshing": "modal_sloshing_fmu.py",
    "SPHSloshing": "sph_sloshing_fmu.py",
}


def complete_model_description(xml_text: str) -> str:
    """Add ModelStructure/InitialUnknowns listing every output (1-based indices)."""
    root = ET.fromstring(xml_text)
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


def build_fmus(out_dir, names=tuple(SCRIPTS)) -> dict:
    """Build the named FMUs into out_dir; return {name: path}."""
    from pythonfmu.builder import FmuBuilder

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name in names:
        if name not in SCRIPTS:
            raise ValueError(f"unknown FMU {name!r}; available: {', '.join(SCRIPTS)}")
        with tempfile.TemporaryDirectory(prefix="slosh_fmu_") as tmp:
            script = Path(tmp) / SCRIPTS[name]
            shutil.copy2(HERE / SCRIPTS[name], script)
            fmu = Path(FmuBuilder.build_FMU(script, dest=out, canGetAndSetFMUstate=True,
                                                 canSerializeFMUstate=True))
        _rewrite_description(fmu)
        paths[name] = fmu
    return paths
