"""The FMI 3.0 FMU (`target/fmu/fmi3/CasterWheel.fmu`) in FMPy: it validates, its description states the FMI 2.0
FMU's variables, and its Co-Simulation (with and without Event Mode) and Model Exchange runs match the FMI 2.0
FMU's. With Event Mode and early return, FMPy's master sees a communication point at every event, at the times
the FMI 2.0 FMU logs.

`cargo xtask test` runs this with CASTER_WHEEL_FMU (the bundled FMI 2.0 FMU); the FMI 3.0 one sits in `fmi3/`
beside it.
"""

import json
import re
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from packaged import CASTER_FMU as FMU2, CASTER_FMU3 as FMU3
STATES = ["psi", "Omega", "qL"]
OUTPUTS = STATES + ["F", "M", "alpha", "regime"]
RUN = dict(stop_time=4.0, output_interval=0.01, start_values={"psi": 0.1}, output=OUTPUTS)
EVENT = re.compile(r"t = ([0-9.eE+-]+) s: crossed")


@pytest.fixture(scope="module")
def fmus():
    return FMU2, FMU3


def test_fmpy_validates_the_fmi3_fmu_and_it_states_the_fmi2_fmus_variables(fmus):
    fmu2, fmu3 = fmus
    assert validate_fmu(fmu3) == []
    two, three = read_model_description(fmu2), read_model_description(fmu3, validate_model_structure=True)
    assert three.fmiVersion == "3.0"
    assert three.instantiationToken == two.guid
    by_name = {v.name: v for v in three.modelVariables}
    for v in two.modelVariables:
        w = by_name[v.name]
        assert (w.valueReference, w.causality, w.variability) == (v.valueReference, v.causality, v.variability)
        assert w.type == {"Real": "Float64", "Integer": "Int32"}[v.type]
        # The unit now comes through a declared type.
        assert (w.declaredType.unit if w.declaredType else None) == v.unit, v.name
    assert len(three.eventIndicators) == two.numberOfEventIndicators
    cs = three.coSimulation
    assert cs.hasEventMode and cs.mightReturnEarlyFromDoStep and cs.providesIntermediateUpdate
    assert cs.providesAdjointDerivatives and three.modelExchange.providesAdjointDerivatives


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_fmi3_runs_equal_the_fmi2_runs(fmus, fmi_type):
    fmu2, fmu3 = fmus
    two = simulate_fmu(fmu2, fmi_type=fmi_type, **RUN)
    three = simulate_fmu(fmu3, fmi_type=fmi_type, **RUN)
    assert np.array_equal(two["time"], three["time"])
    for name in OUTPUTS:
        # The same model code behind both: bit for bit.
        assert np.array_equal(two[name], three[name]), name
    assert len(set(two["regime"])) >= 2, "the run crosses the switching surfaces"


def logged_event_times(fmu, **kwargs):
    """The times of the events the FMU logs under logEvents, from a run in a process of its own: FMPy's native
    proxy for FMI 2.0 loggers keeps the last logger given to it in a global, and a later FMI 2.0 run in the same
    process that logs (a Discard) would call it after it is freed."""
    script = f"""
import json, re
from fmpy import simulate_fmu
messages = []
simulate_fmu({str(fmu)!r}, fmi_type="CoSimulation", debug_logging=True,
             logger=lambda *args: messages.append(args[-1].decode()), **{kwargs!r})
print(json.dumps([float(m.group(1)) for m in map(re.compile({EVENT.pattern!r}).search, messages) if m]))
"""
    out = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_with_event_mode_fmpy_gets_a_communication_point_at_every_fmi2_event(fmus):
    fmu2, fmu3 = fmus
    events = logged_event_times(fmu2, **RUN)
    assert len(events) >= 5
    three = simulate_fmu(fmu3, fmi_type="CoSimulation", use_event_mode=True, early_return_allowed=True, **RUN)
    grid = np.arange(0, 401) * 0.01
    off_grid = [t for t in three["time"] if np.min(np.abs(grid - t)) > 1e-9]
    # FMPy records a row before and after each event: the distinct times are the events.
    early = sorted(set(off_grid))
    assert len(early) == len(events)
    assert np.max(np.abs(np.array(early) - events)) < 1e-14
    # Across each event the regime changes between the two rows FMPy records at its time.
    for t in early:
        rows = three["regime"][three["time"] == t]
        assert len(rows) == 2 and rows[0] != rows[-1], (t, rows)
    # The FMU's own log of the same run has the same events.
    assert logged_event_times(fmu3, use_event_mode=True, early_return_allowed=True, **RUN) == events
