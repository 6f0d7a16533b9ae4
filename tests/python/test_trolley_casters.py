"""The bundled trolley with two casters (one CasterWheel.fmu instantiated twice, and the Trolley FMU) as
third-party tools read it: the SSD validates against the SSP 1.0 schema and its archive holds each FMU once;
libcosim runs the OSP file and the SSP archive alike, and its fixed-step master (Jacobi, held values, the loop
through the pins' accelerations delayed) equals the own master doing the same, and the monolithic model within the
held scheme's error at 1 ms.

The own master's and the monolithic model's numbers come from `target/cosim/trolley-reference.json`, which
`cargo xtask test` writes with `cargo run --example trolley` before these tests.
"""

import json
import math
import zipfile

from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from packaged import TROLLEY_DIR, TROLLEY_FMU, TROLLEY_FMU3, TROLLEY_REFERENCE, TROLLEY_SSP

NANOS = 1_000_000_000
COMPARED = [("caster_1", "psi"), ("caster_2", "psi"), ("trolley", "theta")]


def run(execution, t):
    """COMPARED at `t` in a libcosim execution."""
    log_output_level(CosimLogLevel.WARNING)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    vrs = {
        name: {v.name: v.valueReference for v in read_model_description(str(TROLLEY_DIR / fmu)).modelVariables}
        for name, fmu in [("caster", "CasterWheel.fmu"), ("trolley", "Trolley.fmu")]
    }
    assert execution.simulate_until(target_time=int(round(t * NANOS)))
    values = []
    for instance, variable in COMPARED:
        index = execution.slave_index_from_instance_name(instance)
        vr = vrs["trolley" if instance == "trolley" else "caster"][variable]
        values.append(observer.last_real_values(slave_index=index, variable_references=[vr])[0])
    return values


def test_the_ssd_names_three_components_of_two_archives_which_the_ssp_holds_once_each():
    ssd = read_ssd(str(TROLLEY_SSP), validate=True)
    assert [(c.name, c.source) for c in ssd.system.elements] == [
        ("trolley", "resources/Trolley.fmu"),
        ("caster_1", "resources/CasterWheel.fmu"),
        ("caster_2", "resources/CasterWheel.fmu"),
    ]
    with zipfile.ZipFile(TROLLEY_SSP) as z:
        assert sorted(z.namelist()) == ["SystemStructure.ssd", "resources/CasterWheel.fmu", "resources/Trolley.fmu"]
    # Each caster takes its pin's six signals and gives back its three loads.
    ends = {(c.endElement, c.endConnector) for c in ssd.system.connections}
    for i in (1, 2):
        assert {(f"caster_{i}", v) for v in ["V", "V_y", "a_x", "a_y", "theta", "theta_dot"]} <= ends
        assert {("trolley", f"{v}_{i}") for v in ["F_x", "F_y", "T_z"]} <= ends


def test_libcosim_runs_the_osp_file_and_the_ssp_archive_alike_and_as_the_own_master_does():
    with open(TROLLEY_REFERENCE) as f:
        reference = json.load(f)
    t = reference["t"]
    osp = run(CosimExecution.from_osp_config_file(str(TROLLEY_DIR / "OspSystemStructure.xml")), t)
    ssp = run(CosimExecution.from_ssp_file(str(TROLLEY_SSP)), t)
    assert osp == ssp
    # libcosim's fixed-step master is Jacobi with held values: the own master doing the same gives the same
    # numbers, to the round-off of two implementations of one scheme.
    own = reference["own_jacobi_held_1ms"]
    for got, want in zip(osp, own):
        assert abs(got - want) < 1e-12, (osp, own)
    # And both are the monolithic model's to the held scheme's first-order error at 1 ms (1.1e-5 rad measured).
    for got, want in zip(osp, reference["monolithic"]):
        assert abs(got - want) < 1e-4, (osp, reference["monolithic"])
    # Both casters shimmy, and the trolley yaws with them.
    assert abs(osp[0]) > 5e-3 and abs(osp[1]) > 5e-3 and abs(osp[2]) > 1e-6, osp


def test_the_trolley_fmu_alone_turns_back_to_the_path_as_the_linear_trailer_does():
    # Without casters (loads 0) and straight, small angles: I_H theta'' + (c^2 C_a / V) theta' + c C_a theta = 0
    # (the axle's force -C_a (V theta + c theta')/V at c behind H), whose solution from theta0 at rest is closed.
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    assert validate_fmu(TROLLEY_FMU) == [] and validate_fmu(TROLLEY_FMU3) == []
    theta0, v = 1e-5, 1.3
    m_b, b, i_b, c, c_a = 100.0, 1.0, 30.0, 0.8, 20000.0
    i_h = i_b + m_b * b * b
    damping, stiffness = c * c * c_a / v / i_h, c * c_a / i_h
    root = (damping * damping - 4 * stiffness) ** 0.5
    l1, l2 = (-damping + root) / 2, (-damping - root) / 2
    result = simulate_fmu(TROLLEY_FMU, stop_time=3.0, output_interval=0.5, start_values={"theta": theta0, "speed": v},
                          output=["theta"])
    for t, theta in zip(result["time"], result["theta"]):
        exact = theta0 * (l2 * math.exp(l1 * t) - l1 * math.exp(l2 * t)) / (l2 - l1)
        # The small-angle error is theta0² relative; RK4's in 1e-4 s substeps far below.
        assert abs(theta - exact) <= 1e-8 * theta0, (t, theta, exact)
    assert result["theta"][-1] < 0.05 * theta0
