"""Every declared Real (FMI 3.0: Float64) variable of every archive, read through FMPy in every state where the
standard allows the read, is finite: in Initialization Mode, after it, after a second of steps and after
fmi2Terminate, for Co-Simulation and Model Exchange, FMI 2.0 and FMI 3.0. An importer such as OMSimulator drops
every result row in which one value is NaN, and most masters pass a NaN on to the FMUs they feed.

Model Exchange is driven by forward Euler on the FMU's own derivatives (no event handling: the values are the
point here, not the trajectory).
"""

import math
import shutil
from ctypes import c_double

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave

from packaged import ARCHIVES

STEP = 1e-3
STEPS = 1000


def _reals(md):
    return [v for v in md.modelVariables if v.type in ("Real", "Float64")]


def _open(archive, interface):
    md = read_model_description(archive)
    offered = md.coSimulation if interface == "CoSimulation" else md.modelExchange
    if offered is None:
        pytest.skip(f"{archive} offers no {interface}")
    unzipped = extract(archive)
    common = dict(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=offered.modelIdentifier, instanceName="finite")
    if md.fmiVersion == "2.0":
        cls = FMU2Slave if interface == "CoSimulation" else FMU2Model
        fmu = cls(**common)
    else:
        cls = FMU3Slave if interface == "CoSimulation" else FMU3Model
        fmu = cls(**common)
    return md, fmu, unzipped


def _read(md, fmu, where):
    reals = _reals(md)
    vrs = [v.valueReference for v in reals]
    values = fmu.getReal(vrs) if md.fmiVersion == "2.0" else fmu.getFloat64(vrs)
    bad = [f"{v.name} = {x}" for v, x in zip(reals, values) if not math.isfinite(x)]
    assert not bad, f"{where}: {', '.join(bad)}"
    return len(values)


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("archive", ARCHIVES)
def test_every_declared_real_is_finite_in_every_readable_state(archive, interface):
    md, fmu, unzipped = _open(archive, interface)
    two = md.fmiVersion == "2.0"
    read = 0
    try:
        if two:
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
        elif interface == "CoSimulation":
            fmu.instantiate(eventModeUsed=False, earlyReturnAllowed=False)
        else:
            fmu.instantiate()
        fmu.enterInitializationMode() if two else fmu.enterInitializationMode(startTime=0.0)
        read += _read(md, fmu, "Initialization Mode")
        fmu.exitInitializationMode()
        read += _read(md, fmu, "after ExitInitializationMode")
        t = 0.0
        if interface == "CoSimulation":
            for _ in range(STEPS):
                fmu.doStep(t, STEP)
                t += STEP
        else:
            if two:
                fmu.newDiscreteStates()
                fmu.enterContinuousTimeMode()
            else:
                fmu.updateDiscreteStates()
                fmu.enterContinuousTimeMode()
            read += _read(md, fmu, "Continuous-Time Mode")
            n = md.numberOfContinuousStates if two else len(md.derivatives)
            if n:
                x, dx = (c_double * n)(), (c_double * n)()
                for _ in range(STEPS):
                    fmu.getContinuousStates(x, n)
                    (fmu.getDerivatives if two else fmu.getContinuousStateDerivatives)(dx, n)
                    for i in range(n):
                        x[i] += STEP * dx[i]
                    t += STEP
                    fmu.setTime(t)
                    fmu.setContinuousStates(x, n)
        read += _read(md, fmu, f"t = {t:.3f} s")
        fmu.terminate()
        read += _read(md, fmu, "Terminated")
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    assert read >= 4 * len(_reals(md))
