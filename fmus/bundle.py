"""The project's own Python code carried inside an FMU, so that an FMU runs
in any interpreter that has its third-party packages (numpy, numba, scipy),
without slosh installed.

For one FMU model (fmus/tank_motion.py, modal_sloshing.py, sph_sloshing.py)
and FMI version (fmus/fmi2_api.py or fmi3_api.py) `prepare` writes the FMU
script that pythonfmu (pythonfmu3) builds, a class line and
fmus.adapter.fmu_class; it collects the project modules the model and the
API import, transitively (imports inside functions included), with the data
files of their packages, and writes them as one private package
`_slosh_<hash>` (the hash of that code), every project import rewritten to
go through it (`from motion.ramp import ramp` -> `from _slosh_<hash>.motion.ramp
import ramp`). Two FMUs, or an FMU and an installed slosh, therefore never
share a module in one process: each runs exactly the code it was built with.
The bundle's __init__ runs fmus.boot: a clear error for a missing package,
and a stable, private folder for numba's cache, checked at every start
against the bundle's manifest of file hashes (`_manifest.json`). The third-party packages are listed
with the version ranges slosh itself requires in resources/requirements.txt
(the file `pythonfmu deploy` installs from)."""

import ast
import hashlib
import json
import re
import sys
from importlib import metadata
from pathlib import Path

from fmus.boot import MANIFEST, file_hashes

ROOT = Path(__file__).resolve().parent.parent
PROJECT = ("motion", "modal_core", "sph_core", "scene", "fmus")  # packages an FMU may carry
HOST_ONLY = ("slosh", "cosim", "studies")  # the API and CLI, the hosts, the studies: never inside an FMU
PROVIDED = ("pythonfmu", "pythonfmu3")  # each builder puts its own package into the FMU
BOOT = Path(__file__).with_name("boot.py")

INIT = '''"""slosh code carried by the {fmu} FMU (built by fmus.bundle; hash {digest}).
Checks the third-party packages, then loads the modules from a stable copy
of this folder (fmus.boot.settle)."""

from ._boot import check_requirements, quiet_exit_when_embedded, settle

REQUIREMENTS = {requirements!r}  # import name -> pip requirement

check_requirements(REQUIREMENTS, {fmu!r})
quiet_exit_when_embedded()
__path__[:] = [settle(__path__[0])]
'''

ENTRY = '''"""The {fmu} FMU, FMI {fmi}.0 ({builder}): {model} of fmus/{module}.py as
an FMU class (fmus.adapter.fmu_class). Written by fmus.bundle; the code is
in {package}/."""

import {package}  # the bundled code: checks the packages it needs (fmus.boot)
from {builder} import Fmi{fmi}Slave
from {package}.fmus import fmi{fmi}_api
from {package}.fmus.adapter import fmu_class
from {package}.fmus.{module} import {model}


@fmu_class({model}, fmi{fmi}_api)
class {fmu}(Fmi{fmi}Slave):
    pass
{extra}'''
BUILDERS = {2: "pythonfmu", 3: "pythonfmu3"}
# pythonfmu 0.7 runs the FMU script again in its module's namespace at every
# instantiation and then releases a reference to that namespace that it does
# not own (PySlaveInstance.cpp, findClass: Py_DECREF of PyModule_GetDict's
# borrowed result). A script that defines no function loses its namespace at
# the first instantiation (the next one fails: "module has no attribute");
# this line, run at each of those executions, takes the reference back.
KEEP_NAMESPACE = '''
_NAMESPACE_REFS = globals().setdefault("_NAMESPACE_REFS", [])
_NAMESPACE_REFS.append(globals())  # see fmus.bundle.KEEP_NAMESPACE
'''


class BundleError(RuntimeError):
    """The code of an FMU cannot be bundled (an import it may not carry)."""


def _where(path: Path, node) -> str:
    return f"{path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}:{node.lineno}"


def _imports(path: Path):
    """(node, top-level name, module name) of every absolute import in a file."""
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 0:
            yield node, node.module.split(".")[0], node.module
        elif isinstance(node, ast.ImportFrom):
            raise BundleError(f"{_where(path, node)}: relative imports are not bundled")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                yield node, alias.name.split(".")[0], alias.name


def _module_file(module: str):
    """The file of a project module (package __init__ or module), or None."""
    base = ROOT.joinpath(*module.split("."))
    for path in (base / "__init__.py", base.with_suffix(".py")):
        if path.is_file():
            return path
    return None


