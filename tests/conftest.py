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
