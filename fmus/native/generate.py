"""The variable table of a native FMU, generated from the Python FMU's model
description (so that names, value references, types, units and start values
are written once, by the Python models): `model_variables_h` writes the C
header model.h includes, `native_description` the native FMU's model
description (the Python one with its tool, token and sources)."""

import uuid
from xml.etree import ElementTree as ET

from fmus.parameters import KINEMATICS, PROBE_OUTPUTS, SENSOR_OUTPUTS
from scene import G

TYPES = {  # element of the model description -> (VarType of model.h, C declaration)
    "Real": ("T_REAL", "double"), "Float64": ("T_REAL", "double"),
    "Integer": ("T_INT", "int"), "Int32": ("T_INT", "int"),
    "Boolean": ("T_BOOL", "int"), "String": ("T_STRING", "char"),
}
CAUSALITY = {"parameter": "p", "calculatedParameter": "c", "input": "i", "output": "o", "local": "l",
             "independent": "x"}


def variables(model_description: str) -> list:
    """(name, value reference, type element, causality, variability, size, start) of each variable."""
    root = ET.fromstring(model_description)
    out = []
    for v in root.find("ModelVariables"):
        if v.tag == "ScalarVariable":  # FMI 2.0: the type is a child element
            kind = next(t for t in v if t.tag in TYPES)
            start, size = kind.get("start"), 1
            tag = kind.tag
        else:                          # FMI 3.0: the element is the type
            tag, start = v.tag, v.get("start")
            if tag == "String":
                start = v.find("Start").get("value") if v.find("Start") is not None else ""
            dim = v.find("Dimension")
            size = int(dim.get("start")) if dim is not None else 1
        out.append((v.get("name"), int(v.get("valueReference")), tag, v.get("causality", "local"),
                    v.get("variability", "continuous"), size, start))
    return out


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _start(tag, start) -> str:
    if start is None or tag == "String":
        return "0.0"
    if tag == "Boolean":
        return "1.0" if start in ("true", "1") else "0.0"
    return repr(float(start))


def model_variables_h(model_description: str, fmi: int, token: str) -> str:
    """model_variables.h of a native FMU (model.h): MODEL_NAME, the token,
    the struct Values with one field a variable, VARIABLES, and the offsets and
    constants of the Python side that the model files read."""
    name = ET.fromstring(model_description).get("modelName")
    rows = variables(model_description)
    names = {r[0] for r in rows}
    fields, table = [], []
    for vname, vr, tag, causality, variability, size, start in rows:
        vtype, ctype = TYPES[tag]
        dims = "[STRING_SIZE]" if tag == "String" else (f"[{size}]" if size > 1 else "")
        fields.append(f"    {ctype} {vname}{dims};")
        start_string = _c_string(start or "") if tag == "String" else '""'
        table.append(f"    {{{vr}, {_c_string(vname)}, {vtype}, '{CAUSALITY[causality]}', '{variability[0]}', "
                     f"offsetof(Values, {vname}), {size}, {_start(tag, start)}, {start_string}}},")

    def offsets(macro, wanted):
        present = [w for w in wanted if w in names]
        if not present:
            return []
        return [f"#define {macro} {{{', '.join(f'offsetof(Values, {w})' for w in present)}}}"]

    lines = [f"/* model_variables.h of the {name} FMU, FMI {fmi}.0: written by fmus/native/generate.py from the",
             " * model description of the Python FMU (fmus/parameters.py); do not edit. */", "",
             f"#define MODEL_NAME {_c_string(name)}", f"#define INSTANTIATION_TOKEN {_c_string(token)}",
             f"#define FMI_MAJOR {fmi}", f"#define GRAVITY {G!r} /* [m/s^2], scene.G (DESIGN section 1) */", "",
             "typedef struct {", *fields, "} Values;", "", f"#define VARIABLE_COUNT {len(rows)}",
             "#ifdef VARIABLE_TABLE", "const VarInfo VARIABLES[VARIABLE_COUNT] = {", *table, "};", "#else",
             "extern const VarInfo VARIABLES[VARIABLE_COUNT];", "#endif", ""]
    lines += offsets("KINEMATICS_OFFSETS", KINEMATICS)
    if all(p in names for p in PROBE_OUTPUTS):
        lines += [f"#define PROBE_COUNT {len(PROBE_OUTPUTS)}",
                  f"#define PROBE_X_OVER_L {{{', '.join(repr(x) for x in PROBE_OUTPUTS.values())}}}"]
        lines += offsets("PROBE_OFFSETS", PROBE_OUTPUTS)
    sensors = [p for p in SENSOR_OUTPUTS if p in names]
    if sensors:
        lines += [f"#define SENSOR_SLOTS {len(sensors)}"]
        lines += offsets("SENSOR_OFFSETS", sensors)
        lines += offsets("SENSOR_X_OFFSETS", [f"sensor_{k}_x" for k in range(1, len(sensors) + 1)])
        lines += offsets("SENSOR_Y_OFFSETS", [f"sensor_{k}_y" for k in range(1, len(sensors) + 1)])
    profile = next((r for r in rows if r[0] == "eta_profile"), None)
    if profile:
        lines += [f"#define PROFILE_COUNT {profile[5]} /* eta_profile at x/L = k/(PROFILE_COUNT - 1) */"]
    return "\n".join(lines) + "\n"


def new_token() -> str:
    return str(uuid.uuid4())


def native_description(model_description: str, fmi: int, sources: list, token: str, child: bool = False) -> str:
    """The native FMU's model description: the Python FMU's variables and
    structure, its own token and tool, and (FMI 2.0) the list of its C
    sources. needsExecutionTool is true where the model runs in a child
    Python (child), false otherwise."""
    root = ET.fromstring(model_description)
    root.set("guid" if fmi == 2 else "instantiationToken", token)
    root.set("generationTool", "slosh (native C, fmus/native)")
    root.set("description", root.get("description", "") + " (native C)")
    cs = root.find("CoSimulation")
    cs.set("needsExecutionTool", "true" if child else "false")
    if fmi == 2:
        files = ET.SubElement(cs, "SourceFiles")
        for s in sources:
            ET.SubElement(files, "File", name=s)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
