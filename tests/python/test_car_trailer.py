"""The bundled car towing its trailer (Car.fmu, and CasterWheel.fmu with a trailer's parameters) as third-party
tools read it: both archives validate in fmpy; the SSD validates against the SSP 1.0 schema and its archive holds
each FMU once, with the trailer's parameters (its tyre_input an Integer) bound; libcosim runs the OSP file and the
SSP archive alike, and its fixed-step master (Jacobi, held values, the loop through the hitch delayed) equals the
own master doing the same, and the monolithic model within the held scheme's error at 1 ms.

The own master's and the monolithic model's numbers come from `target/cosim/car_trailer-reference.json`, which
`cargo xtask test` writes with `cargo run --example car_trailer -- --reference` before these tests.
"""

import importlib.util
import json
import math
import re
import sys
import zipfile

import pytest

from fmpy import read_model_description, simulate_fmu
from fmpy.ssp.ssd import read_ssd
from fmpy.validation import validate_fmu
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from packaged import CAR_FMU, CAR_FMU3, CAR_TRAILER_DIR, CAR_TRAILER_REFERENCE, CAR_TRAILER_SSP, ROOT

NANOS = 1_000_000_000
COMPARED = [("car", "X"), ("car", "Y"), ("car", "phi"), ("car", "r"), ("trailer", "psi")]


def run(execution, t):
    """COMPARED at `t` in a libcosim execution."""
    log_output_level(CosimLogLevel.WARNING)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    vrs = {
        name: {v.name: v.valueReference for v in read_model_description(str(CAR_TRAILER_DIR / fmu)).modelVariables}
        for name, fmu in [("car", "Car.fmu"), ("trailer", "CasterWheel.fmu")]
    }
    assert execution.simulate_until(target_time=int(round(t * NANOS)))
    values = []
    for instance, variable in COMPARED:
        index = execution.slave_index_from_instance_name(instance)
        values.append(observer.last_real_values(slave_index=index, variable_references=[vrs[instance][variable]])[0])
    return values


def test_the_car_validates_and_a_steady_steer_turns_it_at_the_linear_tyres_rate():
    assert validate_fmu(CAR_FMU) == [] and validate_fmu(CAR_FMU3) == []
    # Without a trailer, a small steady steer. Each tyre's leading edge slides sideways at w (front:
    # v + (l_f + a) r - u delta, rear: v - (l_r - a) r); in the steady state eq. 4 gives q = -sigma w / u, and the
    # linear tyre F = (C / sigma) q, M = -(a C / (3 sigma)) q: F = -C w / u and M = a C w / (3 u). Then
    # m u r = F_f + F_r and 0 = l_f F_f - l_r F_r + M_f + M_r, two linear equations in (v, r).
    m, l_f, l_r, c, a, u, delta = 1730.0, 1.289, 1.596, 80000.0, 0.07, 20.0, 1e-4
    # F and M per unit of v and of r and the constant part, for each axle: w = v + x r + w0.
    axles = [(l_f + a, -u * delta, l_f), (-(l_r - a), 0.0, -l_r)]
    rows = [[0.0, -m * u, 0.0], [0.0, 0.0, 0.0]]
    for x, w0, arm in axles:
        f = [-c / u, -c * x / u, -c * w0 / u]
        moment = [a * c / (3 * u), a * c * x / (3 * u), a * c * w0 / (3 * u)]
        for j in range(3):
            rows[0][j] += f[j]
            rows[1][j] += arm * f[j] + moment[j]
    # rows . (v, r, 1) = 0.
    det = rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0]
    v = (-rows[0][2] * rows[1][1] + rows[1][2] * rows[0][1]) / det
    r = (-rows[0][0] * rows[1][2] + rows[1][0] * rows[0][2]) / det
    result = simulate_fmu(CAR_FMU, stop_time=8.0, output_interval=0.5, start_values={"delta": delta},
                          output=["r", "v"])
    # The tyre's q|q| term is C q / (3 mu F_z sigma) relative: 4e-4 at delta = 1e-4 (2% at 5e-3).
    assert abs(result["r"][-1] - r) < 1e-3 * abs(r), (result["r"][-1], r)
    assert abs(result["v"][-1] - v) < 1e-3 * abs(v), (result["v"][-1], v)
    assert r > 0


