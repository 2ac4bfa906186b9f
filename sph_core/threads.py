"""numba's threading layer for the parallel SPH kernels, and its wait
policy, chosen on purpose.

numba's own order is TBB, OpenMP, workqueue: with TBB importable (Debian's
libtbb12, the `tbb` wheel) it takes TBB, whose pool has deadlocked at process
exit here (tbb::finalize spinning until killed). slosh asks for OpenMP
first, then workqueue, TBB last (benchmarks/threading_layers.py measures the
three alone and beside a second SPH process). A user's NUMBA_THREADING_LAYER
or NUMBA_THREADING_LAYER_PRIORITY wins.

OpenMP's idle threads spin before they sleep (libgomp: 300000 turns); an SPH
step launches many short parallel loops, and when a second job shares the
cores the spinning threads of each take the cores the other's need.
Measured (lr1, h/dx = 8, 5 s, 2 cores; alone / two such jobs at once, each):
default 9.5 / 120 s, GOMP_SPINCOUNT=1000 12.5 / 18.5 s, 10000 9.8 / 48 s,
100000 9.4 / 328 s, OMP_WAIT_POLICY=PASSIVE 17.9 / 15.5 s. slosh sets
GOMP_SPINCOUNT=1000 (30% slower alone, no collapse beside another job)
unless the user set GOMP_SPINCOUNT or OMP_WAIT_POLICY. Must run before the
first parallel kernel is launched (libgomp reads it when it loads):
sph_core's __init__ calls it."""

import os

PRIORITY = ("omp", "workqueue", "tbb")
SPINCOUNT = "1000"


def configure() -> None:
    if "GOMP_SPINCOUNT" not in os.environ and "OMP_WAIT_POLICY" not in os.environ:
        os.environ["GOMP_SPINCOUNT"] = SPINCOUNT
    if "NUMBA_THREADING_LAYER" in os.environ or "NUMBA_THREADING_LAYER_PRIORITY" in os.environ:
        return
    import numba

    os.environ["NUMBA_THREADING_LAYER_PRIORITY"] = " ".join(PRIORITY)  # survives numba's config reloads
    numba.config.THREADING_LAYER_PRIORITY = list(PRIORITY)
