"""A second real importer: the Open Simulation Platform's libcosim (through libcosimpy) runs the default
experiment and gets what fmpy gets."""


import numpy as np
from fmpy import read_model_description, simulate_fmu
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from packaged import CASTER_FMU as FMU
STATES = ["psi", "Omega", "qL"]
NANOS = 1_000_000_000


def test_libcosim_runs_the_default_experiment_like_fmpy():
    vr = {v.name: v.valueReference for v in read_model_description(FMU).modelVariables}
    execution = CosimExecution.from_step_size(step_size=NANOS // 1000)  # 1 ms, in nanoseconds
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=FMU, instance_name="caster"))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)

    fmpy_run = simulate_fmu(FMU, fmi_type="CoSimulation", stop_time=10.0, output_interval=1e-3, output=STATES)
    checkpoints = [1, 2.5, 5, 7.5, 10]
    for t in checkpoints:
        assert execution.simulate_until(target_time=int(round(t * NANOS)))
        got = observer.last_real_values(slave_index=index, variable_references=[vr[n] for n in STATES])
        row = np.argmin(np.abs(fmpy_run["time"] - t))
        want = [fmpy_run[n][row] for n in STATES]
        # libcosim's communication points are whole nanoseconds: the same internal steps, read off the dense
        # output at times a few ulps apart.
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12, err_msg=f"t = {t}")
