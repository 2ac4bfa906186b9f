"""Issue 14, item 3: the SPH co-simulation picks numba's threading layer on
purpose (sph_core/threads.py: OpenMP, then workqueue, TBB last), exits
promptly after its last output, and stops on one SIGINT, also with TBB
importable and other work on the cores.

TBB is made importable as Debian's libtbb12 would make it: the `tbb` wheel
of the test extras puts libtbb.so.12 in the venv's lib/, and LD_LIBRARY_PATH
points there (numba then finds it; without our choice it takes TBB)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.integration
ROOT = Path(__file__).resolve().parent.parent
RUN = [sys.executable, "-m", "slosh.cli", "run", "lr1", "--solvers", "sph", "--set", "sph.resolution=4",
       "--set", "output.plots=false"]
EXIT_BOUND = 20.0  # [s] after the last output line; a clean exit takes ~0.2 s (benchmarks/threading_layers.py)


def _env():
    lib = Path(sys.prefix) / "lib"
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_THREADING_LAYER")}
    if (lib / "libtbb.so.12").exists():
        env["LD_LIBRARY_PATH"] = os.pathsep.join(filter(None, [str(lib), env.get("LD_LIBRARY_PATH")]))
    return env


@pytest.fixture
def busy_cores():
    """One busy loop per core for the length of the test."""
    loops = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 1)]
    yield
    for p in loops:
        p.kill()
        p.wait()


def test_tbb_is_importable_but_not_chosen():
    code = ("import numba, sph_core\n"
            "@numba.njit(parallel=True)\n"
            "def f(n):\n"
            "    s = 0.0\n"
            "    for i in numba.prange(n):\n"
            "        s += i\n"
            "    return s\n"
            "f(10)\n"
            "print(numba.threading_layer())\n")
    env = _env()
    chosen = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    tbb = subprocess.run([sys.executable, "-c", "import numba.np.ufunc.tbbpool"], env=env, capture_output=True)
    print(f"MEASURED threading layer {chosen.stdout.strip()} (TBB importable: {tbb.returncode == 0})")
    assert chosen.stdout.strip() in ("omp", "workqueue")
    if "LD_LIBRARY_PATH" in env:
        assert tbb.returncode == 0, tbb.stderr


def test_sph_run_exits_after_its_last_output_beside_busy_cores(tmp_path, busy_cores):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from threading_layers import time_to_exit
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    t_out, t_exit, code = time_to_exit([*RUN, "--t-end", "0.5", "--out", str(tmp_path)], _env(), EXIT_BOUND)
    assert t_out is not None, "the run printed its summary"
    print(f"MEASURED exit {t_exit} s after the last output ({t_out:.1f} s to it), with busy cores")
    assert code == 0 and t_exit is not None, f"still running {EXIT_BOUND} s after its last output"


def test_one_sigint_stops_an_sph_run_beside_busy_cores(tmp_path, busy_cores):
    p = subprocess.Popen([*RUN, "--t-end", "60", "--out", str(tmp_path)], cwd=ROOT, env=_env(),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    signals = tmp_path / "signals.csv"
    deadline = time.time() + 240
    while time.time() < deadline and p.poll() is None:
        if signals.exists() and len(signals.read_text().splitlines()) > 5:
            break
        time.sleep(0.1)
    assert p.poll() is None, "the run is under way"
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        pytest.fail("one SIGINT did not stop the run within 60 s")
    print(f"MEASURED stopped {time.perf_counter() - t0:.2f} s after one SIGINT")
    assert p.returncode == 130 and "Traceback" not in err and "interrupted" in out