def test_the_ssd_names_the_car_and_its_trailer_and_binds_the_trailer_s_parameters():
    ssd = read_ssd(str(CAR_TRAILER_SSP), validate=True)
    assert [(c.name, c.source) for c in ssd.system.elements] == [
        ("car", "resources/Car.fmu"),
        ("trailer", "resources/CasterWheel.fmu"),
    ]
    with zipfile.ZipFile(CAR_TRAILER_SSP) as z:
        assert sorted(z.namelist()) == ["SystemStructure.ssd", "resources/Car.fmu", "resources/CasterWheel.fmu"]
        ssd_text = z.read("SystemStructure.ssd").decode()
    assert '<ssv:Parameter name="tyre_input"><ssv:Integer value="1"/>' in ssd_text
    assert '<ssv:Parameter name="m"><ssv:Real value="2000.0"/>' in ssd_text
    ends = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    for v in ["V", "V_y", "a_x", "a_y", "theta", "theta_dot"]:
        assert ("car", v, "trailer", v) in ends
    for v in ["F_x", "F_y", "T_z"]:
        assert ("trailer", v, "car", v) in ends


def test_libcosim_runs_the_osp_file_and_the_ssp_archive_alike_and_as_the_own_master_does():
    with open(CAR_TRAILER_REFERENCE) as f:
        reference = json.load(f)
    t = reference["t"]
    osp = run(CosimExecution.from_osp_config_file(str(CAR_TRAILER_DIR / "OspSystemStructure.xml")), t)
    ssp = run(CosimExecution.from_ssp_file(str(CAR_TRAILER_SSP)), t)
    assert osp == ssp
    own = reference["own_master_1ms"]["Jacobi, held, loop delayed"]
    for got, want in zip(osp, own):
        assert abs(got - want) < 1e-9 * max(1.0, abs(want)), (osp, own)
    # The held scheme's first-order error at 1 ms: 5.6e-5 rad in the trailer's yaw (tests/car_trailer.rs).
    for got, want in zip(osp, reference["monolithic"]):
        assert abs(got - want) < 1e-3 * max(1.0, abs(want)), (osp, reference["monolithic"])
    # The trailer's start of 0.01 rad moves the car too.
    assert abs(osp[3]) > 1e-5 and abs(osp[4]) > 1e-4, osp


def omsimulator():
    """docs/cookbook/omsimulator.py, the recipe that runs OMSimulator."""
    cookbook = ROOT / "docs" / "cookbook"
    sys.path.insert(0, str(cookbook))
    spec = importlib.util.spec_from_file_location("omsimulator", cookbook / "omsimulator.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.skipif(omsimulator().program() is None,
                    reason="OMSimulator is not installed (set $OMSIMULATOR or put it on PATH); it is in no registry")
def test_omsimulator_runs_the_ssp_to_the_monolithic_model_within_the_held_scheme_s_error():
    oms = omsimulator()
    with open(CAR_TRAILER_REFERENCE) as f:
        reference = json.load(f)
    code, header, rows, errors = oms.run(str(CAR_TRAILER_SSP), reference["t"])
    assert code == 0 and errors == [], errors[:5]
    last = rows[-1]
    got = [last[header.index(f"car_trailer.car_trailer.{i}.{v}")] for i, v in COMPARED]
    # OMSimulator solves the loop through the hitch and holds the inputs: first order, as the own master held
    # (measured 4e-5 in r and psi at 3 s).
    for g, want in zip(got, reference["monolithic"]):
        assert abs(g - want) < 1e-3 * max(1.0, abs(want)), (got, reference["monolithic"])


