"""Native FMUs: TankMotion, ModalSloshing and ShipRoll in C (C99), FMI 2.0
and 3.0 co-simulation, with no Python at run time, and SPHSloshing, whose C
layer runs the SPH in a child Python process beside the host (sph_proxy.c,
child.c, sph_child.py; docs/fmus.md, "Native FMUs").

Each FMU is one model file of hooks (tank_motion.c, modal_sloshing.c,
ship_roll.c, sph_proxy.c; model.h) over one shared FMI layer (native_layer.c
with fmi2_native.c or fmi3_native.c, the calling rules of
fmus/strict/fmi_rules.h).
Its variables are those of the Python FMU of the same name: `build_native`
builds the Python FMU's model description first and generates the C table
from it (generate.py), so that a host swaps one kind for the other without
changing a connection. The FMU carries its sources (FMI 2.0 `sources/` in
the model description, FMI 3.0 `sources/buildDescription.xml`) and binaries:
x86_64-linux from the system's C compiler, and from `zig cc` (the ziglang
wheel) where it is installed, x86_64-windows, aarch64-linux, x86_64-darwin
and aarch64-darwin."""

import re
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from fmus.native.exports import missing
from fmus.native.generate import model_variables_h, native_description, new_token

HERE = Path(__file__).parent
STRICT = HERE.parent / "strict"
MODELS = {  # FMU name -> its model file and the shared files it needs besides the layer
    "TankMotion": ("tank_motion.c", ("motion.c", "motion.h")),
    "ModalSloshing": ("modal_sloshing.c", ()),
    "ShipRoll": ("ship_roll.c", ("motion.c", "motion.h", "jonswap.c", "jonswap.h")),
    "SPHSloshing": ("sph_proxy.c", ("child.c", "child.h")),
}
# The native FMUs that carry the Python FMU's resources (its script and code) and run them in a child Python
CHILD_SCRIPT = {"SPHSloshing": "sph_child.py"}
LAYER = ("model.h", "native_layer.c", "native_layer.h")
FMI_HEADERS = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
               3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
WARNINGS = ("-std=c99", "-Wall", "-Wextra")
# (zig target, FMI 2.0 platform folder or None, FMI 3.0 platform tuple, library suffix)
TARGETS = {
    "x86_64-linux": (None, "linux64", "x86_64-linux", ".so"),
    "x86_64-windows": ("x86_64-windows-gnu", "win64", "x86_64-windows", ".dll"),
    "aarch64-linux": ("aarch64-linux-gnu", None, "aarch64-linux", ".so"),
    "x86_64-darwin": ("x86_64-macos", "darwin64", "x86_64-darwin", ".dylib"),
    "aarch64-darwin": ("aarch64-macos", None, "aarch64-darwin", ".dylib"),
}


class NativeBuildError(RuntimeError):
    """A native FMU failed to compile (the compiler's message)."""


def compiler():
    """The system's C compiler (fmus.strict's), or None."""
    from fmus.strict import compiler as cc

    return cc()


def zig():
    """The command of `zig cc` from the ziglang wheel, or None where it is not installed."""
    try:
        import ziglang  # noqa: F401
    except ImportError:
        return None
    return [sys.executable, "-m", "ziglang", "cc"]


def source_files(name: str, fmi: int) -> list:
    """The C files of a native FMU that are compiled (the headers beside them are included)."""
    model, shared = MODELS[name]
    return [f"fmi{fmi}_native.c", "native_layer.c", model] + [f for f in shared if f.endswith(".c")]


def fmi3_refused(header: str, defined: str) -> str:
    """fmi3_refused.h: each function of fmi3FunctionTypes.h that fmi3_native.c
    does not define. A get or set of a value type checks its value references
    (no variable has that type, so any is refused, as fmus/strict refuses it);
    every other one is a function of model exchange, scheduled execution,
    clocks or derivatives, and answers fmi3Error with a log line."""
    from fmus.strict import MACRO_DEFINES, VALUE_TYPES, fmi3_functions

    for t in re.findall(r"^GET_SET\((\w+),", defined, re.M):  # the gets and sets fmi3_native.c's macro defines
        defined += f" fmi3Get{t}( fmi3Set{t}("
    for macro, names in MACRO_DEFINES.items():  # native_layer.h's macros NATIVE_STATE_FUNCTIONS, NATIVE_TRANSITIONS
        if f"NATIVE_{macro}(" in defined:
            defined += "".join(f" fmi3{n}(" for n in names if n != "FreeInstance")
    out = ["/* fmi3_refused.h: written by fmus/native from fmi3FunctionTypes.h; do not edit. */", ""]
    for ret, name, args in fmi3_functions(header):
        if re.search(rf"\b{name}\s*\(", defined):
            continue
        decl = ", ".join(d for d, _ in args)
        unused = "".join(f"    (void){a};\n" for _, a in args)
        access = re.fullmatch(r"fmi3(Get|Set)(\w+)", name)
        if access and access.group(2) in VALUE_TYPES:
            body = (f"    if (!refs_allowed(instance, \"{name}\", \"{access.group(2)}\", valueReferences, "
                    f"nValueReferences, {int(access.group(1) == 'Set')})) return fmi3Error;\n    return fmi3OK;")
        else:
            body = (f"    log_error(instance, \"{name}: not provided by this FMU (co-simulation only, no clocks or "
                    f"derivatives)\");\n    return fmi3Error;")
        out.append(f"{ret} {name}({decl}) {{\n{unused}{body}\n}}\n")
    return "\n".join(out)


