"""The memory tyre (tyre_input = 2, docs/memory.md) through FMPy, a real importer, on both packaged standards.

- FMI 2.0 and FMI 3.0 Co-Simulation run the same model code: bit for bit, and another tyre than the brush's
  semi-stationary one with the same C_alpha and F_slide (the comparison can tell).
- Its patch slides in a growing shimmy, and the Integer start values reach it (patch_cells changes the run at
  second order: 20 against 40 cells differ by about four times 40 against 80).
- Model Exchange refuses it at initialization and says why, in a process of its own (FMPy's FMI 2.0 logger proxy
  outlives a failed run).
"""

import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu

from packaged import CASTER_FMU, CASTER_FMU3

CASE = dict(V=0.15, d_t=0.1, psi=0.05)
SIGNALS = ["psi", "F", "M", "sliding_fraction", "regime", "shimmy_periods"]


def run(archive, **start):
    return simulate_fmu(
        archive,
        stop_time=6.0,
        output_interval=1e-3,
        fmi_type="CoSimulation",
        start_values=dict(CASE, **start),
        output=SIGNALS,
    )


def test_both_standards_run_the_memory_tyre_bit_for_bit_and_it_is_another_tyre():
    two = run(CASTER_FMU, tyre_input=2)
    three = run(CASTER_FMU3, tyre_input=2)
    for name in SIGNALS:
        assert np.array_equal(two[name], three[name]), name
    # The semi-stationary tyre at this damping shimmies until the wheel turns round (a Discard after 5 s): the first
    # two seconds tell the tyres apart.
    brush = run(CASTER_FMU, tyre_input=1)
    first = slice(0, 2001)
    scale = np.abs(two["psi"][first]).max()
    assert np.abs(two["psi"][first] - brush["psi"][first]).max() > 0.1 * scale
    # A growing shimmy in the memory tyre's band: its rear slides, and the monitors count its periods.
    assert two["sliding_fraction"].max() > 1e-3
    assert two["shimmy_periods"][-1] >= 3
    assert set(np.abs(two["regime"])) <= {1, 2}


def test_patch_cells_reaches_the_run_and_it_converges_at_second_order():
    psi = {n: run(CASTER_FMU, tyre_input=2, patch_cells=n)["psi"] for n in (20, 40, 80)}
    coarse = np.abs(psi[20] - psi[40]).max()
    fine = np.abs(psi[40] - psi[80]).max()
    assert coarse > 0 and fine > 0
    assert 2.5 < coarse / fine < 6.0, (coarse, fine)


def test_model_exchange_refuses_the_memory_tyre_and_says_why():
    script = f"""
from fmpy import simulate_fmu
messages = []
try:
    simulate_fmu({CASTER_FMU!r}, fmi_type="ModelExchange", stop_time=1.0, start_values={{"tyre_input": 2}},
                 debug_logging=True, logger=lambda *args: messages.append(args[-1].decode()))
    print("ran")
except Exception:
    print("refused")
print("\\n".join(messages))
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    assert out.splitlines()[0] == "refused", out
    assert "tyre_input = 2 refused in Model Exchange" in out, out
