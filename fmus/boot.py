"""Start-up of the project code an FMU carries (fmus.bundle): copied into
each FMU as `<bundle>/_boot.py` and run by the bundle's `__init__` before
any of its modules is imported. Standard library only: it must run in an
interpreter that may lack everything else."""

import atexit
import gc
import importlib.util
import os
import shutil
import sys
import tempfile
from pathlib import Path


def check_requirements(requirements: dict, fmu: str) -> None:
    """Raise one ImportError naming every missing third-party package
    (requirements: import name -> pip requirement) and the command that
    installs them, instead of a bare ModuleNotFoundError further in."""
    missing = [req for module, req in requirements.items() if importlib.util.find_spec(module) is None]
    if missing:
        quoted = " ".join(f'"{r}"' for r in missing)
        raise ImportError(f"the {fmu} FMU needs the Python package(s) {', '.join(missing)}, missing in the "
                          f"Python that loads it ({sys.prefix}); install them with: python -m pip install "
                          f"{quoted} (everything it needs: resources/requirements.txt in the FMU, "
                          f"or pythonfmu deploy -f {fmu}.fmu)")


def code_cache() -> Path:
    """Where bundled code is kept between runs: $SLOSH_FMU_CODE_DIR, else the
    user cache folder ($XDG_CACHE_HOME, %LOCALAPPDATA% or ~/.cache) /slosh/fmu-code."""
    if os.environ.get("SLOSH_FMU_CODE_DIR"):
        return Path(os.environ["SLOSH_FMU_CODE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.environ.get("LOCALAPPDATA") or Path.home() / ".cache"
    return Path(base) / "slosh" / "fmu-code"


def settle(package_dir) -> str:
    """The folder to import the bundle's modules from. A host unpacks an FMU
    to a new temporary folder each time, and numba's on-disk cache is keyed
    by the source file's path and time stamp, so the bundle is copied once
    (atomically: a complete copy or none) to code_cache()/<bundle name> and
    loaded from there; the name carries the code's hash, so a copy is never
    stale. Where that folder cannot be written, the unpacked copy is used
    (numba then compiles at every start)."""
    src = Path(package_dir)
    target = code_cache() / src.name
    if target.is_dir():
        return str(target)
    tmp = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = tempfile.mkdtemp(prefix=f".{src.name}.", dir=target.parent)
        shutil.copytree(src, tmp, dirs_exist_ok=True, ignore=shutil.ignore_patterns("__pycache__"))
        os.replace(tmp, target)
        return str(target)
    except OSError:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        return str(target) if target.is_dir() else str(src)  # another process may have won the race


def quiet_exit_when_embedded() -> None:
    """In an interpreter that pythonfmu started inside a C/C++ host (no
    command line: sys.orig_argv is empty), keep the cyclic garbage collector
    off the objects that exist at exit. pythonfmu finalizes Python when the
    host unloads the FMU library, and with scipy loaded that finalization
    crashed the host at exit in most runs (ecos 0.7.2: SIGSEGV in the
    collector during Py_FinalizeEx, after the results were written; a
    pythonfmu FMU that imports scipy crashed 5 of 5 runs, 0 of 6 with this;
    slosh's archives 19 of 22 runs, 0 of 20 with this).
    The memory goes back to the system with the process anyway. A Python
    host (fmpy) keeps its own exit unchanged."""
    if not sys.orig_argv:
        atexit.register(gc.freeze)
