"""The FMUs' variables as a markdown table, read from their model
descriptions as a host reads them (fmpy), so that docs/fmu-variables.md
cannot drift from what the FMUs declare (tests/test_fmus.py compares the
two; tests/test_native.py that the native FMUs declare the same).

    python -m cosim.variables [DIR_OF_BUILT_FMUS] > docs/fmu-variables.md"""

import sys
import tempfile

HEADER = """# FMU variables

Every variable of the FMI 2.0 FMUs as their model descriptions declare it:
type (the FMI get/set functions to use: a Boolean is read with fmi2GetBoolean,
not fmi2GetReal), causality, variability, unit and start value. FMI 3.0 FMUs
have the same variables (Real as Float64, Integer as Int32), the independent
variable `time` and the array output `eta_profile` on each solver. The
native FMUs (`--kind native`: TankMotion, ModalSloshing, ShipRoll in C) have
exactly these variables, value references included, in both versions: a
host swaps one kind for the other without changing a connection. Written
by `python -m cosim.variables > docs/fmu-variables.md`; `tests/test_fmus.py`
checks that it matches the FMUs, `tests/test_native.py` that the native ones
declare the same.
"""


def table(fmus: dict) -> str:
    """Markdown of every variable of each FMU {name: path}, in value-reference order."""
    from fmpy import read_model_description

    out = [HEADER]
    for name, path in fmus.items():
        md = read_model_description(str(path))
        out += [f"\n## {name}\n", "| name | type | causality | variability | unit | start | description |",
                "| --- | --- | --- | --- | --- | --- | --- |"]
        for v in sorted(md.modelVariables, key=lambda v: v.valueReference):
            start = "" if v.start is None else v.start
            out.append(f"| `{v.name}` | {v.type} | {v.causality} | {v.variability} | {v.unit or ''} | {start} | "
                       f"{(v.description or '').replace('|', '/')} |")
    return "\n".join(out) + "\n"


def main(argv=None) -> None:
    from pathlib import Path

    from fmus.build import MODELS, build_fmus

    args = sys.argv[1:] if argv is None else argv
    if args:
        fmus = {n: Path(args[0]) / f"{n}.fmu" for n in MODELS}
        sys.stdout.write(table(fmus))
        return
    with tempfile.TemporaryDirectory() as tmp:
        sys.stdout.write(table(build_fmus(tmp)))


if __name__ == "__main__":
    main()
