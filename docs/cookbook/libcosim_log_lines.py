"""libcosim (libcosimpy) prints everything at its default output level (trace), the FMU's events and statistics
included; set the level to see less. Runs the trolley system for 30 s in a child process, whose output is the
library's, and counts the lines at the default level and at WARNING."""

import subprocess
import sys

from _paths import TROLLEY_DIR

CHILD = """
import sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
if sys.argv[2] != "default":
    log_output_level(CosimLogLevel[sys.argv[2]])
execution = CosimExecution.from_osp_config_file(osp_path=sys.argv[1])
assert execution.simulate_until(target_time=30 * 10**9)
"""


def lines(level, system=TROLLEY_DIR):
    run = subprocess.run([sys.executable, "-c", CHILD, system, level], capture_output=True, text=True, check=True)
    return (run.stdout + run.stderr).splitlines()


def main(system=TROLLEY_DIR):
    counts = {}
    for level in ("default", "WARNING"):
        out = lines(level, system)
        counts[level] = out
        fmu = [line for line in out if "FMI status" in line]
        print(f"{level}: {len(out)} lines, {len(fmu)} of them the FMUs'")
    return counts


if __name__ == "__main__":
    main()
