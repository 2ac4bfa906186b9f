"""An interpreter without slosh: the FMUs' own requirements and fmpy, nothing else.

`make_site` links the installed distributions of the given requirements and
of fmpy, with their dependencies (markers evaluated, extras left out), into
one folder; `bare_python` runs a script with this interpreter in isolated
mode (-I -S: no site-packages, no user site, no PYTHON* variables), that
folder as its only third-party path. This stands in for a fresh virtual
environment with only those packages installed (same files, no download)."""

import os
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement

HOST = Path(__file__).with_name("bare_host.py")


def _closure(names, leave_out=()):
    """Distributions needed by `names` (requirement strings or names), transitively."""
    seen, todo = {}, list(names)
    while todo:
        req = Requirement(todo.pop()) if isinstance(todo[-1], str) else todo.pop()
        key = re.sub(r"[-_.]+", "-", req.name).lower()
        if key in seen or key in leave_out:
            continue
        seen[key] = metadata.distribution(req.name)
        for sub in seen[key].requires or ():
            r = Requirement(sub)
            if r.marker is None or r.marker.evaluate({"extra": ""}):
                todo.append(r)
    return seen


def make_site(dest, requirements, leave_out=()) -> Path:
    """Folder of links to the files of `requirements` + fmpy and their
    dependencies; a distribution in leave_out (normalized name) is left out
    with the dependencies only it brings. Returns the folder."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    for dist in _closure(list(requirements) + ["fmpy"], set(leave_out)).values():
        tops = {Path(f).parts[0] for f in dist.files or () if not str(f).startswith("..")}
        for top in tops - {"__pycache__"}:
            src = Path(dist.locate_file(top))
            if src.exists() and not (dest / top).exists():
                (dest / top).symlink_to(src)
    return dest


def bare_python(site, *args, timeout=600, env=None) -> subprocess.CompletedProcess:
    """Run bare_host.py in the isolated interpreter (site: make_site's folder)."""
    return subprocess.run([sys.executable, "-I", "-S", str(HOST), str(site), *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env={**os.environ, **(env or {})})