def closure(*roots: Path):
    """(the root files and the project files they import, transitively;
    third-party top-level names)."""
    files, third_party, todo = {Path(r) for r in roots}, set(), [Path(r) for r in roots]
    while todo:
        path = todo.pop()
        for node, top, module in _imports(path):
            if top in HOST_ONLY:
                raise BundleError(f"{_where(path, node)}: imports {module}, "
                                  f"which an FMU may not carry (the host side: API, CLI, co-simulation, studies)")
            if top not in PROJECT:
                if top not in sys.stdlib_module_names and top not in PROVIDED and top != "__future__":
                    third_party.add(top)
                continue
            if isinstance(node, ast.Import):
                raise BundleError(f"{_where(path, node)}: write 'from {module} import ...' "
                                  f"(plain 'import {module}' binds a name the bundle cannot rewrite)")
            parts = module.split(".")
            wanted = [".".join(parts[:i]) for i in range(1, len(parts) + 1)]
            wanted += [f"{module}.{alias.name}" for alias in node.names]  # `from pkg import submodule`
            for name in wanted:
                found = _module_file(name)
                if found is not None and found not in files:
                    files.add(found)
                    todo.append(found)
    return files, third_party


def requirements(third_party) -> dict:
    """import name -> the requirement slosh declares for it (pyproject dependencies)."""
    declared = {}
    for req in metadata.requires("slosh") or ():
        if "extra ==" not in req:
            declared[re.match(r"[A-Za-z0-9_.-]+", req).group(0).lower()] = req.split(";")[0].strip()
    missing = sorted(set(third_party) - set(declared))
    if missing:
        raise BundleError(f"FMU code imports {', '.join(missing)}, which slosh does not declare as dependencies")
    return {name: declared[name] for name in sorted(third_party)}


def _rewrite(text: str, path: Path, package: str) -> str:
    """Prefix every project import of a source file with the bundle's package."""
    lines = text.splitlines(keepends=True)
    nodes = sorted(((n.lineno, n.col_offset) for n, top, _ in _imports(path) if top in PROJECT), reverse=True)
    for lineno, col in nodes:
        line = lines[lineno - 1]
        m = re.compile(r"from\s+").match(line, col)
        lines[lineno - 1] = line[:m.end()] + package + "." + line[m.end():]
    return "".join(lines)


def _data_files(package_dir: Path):
    """Non-Python files of a package (the built-in scenes), caches excluded."""
    for path in sorted(package_dir.rglob("*")):
        if path.is_file() and path.suffix not in (".py", ".pyc") and "__pycache__" not in path.parts:
            yield path


def prepare(module: str, model: str, fmu: str, out_dir, fmi: int = 2) -> tuple:
    """Write the bundle of one FMU into out_dir: the FMU script
    (`<module>_fmi<fmi>_<hash>.py`: `class <fmu>(Fmi<fmi>Slave)` made of
    fmus/<module>.py's <model>), the package `_slosh_<hash>/` and
    requirements.txt. Returns (FMU script, [package folder, requirements.txt]
    for the builder, package name)."""
    out = Path(out_dir)
    roots = [ROOT / "fmus" / f"{module}.py", ROOT / "fmus" / f"fmi{fmi}_api.py"]
    files, third_party = closure(*roots)
    reqs = requirements(third_party)
    packages = sorted({f.relative_to(ROOT).parts[0] for f in files})
    data = [d for p in packages for d in _data_files(ROOT / p)]
    digest = hashlib.sha256()
    for path in sorted(files | set(data) | {BOOT, Path(__file__)}):
        digest.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes() + b"\0")
    digest.update(repr((reqs, module, model, fmu, fmi)).encode())
    package = f"_slosh_{digest.hexdigest()[:12]}"
    pkg = out / package
    for path in sorted(files):
        dest = pkg / path.relative_to(ROOT)
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_text(_rewrite(path.read_text(), path, package))
    for path in data:
        dest = pkg / path.relative_to(ROOT)
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_bytes(path.read_bytes())
    (pkg / "_boot.py").write_text(BOOT.read_text())
    (pkg / "__init__.py").write_text(INIT.format(fmu=fmu, digest=package, requirements=reqs))
    (pkg / MANIFEST).write_text(json.dumps(file_hashes(pkg), indent=0, sort_keys=True))
    req_file = out / "requirements.txt"
    req_file.write_text("".join(f"{r}\n" for r in reqs.values()))
    entry = out / f"{module}_fmi{fmi}_{package.removeprefix('_slosh_')}.py"
    entry.write_text(ENTRY.format(fmu=fmu, fmi=fmi, builder=BUILDERS[fmi], model=model, module=module,
                                  package=package, extra=KEEP_NAMESPACE if fmi == 2 else ""))
    return entry, [pkg, req_file], package