def ssp_with(tmp, values, step=1e-3):
    """CarTrailer.ssp with these initial values added to (or changed in) each component's parameter set:
    {component: {name: (type, value)}}, type "Real" or "Integer", and OMSimulator's fixed-step master at `step`
    (its SSD annotation, which --stepSize does not override)."""
    with zipfile.ZipFile(CAR_TRAILER_SSP) as archive:
        files = {name: archive.read(name) for name in archive.namelist()}
    ssd = files["SystemStructure.ssd"].decode()
    for component, parameters in values.items():
        start = ssd.index(f'<ssd:Component name="{component}"')
        end = ssd.index("</ssv:Parameters>", start)
        block = ssd[start:end]
        for name, (kind, value) in parameters.items():
            line = f'<ssv:Parameter name="{name}"><ssv:{kind} value="{value}"/></ssv:Parameter>'
            block, found = re.subn(f'<ssv:Parameter name="{name}">.*?</ssv:Parameter>', line, block)
            if not found:
                block += line + "\n"
        ssd = ssd[:start] + block + ssd[end:]
    ssd, found = re.subn(r'(<oms:FixedStepMaster [^>]*stepSize=")[^"]*"', rf'\g<1>{step!r}"', ssd)
    assert found == 1, "the SSD names OMSimulator's fixed-step master once"
    files["SystemStructure.ssd"] = ssd.encode()
    path = tmp / f"CarTrailerLoads-{step!r}.ssp"
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in files.items():
            archive.writestr(name, data)
    return path


def omsimulator_errors(oms, tmp_path, values, t_end, want):
    """OMSimulator's error in the car's phi and the trailer's psi (the larger) at `t_end` against `want` (the
    monolithic model's COMPARED), on the bundled SSP with `values` ([`ssp_with`]) at 4, 2 and 1 ms."""
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        code, header, rows, log = oms.run(str(ssp_with(tmp_path, values, h)), t_end, step=h)
        assert code == 0 and log == [], log[:5]
        last = rows[-1]
        assert abs(last[0] - t_end) < 1e-9, last[0]
        got = [last[header.index(f"car_trailer.car_trailer.{i}.{v}")] for i, v in COMPARED]
        errors.append(max(abs(got[2] - want[2]), abs(got[4] - want[4])))
    return errors


@pytest.mark.skipif(omsimulator().program() is None,
                    reason="OMSimulator is not installed (set $OMSIMULATOR or put it on PATH); it is in no registry")
@pytest.mark.parametrize("run", [0, 1], ids=["accelerating through", "braking through"])
def test_omsimulator_runs_through_the_snaking_speed_at_order_1(tmp_path, run):
    # The reference's "through_the_snaking_speed" runs (tests/car_trailer.rs): from 0.95 u_crit at 2 m/s^2, and
    # from 1.05 u_crit at -1.1 m/s^2, the trailer turned by 0.01 rad, for 3 s with the traction M u'.
    oms = omsimulator()
    with open(CAR_TRAILER_REFERENCE) as f:
        through = json.load(f)["through_the_snaking_speed"][run]
    values = {
        "car": {"drive": ("Integer", 1), "X_t": ("Real", through["X_t"]), "hitch_loads": ("Integer", 1),
                "u": ("Real", through["u"])},
        "trailer": {"psi": ("Real", through["psi_0"])},
    }
    errors = omsimulator_errors(oms, tmp_path, values, through["t"], through["monolithic"])
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert all(abs(o - 1.0) < 0.15 for o in orders), (errors, orders)


@pytest.mark.skipif(omsimulator().program() is None,
                    reason="OMSimulator is not installed (set $OMSIMULATOR or put it on PATH); it is in no registry")
@pytest.mark.parametrize("loads", [False, True])
def test_omsimulator_brakes_with_the_speed_driven_at_order_1(tmp_path, loads):
    # The bundled SSP with the car's speed driven (6000 N of braking), its loads held or following: the trailer's
    # own loads, its nose load through F_hz on the car's hitch, the car's axle loads, each held over a step.
    oms = omsimulator()
    with open(CAR_TRAILER_REFERENCE) as f:
        braking = json.load(f)["braking_loads" if loads else "braking"]
    values = {
        "car": {"drive": ("Integer", 1), "X_t": ("Real", braking["X_t"]), "hitch_loads": ("Integer", 1),
                "axle_loads": ("Integer", int(loads))},
        "trailer": {"own_loads": ("Integer", int(loads))},
    }
    want = braking["monolithic"]
    errors = omsimulator_errors(oms, tmp_path, values, braking["t"], want)
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert all(abs(o - 1.0) < 0.15 for o in orders), (errors, orders)
    if loads:
        moved = abs(braking["held_loads"][4] - want[4])
        assert errors[-1] < 0.1 * moved, (errors, moved)
