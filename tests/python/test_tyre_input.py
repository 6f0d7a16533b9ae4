"""The tyre by the brush model's physical quantities (tyre_input = 1) and the straight line's critical speeds
(V_hopf_lower, V_hopf_upper), through FMPy on both packaged standards.

- A run with the brush model equals, to round-off, a run with the coefficients the issue's formulas give typed in
  as f1-m4 (the formulas written out here, not the FMU's factored form).
- The critical speeds are where the eigenvalues of the FMU's own Jacobian at the straight line, read with
  fmi2GetDirectionalDerivative in Model Exchange, cross the imaginary axis: stable just below the lower one and just
  above the upper one, unstable between.
"""

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model

from packaged import CASTER_FMU, CASTER_FMU3

BRUSH = dict(C_alpha=200.0, F_slide=150.0, a=0.03, sigma=0.15)
SIGNALS = ["psi", "Omega", "qL", "F", "M", "shimmy_amplitude"]


def brush_coefficients(C, muFz, a, sigma):
    """The issue's formulas, as written there."""
    return dict(
        f1=C / sigma,
        f2=C**2 / (3 * muFz * sigma**2),
        f3=C**3 / (27 * muFz**2 * sigma**3),
        m1=a * C / (3 * sigma),
        m2=a * C**2 / (3 * muFz * sigma**2),
        m3=a * C**3 / (9 * muFz**2 * sigma**3),
        m4=a * C**4 / (81 * muFz**3 * sigma**4),
    )


def run(archive, start):
    return simulate_fmu(archive, stop_time=8.0, output_interval=0.01, start_values=start, output=SIGNALS)


@pytest.mark.parametrize("archive", [CASTER_FMU, CASTER_FMU3], ids=["fmi2", "fmi3"])
def test_the_brush_input_runs_as_its_coefficients_typed_in(archive):
    by_brush = run(archive, dict(tyre_input=1, **BRUSH))
    typed = run(archive, dict(a=BRUSH["a"], sigma=BRUSH["sigma"], **brush_coefficients(*BRUSH.values())))
    table_1 = run(archive, {})
    assert len(by_brush) == len(typed) == len(table_1)
    for name in SIGNALS:
        scale = np.abs(typed[name]).max()
        np.testing.assert_allclose(by_brush[name], typed[name], rtol=0, atol=1e-8 * scale, err_msg=name)
        # And the brush tyre is another tyre: the comparison can tell.
        assert np.abs(by_brush[name] - table_1[name]).max() > 1e-3 * scale, name
    assert by_brush["shimmy_amplitude"][-1] > 0.1


def calculated(archive, start):
    """q_crit, muFz and the critical speeds the FMU reports in Initialization Mode for these start values."""
    from fmpy.simulation import instantiate_fmu

    md = read_model_description(archive)
    fmu = instantiate_fmu(extract(archive), md, fmi_type="ModelExchange")
    variables = {v.name: v for v in md.modelVariables}
    fmu.setupExperiment(startTime=0.0) if md.fmiVersion == "2.0" else None
    fmu.enterInitializationMode()
    for name, value in start.items():
        vr = [variables[name].valueReference]
        if variables[name].type in ("Integer", "Int32"):
            (fmu.setInteger if md.fmiVersion == "2.0" else fmu.setInt32)(vr, [value])
        else:
            (fmu.setReal if md.fmiVersion == "2.0" else fmu.setFloat64)(vr, [value])
    names = ["q_crit", "muFz", "V_hopf_lower", "V_hopf_upper"]
    get = fmu.getReal if md.fmiVersion == "2.0" else fmu.getFloat64
    values = dict(zip(names, get([variables[n].valueReference for n in names])))
    fmu.freeInstance()
    return values


@pytest.mark.parametrize("archive", [CASTER_FMU, CASTER_FMU3], ids=["fmi2", "fmi3"])
def test_the_brush_model_s_sliding_starts_at_3_F_slide_sigma_over_C(archive):
    got = calculated(archive, dict(tyre_input=1, **BRUSH))
    assert got["q_crit"] == pytest.approx(3 * BRUSH["F_slide"] * BRUSH["sigma"] / BRUSH["C_alpha"], rel=1e-14)
    assert got["muFz"] == BRUSH["F_slide"]
    # With the coefficients, the brush parameters change nothing.
    assert calculated(archive, dict(**BRUSH, tyre_input=0)) == calculated(archive, dict(a=0.03, sigma=0.15))


def jacobian_at_the_straight_line(unzipped, md, start, v):
    """The 3x3 Jacobian of (psi, Omega, qL)' at the origin, from the FMU's directional derivatives."""
    variables = {x.name: x for x in md.modelVariables}
    fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier="CasterWheel", instanceName="linear")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    reals = {n: x for n, x in start.items() if n != "tyre_input"}
    if "tyre_input" in start:
        fmu.setInteger([variables["tyre_input"].valueReference], [start["tyre_input"]])
    values = dict(reals, psi=0.0, Omega=0.0, qL=0.0, V=v)
    fmu.setReal([variables[n].valueReference for n in values], list(values.values()))
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    states = [variables[n].valueReference for n in ("psi", "Omega", "qL")]
    derivatives = [variables[n].valueReference for n in ("der(psi)", "der(Omega)", "der(qL)")]
    columns = [fmu.getDirectionalDerivative(derivatives, [k], [1.0]) for k in states]
    fmu.terminate()
    fmu.freeInstance()
    return np.array(columns).T


@pytest.mark.parametrize("start", [{}, dict(d_t=0.05, k_t=1.0), dict(tyre_input=1, **BRUSH), dict(d_t=2.0)],
                         ids=["table-1", "damped-spring", "brush", "stable-everywhere"])
def test_the_critical_speeds_are_where_the_fmu_s_own_eigenvalues_cross(start):
    md = read_model_description(CASTER_FMU)
    unzipped = extract(CASTER_FMU)
    got = calculated(CASTER_FMU, start)
    lower, upper = got["V_hopf_lower"], got["V_hopf_upper"]
    growth = lambda v: np.linalg.eigvals(jacobian_at_the_straight_line(unzipped, md, start, v)).real.max()
    if start == {}:
        assert (round(lower, 4), round(upper, 4)) == (0.1646, 1.6581)
    if lower == upper == 0.0:
        # No Hopf speed: the same verdict at every speed of a grid.
        verdicts = {growth(v) < 0 for v in np.linspace(0.05, 20.0, 40)}
        assert len(verdicts) == 1, verdicts
        return
    assert 0.0 < lower < upper
    for speed, below_stable in ((lower, True), (upper, False)):
        below, above = growth(speed * (1 - 1e-6)), growth(speed * (1 + 1e-6))
        assert (below < 0) == below_stable and (above < 0) != below_stable, (speed, below, above)
    assert growth(0.5 * (lower + upper)) > 0
