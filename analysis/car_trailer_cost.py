"""The cost of a 10 s run of the bundled car and trailer at 1 ms in libcosim and OMSimulator (best of three):

    python analysis/car_trailer_cost.py [OMSIMULATOR]

libcosim runs the OSP file with no observer; OMSimulator (its path as the argument, or $OMSIMULATOR; skipped
without one) runs CarTrailer.ssp as a process writing its result file, and its start-up alone is timed with a run
of one step. The own master's cost and the FMUs' doStep calls alone are `cargo run --release --example car_trailer`'s
car_trailer_cost.json.
"""

import os
import pathlib
import subprocess
import sys
import tempfile
import time

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

ROOT = pathlib.Path(__file__).resolve().parents[1]
SYSTEMS = ROOT / "target" / "systems"


def best(run, n=3):
    times = []
    for _ in range(n):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def libcosim():
    log_output_level(CosimLogLevel.WARNING)

    def run():
        e = CosimExecution.from_osp_config_file(str(SYSTEMS / "car_trailer" / "OspSystemStructure.xml"))
        assert e.simulate_until(target_time=10_000_000_000)

    return best(run)


def omsimulator(program, stop):
    def run():
        with tempfile.TemporaryDirectory() as d:
            args = [program, "--mode=cs", f"--stopTime={stop}", "--tolerance=1e-9", "--stepSize=1e-3",
                    f"--resultFile={d}/r.csv", str(SYSTEMS / "CarTrailer.ssp")]
            subprocess.run(args, capture_output=True, cwd=d, check=True)

    return best(run)


if __name__ == "__main__":
    print(f"libcosim, 10 s at 1 ms: {libcosim():.3f} s")
    program = sys.argv[1] if len(sys.argv) > 1 else os.environ.get("OMSIMULATOR")
    if program:
        print(f"OMSimulator, 10 s at 1 ms with its result file: {omsimulator(program, 10.0):.3f} s "
              f"(its start-up, one step: {omsimulator(program, 0.001):.3f} s)")
