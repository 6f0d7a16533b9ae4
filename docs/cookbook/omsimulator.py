"""OMSimulator from the command line: the FMI 3.0 FMU alone, and a system from its SSP. Pass the tolerance: the
SSP import ignores the SSD's relativeTolerance and OMSimulator's default is 1e-4. The program is found as
$OMSIMULATOR or on PATH. Returns the result's header and rows, and the error lines of the log."""

import csv
import os
import shutil
import subprocess
import tempfile

from _paths import CAR_TRAILER_SSP, CASTER_FMU3, TROLLEY_SSP

TOLERANCE = "--tolerance=1e-9"


def program():
    return os.environ.get("OMSIMULATOR") or shutil.which("OMSimulator")


def run(archive, stop, mode=("--mode=cs",), step=1e-3):
    with tempfile.TemporaryDirectory() as tmp:
        result = os.path.join(tmp, "result.csv")
        args = [program(), *mode, f"--stopTime={stop}", TOLERANCE, f"--stepSize={step}", f"--resultFile={result}",
                archive]
        log = subprocess.run(args, capture_output=True, text=True, cwd=tmp)
        with open(result) as f:
            rows = list(csv.reader(f))
    errors = [line for line in (log.stdout + log.stderr).splitlines() if line.lower().startswith("error")]
    return log.returncode, rows[0], [[float(x) for x in row] for row in rows[1:]], errors


def main():
    for archive in (CASTER_FMU3, TROLLEY_SSP, CAR_TRAILER_SSP):
        code, header, rows, errors = run(archive, 3.0)
        print(f"{os.path.basename(archive)}: exit {code}, {len(rows)} rows from t = {rows[0][0]} to {rows[-1][0]}, "
              f"{len(errors)} error lines")


if __name__ == "__main__":
    main()
