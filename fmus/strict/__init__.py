"""The calling rules of FMI enforced in C in front of pythonfmu's library
(docs/fmus.md, "What a host may call"). pythonfmu answers a Python exception
with fmi2Fatal and a refused do_step with fmi2Discard, so an FMU written in
Python cannot answer fmi2Error; this layer can.

`strict_library(fmi)` compiles the layer (fmi2_strict.c, strict_common.h) with the system's C
compiler against fmpy's FMI headers; `add_strict_layer(fmu)` puts it into a
built FMU: pythonfmu's binaries/linux64/<id>.so becomes <id>.pythonfmu.so,
the layer takes its name, and resources/slosh_variables.txt lists the
variables the layer checks (from the FMU's model description)."""

import hashlib
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

HERE = Path(__file__).parent
SOURCES = {2: HERE / "fmi2_strict.c", 3: HERE / "fmi3_strict.c"}
PLATFORM = {2: "linux64", 3: "x86_64-linux"}
MACRO_DEFINES = {"STATE_FUNCTIONS": ("GetFMUState", "SetFMUState", "FreeFMUState", "SerializedFMUStateSize",
                                     "SerializeFMUState", "DeserializeFMUState"),
                 "TRANSITIONS": ("ExitInitializationMode", "Terminate", "Reset", "FreeInstance")}
VALUE_TYPES = ("Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64",
               "Boolean", "String", "Binary", "Clock")  # FMI 3.0: one get and one set function each
TYPES = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "String": "String", "Enumeration": "Integer"}


class StrictLayerError(RuntimeError):
    """The strict layer failed to compile."""


def compiler():
    """The C compiler (Python's CC, cc or gcc), or None."""
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    return shutil.which(cc) or shutil.which("cc") or shutil.which("gcc")


def fmi3_functions(header: str) -> list:
    """(return type, name, [(declaration, parameter name)]) of each function typedef of fmi3FunctionTypes.h."""
    text = re.sub(r"/\*.*?\*/", "", header, flags=re.S)
    out = []
    for ret, name, params in re.findall(r"typedef\s+([\w\s*]+?)\s*\b(fmi3\w+)TYPE\s*\(([^;]*?)\)\s*;", text, re.S):
        decls = [" ".join(p.split()) for p in params.split(",")]
        args = [(d, re.search(r"(\w+)\s*(\[\])?$", d).group(1)) for d in decls if d != "void"]
        out.append((" ".join(ret.split()), name, args))
    return out


def fmi3_passthrough(header: str, defined: str) -> tuple:
    """(fmi3_table.h, fmi3_forward.h) for fmi3_strict.c: the table of pythonfmu3's
    functions with load_real(), and a forwarder for each function that `defined`
    (the C source) does not define; a get or set checks its value references
    first (refs_allowed)."""
    funcs = fmi3_functions(header)
    for macro, names in MACRO_DEFINES.items():  # functions that strict_common.h's macros define
        if f"{macro}(" in defined:
            defined += "".join(f" fmi3{n}(" for n in names)
    fields = "\n".join(f"    {n}TYPE *{n[4:]};" for _, n, _ in funcs)
    loads = "\n".join(f'    R.{n[4:]} = ({n}TYPE *)dlsym(lib, "{n}");' for _, n, _ in funcs)
    table = (f"static struct {{\n{fields}\n}} R;\n\nstatic int load_real(void) {{\n"
             f"    if (R.InstantiateCoSimulation) return 1;\n    void *lib = load_pythonfmu((void *)&load_real);\n"
             f"    if (!lib) return 0;\n{loads}\n    return R.InstantiateCoSimulation != NULL;\n}}\n")
    forward = []
    for ret, name, args in funcs:
        if re.search(rf"\b{name}\s*\(", defined):
            continue
        decl = ", ".join(d for d, _ in args)
        call = ", ".join("((Instance *)instance)->real" if a == "instance" else a for _, a in args)
        body = f"return R.{name[4:]}({call});"
        access = re.fullmatch(r"fmi3(Get|Set)(\w+)", name)
        if access and access.group(2) in VALUE_TYPES:
            set_ = int(access.group(1) == "Set")
            body = (f"if (!refs_allowed(instance, \"{name}\", \"{access.group(2)}\", valueReferences, "
                    f"nValueReferences, {set_})) return fmi3Error;\n    " + body)
        forward.append(f"{ret} {name}({decl}) {{\n    {body}\n}}\n")
    return table, "\n".join(forward)


