"""The bundled strut-caster system in libcosim (libcosimpy), from the OSP system structure and from the SSP
archive. Imported by test_strut_caster.py; run as a script by `cargo xtask cosim`, it writes what the study
(examples/cosim) reads:

    python tests/python/strut_caster.py SYSTEM_DIR SSP OUT_DIR

- OUT_DIR/libcosim_accuracy.csv: y and psi at 3 s for communication steps from 8 ms to 0.5 ms (SSP, with the
  step given to libcosim), and the OSP run at its own 1 ms;
- OUT_DIR/libcosim_trajectory.csv: y(t) and psi(t) at every 1 ms step to 10 s, from the OSP file;
- OUT_DIR/libcosim_cost.csv: the wall time of 10 s at 1 ms, the system and the caster FMU alone (best of 5).
"""

import csv
import pathlib
import sys
import time

from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

NANOS = 1_000_000_000
STEPS = [8e-3, 4e-3, 2e-3, 1e-3, 5e-4]
T_ACCURACY = 3.0


class Run:
    """One libcosim execution of the system, with a last-value observer and the two recorded variables."""

    def __init__(self, execution):
        log_output_level(CosimLogLevel.WARNING)
        self.execution = execution
        self.observer = CosimObserver.create_last_value()
        execution.add_observer(self.observer)
        self.caster = execution.slave_index_from_instance_name("caster")
        self.strut = execution.slave_index_from_instance_name("strut")
        self.vr_psi = vr_of("caster", "psi")
        self.vr_y = vr_of("strut", "y")

    def values(self):
        y = self.observer.last_real_values(slave_index=self.strut, variable_references=[self.vr_y])[0]
        psi = self.observer.last_real_values(slave_index=self.caster, variable_references=[self.vr_psi])[0]
        return y, psi

    def until(self, t):
        assert self.execution.simulate_until(target_time=int(round(t * NANOS)))
        return self.values()


_FMUS = {}


def vr_of(instance, name):
    """The value reference of `name` in the FMU of the instance `instance` (caster or strut)."""
    return _FMUS[instance][name]


def load_variables(system_dir):
    system_dir = pathlib.Path(system_dir)
    for instance, fmu in [("caster", "CasterWheel.fmu"), ("strut", "Strut.fmu")]:
        _FMUS[instance] = {v.name: v.valueReference for v in read_model_description(str(system_dir / fmu)).modelVariables}


def from_osp(system_dir):
    load_variables(system_dir)
    return Run(CosimExecution.from_osp_config_file(str(pathlib.Path(system_dir) / "OspSystemStructure.xml")))


def from_ssp(ssp, system_dir, step=None):
    load_variables(system_dir)
    if step is None:
        return Run(CosimExecution.from_ssp_file(str(ssp)))
    return Run(CosimExecution.from_ssp_file(str(ssp), step_size=int(round(step * NANOS))))


def trajectory(run, t_end, h):
    """(t, y, psi) at every step of h to t_end, the start included."""
    rows = [(0.0, *run.values())]
    for k in range(1, int(round(t_end / h)) + 1):
        assert run.execution.step()
        rows.append((k * h, *run.values()))
    return rows


def caster_alone_seconds(fmu, t_end, h):
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(step_size=int(round(h * NANOS)))
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fmu), instance_name="caster"))
    execution.real_initial_value(index, vr_of("caster", "psi"), 0.01)
    start = time.perf_counter()
    assert execution.simulate_until(target_time=int(round(t_end * NANOS)))
    return time.perf_counter() - start


def system_seconds(system_dir, t_end):
    run = from_osp(system_dir)
    start = time.perf_counter()
    run.until(t_end)
    return time.perf_counter() - start


def main(system_dir, ssp, out):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "libcosim_accuracy.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["source", "h", "y", "psi"])
        for h in STEPS:
            w.writerow(["ssp", h, *from_ssp(ssp, system_dir, h).until(T_ACCURACY)])
        w.writerow(["osp", 1e-3, *from_osp(system_dir).until(T_ACCURACY)])
    with open(out / "libcosim_trajectory.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "y", "psi"])
        w.writerows(trajectory(from_osp(system_dir), 10.0, 1e-3))
    with open(out / "libcosim_cost.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["what", "seconds"])
        w.writerow(["system", min(system_seconds(system_dir, 10.0) for _ in range(5))])
        caster = pathlib.Path(system_dir) / "CasterWheel.fmu"
        w.writerow(["caster alone", min(caster_alone_seconds(caster, 10.0, 1e-3) for _ in range(5))])
    print(f"libcosim: wrote {out}/libcosim_{{accuracy,trajectory,cost}}.csv")


if __name__ == "__main__":
    main(*sys.argv[1:4])
