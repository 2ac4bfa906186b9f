"""Output folders of the CLI, checked before any computation.

`prepare` refuses, with one line naming the option, a path whose parent is a
file, a folder that cannot be created or written, and a folder that holds an
interrupted run (checkpoint.npz) unless the command resumes it or --force
is given. It returns the files of a previous run that the command will
replace, so that the CLI can say what it overwrites."""

import re
from pathlib import Path


class OutputError(ValueError):
    """An output path that cannot be used (the message names the option)."""


def default(scene_name: str, suffix: str = "") -> Path:
    """out/<scene name><suffix>, the name made safe for a folder."""
    safe = re.sub(r"[^\w.-]+", "_", scene_name).strip("._") or "scene"
    return Path("out") / f"{safe}{suffix}"


def prepare(path, writes=(), option="--out", interrupted=None, resume=False, force=False) -> list:
    """Create and check the folder `path`; return the names in `writes` that
    already exist there (what this command replaces). interrupted: the name
    of the file that marks an interrupted run (refused unless resume or force)."""
    p = Path(path)
    for parent in (p, *p.parents):
        if parent.exists() and not parent.is_dir():
            raise OutputError(f"{option}: {parent} is not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{option}: cannot create the folder {p}: {exc.strerror or exc}") from None
    probe = p / ".slosh-write-test"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise OutputError(f"{option}: cannot write in {p}: {exc.strerror or exc}") from None
    if interrupted and (p / interrupted).exists() and not (resume or force):
        raise OutputError(f"{option}: {p} holds an interrupted run ({interrupted}); continue it with --resume, "
                          f"or start over with --force")
    return [w for w in writes if (p / w).exists()]