def strict_library(fmi: int, out_dir):
    """The compiled layer for FMI `fmi` in out_dir (reused while its source is
    unchanged); None, with one line on stderr, where there is no C compiler."""
    import fmpy

    if compiler() is None:
        print("slosh: no C compiler (cc or gcc): the FMUs are built without the layer that enforces FMI's "
              "calling rules (docs/fmus.md, 'What a host may call'); on Debian: apt install gcc",
              file=sys.stderr, flush=True)
        return None
    src = SOURCES[fmi]
    include = Path(fmpy.__file__).parent / "c-code"
    digest = hashlib.sha256(src.read_bytes() + (HERE / "strict_common.h").read_bytes()
                            + (HERE / "fmi_rules.h").read_bytes()).hexdigest()[:12]
    lib = Path(out_dir) / f"slosh_fmi{fmi}_strict_{digest}.so"
    if not lib.exists():
        with tempfile.TemporaryDirectory(dir=out_dir) as tmp:
            part = Path(tmp) / lib.name
            if fmi == 3:
                table, forward = fmi3_passthrough((include / "fmi3FunctionTypes.h").read_text(), src.read_text())
                (Path(tmp) / "fmi3_table.h").write_text(table)
                (Path(tmp) / "fmi3_forward.h").write_text(forward)
            r = subprocess.run([compiler(), "-O2", "-shared", "-fPIC", f"-I{include}", f"-I{HERE}", f"-I{tmp}",
                                "-o", str(part), str(src), "-ldl", "-lm"], capture_output=True, text=True)
            if r.returncode != 0:
                raise StrictLayerError(f"compiling {src.name} failed:\n{r.stderr[-2000:]}")
            part.replace(lib)
    return lib


def variable_table(model_description: str) -> str:
    """One line a variable: value reference, type (that of its get and set functions), causality,
    variability, name (the standard's defaults where the description has none)."""
    root = ET.fromstring(model_description)
    lines = []
    for v in root.find("ModelVariables"):
        if v.tag == "ScalarVariable":  # FMI 2.0: the type is a child element
            kind = TYPES[next(t for t in v if t.tag in TYPES).tag]
        else:                          # FMI 3.0: the element is the type
            kind = v.tag
        lines.append(f"{v.get('valueReference')} {kind} {v.get('causality', 'local')} "
                     f"{v.get('variability', 'continuous')} {v.get('name')}")
    return "\n".join(lines) + "\n"


def add_strict_layer(fmu: Path, fmi: int, lib: Path) -> None:
    """Put the layer `lib` in front of pythonfmu's library of `fmu` (rewritten in place)."""
    tmp = fmu.with_suffix(".strict")
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as dst:
        md = src.read("modelDescription.xml").decode()
        ident = ET.fromstring(md).find("CoSimulation").get("modelIdentifier")
        own = f"binaries/{PLATFORM[fmi]}/{ident}.so"
        for item in src.infolist():
            data = src.read(item.filename)
            name = item.filename
            if name == own:
                name = f"binaries/{PLATFORM[fmi]}/{ident}.pythonfmu.so"
            dst.writestr(name, data)
        dst.writestr(own, lib.read_bytes())
        dst.writestr("resources/slosh_variables.txt", variable_table(md))
    tmp.replace(fmu)


STATE_MAGIC, STATE_HEADER = b"sloshst1", 20  # fmi2_strict.c: magic, the time (double), the phase (int)


def model_state(data: bytes) -> bytes:
    """The model's own bytes (fmus.archive) inside an FMU state serialized through the layer."""
    return data[STATE_HEADER:] if data[:len(STATE_MAGIC)] == STATE_MAGIC else data
