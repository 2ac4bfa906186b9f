"""numba's threading layers for the SPH step, alone and beside a second SPH
process (as the two chains of a Dask sweep, or a user's two jobs, run).

Each case runs `slosh run lr1 --solvers sph --t-end 2 --set sph.resolution=5`
in a subprocess with NUMBA_THREADING_LAYER forced (and OMP_WAIT_POLICY or
GOMP_SPINCOUNT for omp), and records the time to its last line of output (the run's summary)
and the time from there to the process's exit; a process that has not
exited `--exit-limit` seconds after its last line is killed and counted as
hung (numba's TBB layer has deadlocked in tbb::finalize at exit here).
TBB is made importable through LD_LIBRARY_PATH when the `tbb` wheel is in
the venv (pip install tbb), as Debian's libtbb12 makes it for every process.

    .venv/bin/python benchmarks/threading_layers.py [--repeats 2] [--exit-limit 30]
"""

import argparse
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from common import write_results

ROOT = Path(__file__).resolve().parent.parent
COMMAND = ["-m", "slosh.cli", "run", "lr1", "--solvers", "sph", "--t-end", "2", "--set", "sph.resolution=5",
           "--set", "output.plots=false"]
# omp {}: slosh's choice (sph_core/threads.py: GOMP_SPINCOUNT=1000); 300000 is libgomp's own default
CASES = [("omp", {}), ("omp", {"GOMP_SPINCOUNT": "300000"}), ("omp", {"OMP_WAIT_POLICY": "PASSIVE"}),
         ("omp", {"OMP_WAIT_POLICY": "ACTIVE"}), ("workqueue", {}), ("tbb", {})]


def tbb_env() -> dict:
    """LD_LIBRARY_PATH with the venv's lib/ (where the tbb wheel puts libtbb.so.12), if it is there."""
    lib = Path(sys.prefix) / "lib"
    if not (lib / "libtbb.so.12").exists():
        return {}
    return {"LD_LIBRARY_PATH": os.pathsep.join(filter(None, [str(lib), os.environ.get("LD_LIBRARY_PATH")]))}


def time_to_exit(argv, env, exit_limit, marker="comparison:"):
    """Run argv; return (seconds to its line containing `marker` or None if it
    printed none, seconds from
    that line to its exit or None if it was still alive exit_limit seconds
    after it (killed: hung), return code)."""
    t0 = time.perf_counter()
    p = subprocess.Popen(argv, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    last = []

    def read():
        for line in p.stdout:
            if marker in line:
                last.append(time.perf_counter())

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    hung = False
    while p.poll() is None:
        time.sleep(0.02)
        if last and time.perf_counter() - last[0] > exit_limit:
            hung = True
            p.kill()
    p.wait()
    reader.join(timeout=5)
    end = time.perf_counter()
    if not last:
        return None, None if hung else 0.0, p.returncode
    return last[0] - t0, None if hung else end - last[0], p.returncode


def run_once(layer, extra, out_dir, exit_limit):
    """time_to_exit of the SPH run with the layer (and wait policy) forced."""
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    env = {**env, **tbb_env(), "NUMBA_THREADING_LAYER": layer, **extra}
    return time_to_exit([sys.executable, *COMMAND, "--out", str(out_dir)], env, exit_limit)


def measure(layer, extra, beside, exit_limit):
    with tempfile.TemporaryDirectory() as tmp:
        other = None
        if beside:  # a second SPH process on the same cores, started first and kept running
            longer = [*COMMAND[:COMMAND.index("--t-end")], "--t-end", "30", "--set", "sph.resolution=8",
                      "--set", "output.plots=false"]
            other = subprocess.Popen([sys.executable, *longer, "--out", str(Path(tmp) / "other")],
                                     cwd=ROOT, env={**os.environ, "NUMBA_THREADING_LAYER": "omp"},
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(8.0)  # past its compile
        try:
            return run_once(layer, extra, Path(tmp) / "run", exit_limit)
        finally:
            if other is not None:
                other.kill()
                other.wait()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--exit-limit", type=float, default=30.0)
    args = ap.parse_args()
    subprocess.run([sys.executable, *COMMAND, "--out", tempfile.mkdtemp()], cwd=ROOT, capture_output=True)  # cache
    rows = []
    for beside in (False, True):
        for layer, extra in CASES:
            for r in range(args.repeats):
                t_out, t_exit, code = measure(layer, extra, beside, args.exit_limit)
                row = {"layer": layer, **extra, "beside_second_sph": beside, "repeat": r,
                       "to_last_output_s": None if t_out is None else round(t_out, 2),
                       "exit_after_s": None if t_exit is None else round(t_exit, 2),
                       "hung": t_exit is None, "returncode": code}
                rows.append(row)
                print(row, flush=True)
    write_results("threading_layers", {"command": " ".join(["python", *COMMAND]), "tbb": bool(tbb_env()),
                                       "cores": os.cpu_count(), "rows": rows})


if __name__ == "__main__":
    main()
