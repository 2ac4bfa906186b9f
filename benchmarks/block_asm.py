"""Whether the SPH pair blocks vectorize: counts of packed and scalar double
arithmetic in the machine code that numba makes of each block kernel on this
machine (uncached copies compiled with the kernels' own options and called
once on lr1 at h/dx = 5), and the inner loop of fluid_rhs. On AVX-512 the
packed operations are on zmm registers (8 doubles), on AVX2 on ymm (4).

    python benchmarks/block_asm.py
Writes benchmarks/results/block_asm.json. Figures only."""

import re

import numba as nb
import numpy as np

from common import write_results
from sph_core import SPHConfig, SPHSolver, blocks, boundary, forces, renormalization, shifting

OPS = ("vsqrt", "vdiv", "vmul", "vadd", "vsub", "vfmadd", "vfnmadd", "vfmsub", "vmax", "vmin")


def compiled(fn):
    opts = dict(blocks.BLOCK, cache=False)  # inspect_asm needs code compiled in this process
    return nb.njit(**opts)(fn.py_func)


def counts(asm: str) -> dict:
    packed = {op: len(re.findall(rf"\b{op}\w*pd\s+%[yz]mm", asm)) for op in OPS}
    scalar = {op: len(re.findall(rf"\b{op}\w*sd\s", asm)) for op in OPS}
    width = "zmm" if re.search(r"pd\s+%zmm", asm) else "ymm"
    return {"packed": packed, "scalar": scalar, "register": width}


def inner_loop(asm: str) -> list:
    """The lines of the basic block that holds the first packed square root (fluid_rhs's pair loop)."""
    lines = asm.splitlines()
    at = next(k for k, ln in enumerate(lines) if re.search(r"vsqrtpd\s+%[yz]mm", ln))
    lo = max(k for k in range(at) if re.match(r"^\.LBB", lines[k]))
    hi = next(k for k in range(at, len(lines)) if re.search(r"^\s+j\w+\s+\.LBB", lines[k]))
    return [ln.strip() for ln in lines[lo:hi + 1] if ln.strip() and not ln.strip().startswith("#")]


def main():
    s = SPHSolver(SPHConfig(length=1.175, height=0.3, depth=0.06, breadth=0.12, resolution=5))
    s.advance(0.0, s.dt, np.zeros(9))
    c, b = s.cfg, s.blocks
    rn, fr, sv, ug = (compiled(f) for f in (renormalization.renormalize, forces.fluid_rhs, shifting.shift_vectors,
                                              boundary.update_ghosts))
    rn(*b.args, s.g0, s.F, s.LAM, s.L11, s.L12, s.L21, s.L22)
    fr(*b.args, s.g0, s.FX, s.FY, c.delta, s.c0, c.alpha, c.density, s.D[4], s.D[2], s.D[3], False, s.LAM)
    sv(*b.args, s.g0, s.w0, s.LAM, s.L11, s.L12, s.L21, s.L22, s.lattice.dx_y, c.cfl, 0.01, s.DRX, s.DRY)
    ug(b.C, b.fluid_before, *b.geometry, s.w0, s.nf, s.mx, s.my, s.flip_x, s.flip_y, s.kappa_mirror, s.F,
       s.FXW, s.FYW, c.density, s.c0)
    out = {}
    for name, f in (("renormalize", rn), ("fluid_rhs", fr), ("shift_vectors", sv), ("update_ghosts", ug)):
        asm = "\n".join(f.inspect_asm().values())
        out[name] = counts(asm)
        if name == "fluid_rhs":
            out[name]["inner_loop"] = inner_loop(asm)
        print(name, out[name]["register"], {k: v for k, v in out[name]["packed"].items() if v}, flush=True)
    print("\n".join(out["fluid_rhs"]["inner_loop"]))
    write_results("block_asm", out)


if __name__ == "__main__":
    main()