def write_sources(name: str, fmi: int, model_description: str, token: str, folder: Path) -> None:
    """The FMU's sources/: the model, the layer, the rules, the generated table (and in FMI 3.0 the refused
    functions), the FMI headers."""
    import fmpy

    folder.mkdir(parents=True, exist_ok=True)
    model, shared = MODELS[name]
    for f in (f"fmi{fmi}_native.c", model, *shared, *LAYER):
        shutil.copy(HERE / f, folder / f)
    shutil.copy(STRICT / "fmi_rules.h", folder / "fmi_rules.h")
    include = Path(fmpy.__file__).parent / "c-code"
    for h in FMI_HEADERS[fmi]:
        shutil.copy(include / h, folder / h)
    (folder / "model_variables.h").write_text(model_variables_h(model_description, fmi, token))
    if fmi == 3:
        (folder / "fmi3_refused.h").write_text(
            fmi3_refused((include / "fmi3FunctionTypes.h").read_text(), (HERE / "fmi3_native.c").read_text()))


def compile_library(sources: Path, files: list, out: Path, target=None) -> None:
    """One shared library of the sources: the system's cc (target None) or zig cc for a zig target."""
    cmd = (zig() + ["-target", target] if target else [compiler()])
    flags = [*WARNINGS, "-O2", "-shared", f"-I{sources}", "-o", str(out)]
    if target is None or "windows" not in target:
        flags[:0] = ["-fPIC", "-fvisibility=hidden"]  # only the FMI functions (FMI2_Export, FMI3_Export)
    libs = [] if target and ("windows" in target or "macos" in target) else ["-lm"]
    r = subprocess.run(cmd + flags + [str(sources / f) for f in files] + libs, capture_output=True, text=True)
    if r.returncode != 0 or r.stderr.strip():
        raise NativeBuildError(f"{' '.join(cmd)} for {target or 'this machine'} of {out.name}: "
                               f"{'failed' if r.returncode else 'warned'}:\n{r.stderr[-3000:]}")


def build_description(name: str, fmi: int) -> str:
    """sources/buildDescription.xml of FMI 3.0 (one source file set, C99)."""
    files = "\n".join(f'      <SourceFile name="{f}"/>' for f in source_files(name, fmi))
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
            f'  <BuildConfiguration modelIdentifier="{name}">\n    <SourceFileSet language="C99">\n{files}\n'
            f'    </SourceFileSet>\n  </BuildConfiguration>\n</fmiBuildDescription>\n')


def build_native(out_dir, names=tuple(MODELS), fmi: int = 2, targets=None) -> dict:
    """Build the named native FMUs into out_dir for FMI `fmi`; return {name: path}.
    targets: the platforms of TARGETS to compile (default: this machine's,
    and every other one zig builds where the ziglang wheel is installed)."""
    from fmus.build import build_fmus

    if compiler() is None:
        raise NativeBuildError("no C compiler (cc or gcc) for the native FMUs; on Debian: apt install gcc")
    unknown = [n for n in names if n not in MODELS]
    if unknown:
        raise ValueError(f"no native FMU {unknown[0]!r}; native: {', '.join(MODELS)}")
    if targets is None:
        targets = [t for t in TARGETS if TARGETS[t][0] is None or zig()]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result = {}
    with tempfile.TemporaryDirectory(prefix="slosh_native_") as tmp:
        python = build_fmus(Path(tmp) / "python", names, fmi)
        for name in names:
            with zipfile.ZipFile(python[name]) as z:
                md = z.read("modelDescription.xml").decode()
            result[name] = _build_one(name, fmi, md, targets, Path(tmp) / name, out, python[name])
    return result


def child_resources(name: str, python_fmu: Path) -> dict:
    """The resources of a native FMU whose model runs in a child Python
    (CHILD_SCRIPT): archive name -> bytes. Those of the Python FMU (its
    script, the slosh code, pythonfmu, requirements.txt), the child's driver
    and python.txt, the Python that built it (the child's Python where
    SLOSH_PYTHON is not set and that Python exists)."""
    with zipfile.ZipFile(python_fmu) as z:
        out = {n: z.read(n) for n in z.namelist() if n.startswith("resources/") and not n.endswith("/")}
    out[f"resources/{CHILD_SCRIPT[name]}"] = (HERE / CHILD_SCRIPT[name]).read_bytes()
    out["resources/python.txt"] = (sys.executable + "\n").encode()
    return out


def _build_one(name, fmi, md, targets, work: Path, out: Path, python_fmu: Path) -> Path:
    token = new_token()
    sources = work / "sources"
    write_sources(name, fmi, md, token, sources)
    files = source_files(name, fmi)
    binaries = {}
    for t in targets:
        target, plat2, plat3, suffix = TARGETS[t]
        platform = plat2 if fmi == 2 else plat3
        if platform is None:
            continue  # FMI 2.0 names no folder for this platform
        lib = work / "binaries" / platform / f"{name}{suffix}"
        lib.parent.mkdir(parents=True, exist_ok=True)
        compile_library(sources, files, lib, target)
        absent = missing(lib, fmi)
        if absent:
            raise NativeBuildError(f"{lib.name} for {t} does not export {', '.join(absent)}")
        binaries[f"binaries/{platform}/{name}{suffix}"] = lib
    fmu = out / f"{name}.fmu"
    part = fmu.with_suffix(".part")
    with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", native_description(md, fmi, files, token, name in CHILD_SCRIPT))
        for f in sorted(sources.iterdir()):
            z.write(f, f"sources/{f.name}")
        if fmi == 3:
            z.writestr("sources/buildDescription.xml", build_description(name, fmi))
        for arc, lib in binaries.items():
            z.write(lib, arc)
        if name in CHILD_SCRIPT:
            for arc, data in child_resources(name, python_fmu).items():
                z.writestr(arc, data)
        else:
            z.writestr("resources/README.txt", f"{name}: a native slosh FMU (fmus/native); no resources needed.\n")
    part.replace(fmu)
    return fmu
