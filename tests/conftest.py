import numpy as np
import pytest

LR1 = dict(length=1.175, breadth=0.12, depth=0.06, viscosity=0.94e-6)  # DESIGN section 7
LR2 = dict(length=1.175, breadth=0.12, depth=0.115, viscosity=0.94e-6)


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    """The FMUs, built once per test session."""
    from fmus.build import build_fmus

    return build_fmus(tmp_path_factory.mktemp("fmus"))


@pytest.fixture(scope="session")
def fmus3(tmp_path_factory):
    """The FMI 3.0 FMUs, built once per test session."""
    from fmus.build import build_fmus

    return build_fmus(tmp_path_factory.mktemp("fmus3"), fmi=3)


@pytest.fixture(scope="session")
def native(tmp_path_factory):
    """The native FMUs (fmus.native) of FMI 2.0 and 3.0, {2: {name: path}, 3: ...},
    with this machine's binaries, built once per test session."""
    from fmus.native import build_native, compiler

    if compiler() is None:
        pytest.skip("no C compiler for the native FMUs")
    return {fmi: build_native(tmp_path_factory.mktemp(f"native{fmi}"), fmi=fmi, targets=["x86_64-linux"])
            for fmi in (2, 3)}


@pytest.fixture(autouse=True)
def _numba_threads_restored():
    """Benchmark pieces set numba's thread count (1 or 2) for their timings;
    without this, every later test in the session ran on what the last one
    left (one thread: the SPH tests after tests/test_benchmarks.py ran on
    one core of two)."""
    import numba

    n = numba.get_num_threads()
    yield
    numba.set_num_threads(n)


WARM_SPH = """
import numpy as np
from sph_core import SPHConfig, SPHSolver
for walls in ("ghosts", "mirror"):
    for shifting in (False, True):
        s = SPHSolver(SPHConfig(length=0.4, height=0.2, depth=0.05, breadth=0.1, resolution=5, walls=walls,
                                shifting=shifting), [0.2], [(0.1, 0.02)])
        s.advance(0.0, s.dt, np.zeros(9))
        s.elevations(), s.sensor_pressures(), s.sensor_peaks(), s.loads(), s.free_surface(), s.pressures(0.1, 0.02)
"""


def pytest_sessionstart(session):
    """Fill numba's cache with sph_core's kernels in a child process before
    any test runs, so that the test process, like every process it starts
    (Dask workers, hosts), runs code loaded from the cache. numba 0.68 makes
    different code of a parallel fastmath kernel when it compiles it than when
    it loads it (the cached library is optimized again, numba issue 8085):
    fluid_rhs's sums then differ in the last bits, and a test that compares a
    serial run in this process with one in a worker bit for bit would compare
    two compilations, not two runs."""
    import subprocess
    import sys

    subprocess.run([sys.executable, "-c", WARM_SPH], check=True)
