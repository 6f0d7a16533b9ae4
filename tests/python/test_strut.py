"""The second FMU on the runtime, the strut (m_s y'' + c_s y' + k_s y = F_y), in fmpy: it validates, and it is
exact within each step. Under a held force it follows the closed-form step response at any communication step.
Under a ramping force it is exact only with input derivatives."""


import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from packaged import STRUT_FMU as STRUT, STRUT_FMU3 as STRUT3
M_S, K_S, C_S = 50.0, 20_000.0, 30.0


def closed_form(t, force=0.0, ramp=0.0):
    """y(t) from rest under F(t) = force + ramp t, for the underdamped oscillator (by superposition of the step
    response and its integral)."""
    omega_n = np.sqrt(K_S / M_S)
    zeta = C_S / (2 * np.sqrt(K_S * M_S))
    omega_d = omega_n * np.sqrt(1 - zeta**2)
    decay = np.exp(-zeta * omega_n * t)
    step = 1 - decay * (np.cos(omega_d * t) + zeta * omega_n / omega_d * np.sin(omega_d * t))
    # The response to a unit ramp: t − 2ζ/ω_n + e^{−ζω_n t}(2ζ/ω_n cos ω_d t + (2ζ² − 1)/ω_d sin ω_d t).
    ramp_response = t - 2 * zeta / omega_n + decay * (2 * zeta / omega_n * np.cos(omega_d * t)
                                                      + (2 * zeta**2 - 1) / omega_d * np.sin(omega_d * t))
    return (force * step + ramp * ramp_response) / K_S


def test_the_strut_validates_and_declares_its_feedthrough():
    assert validate_fmu(STRUT) == []
    md = read_model_description(STRUT)
    deps = {u.variable.name: {d.name for d in (u.dependencies or [])} for u in md.outputs}
    assert deps == {"y": set(), "V_y": set(), "a_y": {"F_y"}, "V": set()}
    assert md.coSimulation.canInterpolateInputs


def test_a_held_force_gives_the_closed_form_at_any_step():
    for h in [1e-3, 0.01, 0.1]:
        signal = np.array([(0.0, 100.0), (2.0, 100.0)], dtype=[("time", np.float64), ("F_y", np.float64)])
        r = simulate_fmu(STRUT, stop_time=2.0, output_interval=h, input=signal, output=["y", "a_y"])
        np.testing.assert_allclose(r["y"], closed_form(r["time"], force=100.0), rtol=0, atol=1e-12, err_msg=f"h = {h}")


def ramp_run(h, with_derivatives, stop=2.0, rate=100.0):
    """F_y = rate t, set at each communication point, with its derivative or held; returns (times, y). Driven
    through fmpy's FMU2Slave (simulate_fmu's own input derivatives fail on a single input in fmpy 0.3.32)."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(STRUT)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(STRUT), modelIdentifier="Strut", instanceName="ramp")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    times, ys = [0.0], [0.0]
    n = int(round(stop / h))
    for k in range(n):
        t = k * h
        fmu.setReal([vr["F_y"]], [rate * t])
        if with_derivatives:
            fmu.setRealInputDerivatives([vr["F_y"]], [1], [rate])
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        times.append((k + 1) * h)
        ys.append(fmu.getReal([vr["y"]])[0])
    fmu.terminate()
    fmu.freeInstance()
    return np.array(times), np.array(ys)


def test_a_ramping_force_is_exact_with_input_derivatives_and_first_order_without():
    t, y = ramp_run(0.01, True)
    np.testing.assert_allclose(y, closed_form(t, ramp=100.0), rtol=0, atol=1e-12)
    errors = []
    for h in [0.02, 0.01]:
        t, y = ramp_run(h, False)
        errors.append(np.max(np.abs(y - closed_form(t, ramp=100.0))))
    assert 1.8 < errors[0] / errors[1] < 2.2, errors



def test_the_fmi3_strut_declares_what_it_is_and_steps_as_the_fmi2_strut():
    """The FMI 3.0 description is generated from the strut's declaration: Co-Simulation without Event Mode, early
    return or intermediate update, no event indicators, and the FMI 2.0 strut's feedthrough."""
    assert validate_fmu(STRUT3) == []
    md = read_model_description(STRUT3)
    cs = md.coSimulation
    assert md.modelExchange is None
    assert not (cs.hasEventMode or cs.mightReturnEarlyFromDoStep or cs.providesIntermediateUpdate)
    assert md.eventIndicators == []
    deps = {u.variable.name: {d.name for d in (u.dependencies or [])} for u in md.outputs}
    assert deps == {"y": set(), "V_y": set(), "a_y": {"F_y"}, "V": set()}
    signal = np.array([(0.0, 100.0), (2.0, 100.0)], dtype=[("time", np.float64), ("F_y", np.float64)])
    runs = [simulate_fmu(fmu, stop_time=2.0, output_interval=0.01, input=signal, output=["y", "a_y"])
            for fmu in (STRUT, STRUT3)]
    for name in ["time", "y", "a_y"]:
        np.testing.assert_array_equal(runs[0][name], runs[1][name], err_msg=name)


def test_the_fmi3_strut_refuses_event_mode_it_does_not_have():
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    md = read_model_description(STRUT3)
    messages = []
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(STRUT3), modelIdentifier="Strut", instanceName="events")
    with pytest.raises(Exception):
        fmu.instantiate(eventModeUsed=True, logMessage=lambda env, status, category, message:
                        messages.append(message.decode()))
    assert any("eventModeUsed = true refused" in m for m in messages), messages
    fmu.instantiate(eventModeUsed=False)
    fmu.freeInstance()
