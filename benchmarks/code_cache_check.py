"""What the code cache's integrity check costs an FMU at start (fmus.boot.settle):
for each FMU's bundle (unpacked from the built FMU), the wall time of settle()
with an empty cache (copy, then hash: cold) and with the copy in place (hash
and compare with the manifest: warm), medians of --repeats.

    python benchmarks/code_cache_check.py [--repeats 20]  -> benchmarks/results/code_cache_check.json"""

import argparse
import os
import shutil
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from common import write_results  # noqa: E402

from fmus import boot  # noqa: E402
from fmus.build import build_fmus  # noqa: E402


def bundle_of(fmu: Path, into: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(into)
    return next((into / "resources").glob("_slosh_*"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    a = ap.parse_args()
    out = {"what": "fmus.boot.settle wall time [ms]: cold = empty cache (copy + hash), warm = hash check only"}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        fmus = build_fmus(tmp / "fmus")
        for name, fmu in fmus.items():
            src = bundle_of(fmu, tmp / name)
            files = boot.file_hashes(src)
            os.environ["SLOSH_FMU_CODE_DIR"] = str(tmp / f"cache-{name}")
            cold, warm = [], []
            for _ in range(a.repeats):
                shutil.rmtree(tmp / f"cache-{name}", ignore_errors=True)
                t0 = time.perf_counter()
                used = boot.settle(src)
                cold.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                assert boot.settle(src) == used != str(src)
                warm.append(time.perf_counter() - t0)
            out[name] = {"files": len(files), "bytes": sum((src / f).stat().st_size for f in files),
                         "cold_ms": 1e3 * float(np.median(cold)), "warm_ms": 1e3 * float(np.median(warm))}
            print(name, out[name], flush=True)
    write_results("code_cache_check", out)


if __name__ == "__main__":
    main()
