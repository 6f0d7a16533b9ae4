"""The packaged FMU in FMPy: validation, the default experiment against the native Rust harness, start values,
the output formulas of docs/model.md, and the finite-time blow-up ending the run cleanly.

`cargo xtask test` runs this with CASTER_WHEEL_FMU (the bundled FMU) and CASTER_WHEEL_NATIVE_CSV (the demo's
output: the same experiment driven through the C ABI by rust-fmi).
"""

import os
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from packaged import CASTER_FMU as FMU, ROOT

# Paper Table 1, typed in independently of modelDescription.xml.
TABLE_1 = dict(m=5.236, J_C=0.164, k_t=0.0, d_t=0.61, a=0.04, sigma=0.12, f1=1502.64, f2=4181.35, f3=3878.44,
               m1=19.78, m2=165.16, m3=459.60, m4=426.30, l=0.069, l_C=0.069)
STATES = ["psi", "Omega", "qL"]


@pytest.fixture(scope="session")
def fmu():
    return FMU


@pytest.fixture(scope="session")
def default_run(fmu):
    """The DefaultExperiment as fmpy reads it from the XML (the native CSV is the same experiment); fmpy does not
    take its output interval from stepSize, so it is passed."""
    step = float(read_model_description(fmu).defaultExperiment.stepSize)
    return simulate_fmu(fmu, fmi_type="CoSimulation", output_interval=step,
                        output=STATES + ["F", "M", "alpha", "regime"])


@pytest.fixture(scope="session")
def native(fmu, tmp_path_factory):
    csv = os.environ.get("CASTER_WHEEL_NATIVE_CSV")
    if not csv:
        csv = str(tmp_path_factory.mktemp("native") / "native.csv")
        subprocess.run(["cargo", "run", "--quiet", "--release", "--example", "demo", "--", fmu, csv],
                       cwd=ROOT, check=True)
    return np.genfromtxt(csv, delimiter=",", names=True)


def test_fmpy_validation_finds_no_problem(fmu):
    assert validate_fmu(fmu) == []


def test_model_description_offers_co_simulation_with_the_documented_variables(fmu):
    md = read_model_description(fmu)
    assert md.coSimulation.modelIdentifier == "CasterWheel"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    names = {v.name: v for v in md.modelVariables}
    for name, value in TABLE_1.items():
        assert names[name].causality == "parameter" and float(names[name].start) == value, name
    assert names["V"].causality == "input" and float(names["V"].start) == 1.0
    # Long enough for the default run to settle on its limit cycle (docs/measured.md: "The default experiment").
    assert float(md.defaultExperiment.stopTime) == 40.0
    assert float(md.defaultExperiment.stepSize) == 1e-3


def test_default_experiment_in_fmpy_equals_the_native_harness(default_run, native):
    assert len(default_run) == len(native)
    np.testing.assert_allclose(default_run["time"], native["time"], rtol=0, atol=1e-12)
    for name in STATES:
        # Same binary, same internal steps: only the last bits of the communication times can differ.
        np.testing.assert_allclose(default_run[name], native[name], rtol=1e-9, atol=1e-12, err_msg=name)
    np.testing.assert_array_equal(default_run["regime"], native["regime"])


def tyre(q):
    """F(q) and M(q) of docs/model.md (paper eqs. 5-6), with q_crit = f2/(3 f3) and muFz = F(q_crit)."""
    p = TABLE_1
    q_crit = p["f2"] / (3 * p["f3"])
    mu_fz = p["f3"] * q_crit**3 - p["f2"] * q_crit**2 + p["f1"] * q_crit
    s, a = np.sign(q), np.abs(q)
    inside = a < q_crit
    force = np.where(inside, s * (p["f3"] * a**3 - p["f2"] * a**2 + p["f1"] * a), s * mu_fz)
    torque = np.where(inside, s * (p["m4"] * a**4 - p["m3"] * a**3 + p["m2"] * a**2 - p["m1"] * a), 0.0)
    return force, torque


def assert_outputs_follow_the_formulas(run):
    q = run["qL"]
    force, torque = tyre(q)
    np.testing.assert_allclose(run["F"], force, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(run["M"], torque, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(run["alpha"], np.arctan(q / TABLE_1["sigma"]), rtol=1e-13, atol=0)


def test_outputs_F_M_alpha_follow_the_model_md_formulas(default_run):
    assert_outputs_follow_the_formulas(default_run)
    assert np.any(default_run["qL"] < 0) and np.any(default_run["qL"] > 0), "the shimmy visits both adhesion regions"


@pytest.mark.parametrize("q0", [-0.5, 0.5])
def test_outputs_follow_the_formulas_in_the_sliding_regions_too(fmu, q0):
    # From |qL| = 0.5 m > q_crit the deformation relaxes through the sliding region into adhesion.
    run = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=1.0, output_interval=1e-3,
                       start_values={"qL": q0, "psi": 0.0}, output=["qL", "F", "M", "alpha", "regime"])
    assert {int(np.sign(q0)) * 2, int(np.sign(q0))} <= set(np.unique(run["regime"]))
    assert_outputs_follow_the_formulas(run)


def test_larger_king_pin_damping_set_through_fmpy_makes_the_shimmy_decay(fmu, default_run):
    damped = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=10.0, output_interval=1e-2,
                          start_values={"d_t": 2.0}, output=["psi"])
    last_second = lambda r: np.max(np.abs(r["psi"][r["time"] >= r["time"][-1] - 1.0]))
    assert last_second(default_run) > 0.05, "the default run shimmies"
    assert last_second(damped) < 0.1 * 0.01, "with d_t = 2 the 0.01 rad disturbance dies out"


def test_a_blow_up_ends_the_fmpy_run_at_the_last_valid_time(fmu):
    # psi = 0, Omega = 20 rad/s, qL = 0.1 m at V = 2 m/s: qL*Omega exceeds the rolling speed and eq. (4) blows up.
    result = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=5.0, output_interval=1e-2,
                          start_values={"Omega": 20.0, "qL": 0.1, "V": 2.0}, output=STATES)
    t_end = result["time"][-1]
    assert 0.0 < t_end < 5.0
    for name in STATES:
        assert np.all(np.isfinite(result[name])), name
    assert abs(result["qL"][-1]) > 0.5, "the run ends where qL leaves the model's domain"


def test_fmpy_serializes_at_0_6_s_and_a_fresh_instance_continues_bit_for_bit(fmu):
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(fmu)
    directory = extract(fmu)
    vrs = [v.valueReference for v in md.modelVariables if v.name in STATES]

    def instance(name):
        slave = FMU2Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier="CasterWheel", instanceName=name)
        slave.instantiate()
        return slave

    def steps(slave, ks):
        rows = []
        for k in ks:
            slave.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=(k + 1) * 0.01 - k * 0.01)
            rows.append(slave.getReal(vrs))
        return rows

    first = instance("first")
    first.setupExperiment(startTime=0.0)
    first.enterInitializationMode()
    first.exitInitializationMode()
    steps(first, range(60))
    state = first.getFMUstate()
    serialized = first.serializeFMUstate(state)
    first.freeFMUstate(state)
    uninterrupted = steps(first, range(60, 200))

    second = instance("second")
    restored = second.deSerializeFMUstate(serialized)
    second.setFMUstate(restored)
    second.freeFMUstate(restored)
    assert steps(second, range(60, 200)) == uninterrupted
    for slave in (first, second):
        slave.terminate()
        slave.freeInstance()
