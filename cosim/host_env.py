"""What a host that is not a Python process (a C or C++ co-simulation
platform such as the ecos command line) needs to load slosh's FMUs.

pythonfmu's shared library embeds CPython: libpython must already be loaded
(LD_PRELOAD of this interpreter's libpython3.x.so, which exists only for a
Python built with --enable-shared), PYTHONHOME must point at that Python's
installation, and the FMUs' third-party packages (numpy, numba, scipy) must
be on its path (PYTHONPATH: this environment's site-packages; the FMUs carry
slosh's own code). ecos itself links libtbb.so.12, which the `tbb` wheel
puts in <venv>/lib (LD_LIBRARY_PATH)."""

import os
import shutil
import stat
import sys
import sysconfig
from importlib import metadata
from pathlib import Path


class HostEnvError(RuntimeError):
    """This Python cannot be embedded by a C host, or the host is missing."""


def libpython() -> Path:
    """The shared libpython of this interpreter."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        raise HostEnvError(f"this Python ({sys.base_prefix}) was built without --enable-shared: it has no "
                           f"libpython for a C host to load; use one that has (python.org builds, pyenv with "
                           f"PYTHON_CONFIGURE_OPTS=--enable-shared, Debian's libpython3.{sys.version_info.minor})")
    names = [sysconfig.get_config_var(k) for k in ("INSTSONAME", "LDLIBRARY")]
    for folder in (sysconfig.get_config_var("LIBDIR"), Path(sys.base_prefix) / "lib"):
        for name in filter(None, names):
            if folder and (Path(folder) / name).is_file():
                return Path(folder) / name
    raise HostEnvError(f"no {names[0]} found in {sysconfig.get_config_var('LIBDIR')}")


def ecos_library_path() -> str:
    """LD_LIBRARY_PATH for the ecos command line itself (its libtbb.so.12 from
    the tbb wheel in this environment's lib), which native FMUs need no more
    than: "" where Debian's libtbb12 serves."""
    lib = Path(sys.prefix) / "lib"
    parts = [str(lib)] if (lib / "libtbb.so.12").is_file() else []
    return os.pathsep.join(filter(None, parts + [os.environ.get("LD_LIBRARY_PATH")]))


def host_environment() -> dict:
    """Environment variables (name -> value) under which a C host loads the FMUs."""
    paths = dict.fromkeys(sysconfig.get_paths()[k] for k in ("purelib", "platlib"))
    env = {"LD_PRELOAD": str(libpython()), "PYTHONHOME": sys.base_prefix, "PYTHONPATH": os.pathsep.join(paths)}
    if ecos_library_path():
        env["LD_LIBRARY_PATH"] = ecos_library_path()
    return env


def ecos_binary() -> Path:
    """The ecos command line of the installed ecospy wheel. ecospy 0.7 installs
    it without the executable bit, so an executable copy is kept in the user
    cache folder (fmus.boot.code_cache's parent)."""
    from fmus.boot import code_cache

    try:
        files = metadata.distribution("ecospy").files or ()
    except metadata.PackageNotFoundError:
        raise HostEnvError("the ecos command line comes with ecospy: pip install 'ecospy>=0.7,<0.8'") from None
    found = [Path(f.locate()) for f in files if f.name == "ecos" and Path(f.locate()).is_file()]
    if not found:
        raise HostEnvError("ecospy is installed without its Linux ecos binary")
    src = found[0]
    if os.access(src, os.X_OK):
        return src
    dest = code_cache().parent / "bin" / f"ecos-{metadata.version('ecospy')}"
    if not dest.is_file():
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(src, dest.with_name(dest.name + ".tmp"))
        os.chmod(dest.with_name(dest.name + ".tmp"), os.stat(src).st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
        os.replace(dest.with_name(dest.name + ".tmp"), dest)
    return dest
