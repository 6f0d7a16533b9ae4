"""The Model Exchange interface of the same FMU in FMPy: CVode against our Co-Simulation result, forward Euler
converging at first order, and directional derivatives against central differences of fmi2GetDerivatives."""

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model

from packaged import CASTER_FMU as FMU
STATES = ["psi", "Omega", "qL"]


def regime_changes(result):
    return int(np.count_nonzero(np.diff(result["regime"])))


@pytest.fixture(scope="module")
def cs_run():
    return simulate_fmu(FMU, fmi_type="CoSimulation", stop_time=10.0, output_interval=1e-3,
                        relative_tolerance=1e-10, output=STATES + ["regime"])


def test_cvode_on_model_exchange_agrees_with_co_simulation(cs_run):
    me = simulate_fmu(FMU, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, stop_time=10.0,
                      output_interval=1e-3, output=STATES + ["regime"])
    # fmpy records the event points too: read the ME run on the CS grid.
    for name in STATES:
        on_grid = np.interp(cs_run["time"], me["time"], me[name])
        # Both solvers at 1e-10 relative: what is left is CVode's global error over 10 s of shimmy.
        np.testing.assert_allclose(on_grid, cs_run[name], rtol=0, atol=1e-6, err_msg=name)
    assert regime_changes(me) == regime_changes(cs_run) > 10


MONITORS = ["psi_max", "t_psi_max", "psi_min", "t_psi_min", "shimmy_amplitude", "shimmy_period", "shimmy_growth"]


def test_cvode_locates_the_extrema_through_the_omega_indicator_as_co_simulation_does():
    # The sixth event indicator is Omega: CVode's root finding stops at each extremum of psi, where the FMU notes
    # it for the shimmy monitors. At 1e-10 relative the monitors after 20 s are the CS run's (measured: 5e-9
    # relative in the angles, 7e-8 s in the times).
    runs = [
        simulate_fmu(FMU, fmi_type=kind, solver="CVode", relative_tolerance=1e-10, stop_time=20.0, output_interval=0.01,
                     output=MONITORS + ["shimmy_periods"])[-1]
        for kind in ("ModelExchange", "CoSimulation")
    ]
    me, cs = runs
    assert me["shimmy_periods"] == cs["shimmy_periods"] > 15
    for name in MONITORS[:-1]:
        if name.startswith("t_") or name == "shimmy_period":
            assert abs(me[name] - cs[name]) < 1e-6, (name, me[name], cs[name])
        else:
            assert abs(me[name] / cs[name] - 1.0) < 1e-7, (name, me[name], cs[name])
    assert abs(me["shimmy_growth"] - cs["shimmy_growth"]) < 1e-6


def test_forward_euler_on_model_exchange_converges_at_first_order():
    stop = 2.0
    reference = simulate_fmu(FMU, fmi_type="CoSimulation", stop_time=stop, output_interval=1e-2,
                             relative_tolerance=1e-12, output=STATES)
    errors = []
    for h in [4e-4, 2e-4, 1e-4]:
        # fmpy's Euler takes one step per output interval.
        r = simulate_fmu(FMU, fmi_type="ModelExchange", solver="Euler", step_size=h, stop_time=stop,
                         output_interval=h, output=STATES)
        errors.append(abs(r["psi"][-1] - reference["psi"][-1]))
    ratios = [errors[i] / errors[i + 1] for i in range(2)]
    assert all(1.7 < q < 2.3 for q in ratios), (errors, ratios)


def model_at(x, speed=1.0):
    md = read_model_description(FMU)
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(FMU), modelIdentifier="CasterWheel",
                    instanceName="dirder")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.setReal([vr["V"]], [speed])
    fmu.enterContinuousTimeMode()
    set_states(fmu, x)
    # The region follows q_L at an event.
    fmu.enterEventMode()
    fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    return fmu, vr


def set_states(fmu, x):
    fmu.setContinuousStates((ctypes.c_double * 3)(*x), 3)


def derivatives(fmu):
    dx = (ctypes.c_double * 3)()
    fmu.getDerivatives(dx, 3)
    return np.array(dx)


@pytest.mark.parametrize("q", [-0.5, -0.1, 0.1, 0.5])
def test_directional_derivatives_equal_central_differences_in_every_region(q):
    x = np.array([0.05, 0.3, q])
    fmu, vr = model_at(x)
    regime = fmu.getInteger([vr["regime"]])[0]
    assert regime == {-0.5: -2, -0.1: -1, 0.1: 1, 0.5: 2}[q]
    unknowns = [vr["der(psi)"], vr["der(Omega)"], vr["der(qL)"]]
    nominal = np.array([0.1, 1.0, 0.01])
    for j, name in enumerate(STATES):
        analytic = np.array(fmu.getDirectionalDerivative(unknowns, [vr[name]], [1.0]))
        h = 1e-6 * nominal[j]
        e = np.eye(3)[j] * h
        set_states(fmu, x + e)
        plus = derivatives(fmu)
        set_states(fmu, x - e)
        minus = derivatives(fmu)
        set_states(fmu, x)
        np.testing.assert_allclose(analytic, (plus - minus) / (2 * h), rtol=1e-6, atol=1e-6, err_msg=name)
    # The outputs F, M and alpha against central differences of fmi2GetReal in qL.
    outputs = [vr["F"], vr["M"], vr["alpha"]]
    analytic = np.array(fmu.getDirectionalDerivative(outputs, [vr["qL"]], [1.0]))
    h = 1e-8
    set_states(fmu, x + [0, 0, h])
    plus = np.array(fmu.getReal(outputs))
    set_states(fmu, x - [0, 0, h])
    minus = np.array(fmu.getReal(outputs))
    set_states(fmu, x)
    np.testing.assert_allclose(analytic, (plus - minus) / (2 * h), rtol=1e-6, atol=1e-6, err_msg="F, M, alpha")
    if abs(q) > 0.36:
        assert analytic[0] == analytic[1] == 0.0, "F and M are constant in the sliding regions"
    analytic = np.array(fmu.getDirectionalDerivative(unknowns, [vr["V"]], [1.0]))
    fmu.setReal([vr["V"]], [1.0 + 1e-6])
    plus = derivatives(fmu)
    fmu.setReal([vr["V"]], [1.0 - 1e-6])
    minus = derivatives(fmu)
    np.testing.assert_allclose(analytic, (plus - minus) / 2e-6, rtol=1e-6, atol=1e-6, err_msg="V")
    fmu.terminate()
    fmu.freeInstance()


def test_cvode_into_the_blow_up_stops_at_the_domain_limit_with_finite_values():
    # The finite-time blow-up of eq. (4) (docs/model.md): the domain-limit indicator, 100 sigma - |qL|, reaches 0
    # and fmi2NewDiscreteStates answers terminateSimulation, instead of CVode running out of steps.
    md = read_model_description(FMU)
    limit = 100 * float(next(v.start for v in md.modelVariables if v.name == "sigma"))
    result = simulate_fmu(FMU, fmi_type="ModelExchange", solver="CVode", stop_time=5.0, output_interval=1e-2,
                          start_values={"Omega": 20.0, "qL": 0.1, "V": 2.0}, output=STATES)
    t_end = result["time"][-1]
    assert 0.0 < t_end < 5.0
    for name in STATES:
        assert np.all(np.isfinite(result[name])), name
    # The run ends at the limit: the last recorded point is the located event.
    assert abs(abs(result["qL"][-1]) - limit) < 1e-3 * limit, result["qL"][-1]
