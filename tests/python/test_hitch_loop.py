"""The loop through the hitch in a master that delays it (libcosim's fixed-step algorithm): its gain against the
effective masses in closed form, and the bundled system with the car's hitch_loads = 1 (the trailer's loads
followed in the car's own acceleration, the loop solved inside the car's step) running the bistable case 300 s
onto the large cycle in libcosim, where with hitch_loads = 0 it stops at 13.35 s; its error against the
monolithic model at order 1, and the same run in the package's held master to 1e-9. With the car's speed driven
(drive = 1, braking at 6000 N) the longitudinal loop carries the trailer's whole mass: libcosim stops at once with
hitch_loads = 0 and converges with it, and the package's master converges at each scheme's order.

The monolithic figures come from `target/cosim/car_trailer-reference.json`.
"""

import json
import math

import pytest
from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from casterwheel import TRAILER, Master, Scheme, System, car_trailer
from packaged import CAR_FMU, CAR_TRAILER_DIR, CAR_TRAILER_REFERENCE, CAR_TRAILER_SSP, CASTER_FMU

NANOS = 1_000_000_000
HELD_DELAYED = Scheme("jacobi", False, False)


def reference():
    with open(CAR_TRAILER_REFERENCE) as f:
        return json.load(f)


def osp():
    return System.from_osp(CAR_TRAILER_DIR / "OspSystemStructure.xml")


def starts(system):
    """{simulator: {name: value}} of a system's initial values."""
    return {s.name: s.initial_values for s in system.simulators}


def test_the_delayed_loop_s_gain_is_the_root_of_the_effective_masses_ratio():
    # The car holds u, so only its lateral direction takes the hitch force: its effective mass there is
    # 1 / (1/m + l_h^2 / I_z). The trailer's across the car is m (1 - kappa cos^2 psi_rel), kappa = m l_C^2 / J_pin.
    # A delayed exchange multiplies the loop's error by sqrt(m_trailer / m_car) at each pass through one FMU.
    md = {v.name: v for v in read_model_description(str(CAR_TRAILER_DIR / "Car.fmu")).modelVariables}
    car = {n: float(md[n].start) for n in ("m", "I_z", "l_h")}
    trailer = starts(osp())["trailer"]
    m_car = 1.0 / (1.0 / car["m"] + car["l_h"] ** 2 / car["I_z"])
    m, lc, jc = trailer["m"], trailer["l_C"], trailer["J_C"]
    kappa = m * lc * lc / (jc + m * lc * lc)
    closed = lambda psi: math.sqrt(m * (1.0 - kappa * math.cos(psi) ** 2) / m_car)  # noqa: E731
    limit = math.acos(math.sqrt((1.0 - m_car / m) / kappa))
    for psi in (0.0, 0.1, limit, 0.3):
        system = osp()
        system.set_initial("trailer", "psi", psi)
        with Master(system, Scheme("jacobi", False, True)) as master:
            gain = master.loop_gain()
        assert abs(gain - closed(psi)) < 1e-6, (psi, gain, closed(psi))
    # Straight, 0.92; 1 at 0.1825 rad (10.5 deg) of articulation, which the large cycle (0.366 rad) exceeds.
    assert abs(closed(0.0) - 0.9237) < 1e-4 and abs(limit - 0.1825) < 1e-4, (closed(0.0), limit)


def libcosim(h, t_end, hitch_loads, u, psi_0, traction=None, loads=False):
    """libcosim on CarTrailer.ssp at step h from the bistable start (with the car's speed driven by `traction`
    where one is given, and the axle loads following the motion where `loads`): (whether it reached t_end, the time
    it reached, the car's phi, the trailer's psi, its shimmy_amplitude)."""
    log_output_level(CosimLogLevel.ERROR)
    vrs = {name: {v.name: v.valueReference for v in read_model_description(str(CAR_TRAILER_DIR / fmu)).modelVariables}
           for name, fmu in [("car", "Car.fmu"), ("trailer", "CasterWheel.fmu")]}
    execution = CosimExecution.from_ssp_file(str(CAR_TRAILER_SSP), step_size=int(round(h * NANOS)))
    car, trailer = (execution.slave_index_from_instance_name(n) for n in ("car", "trailer"))
    execution.real_initial_value(car, vrs["car"]["u"], u)
    execution.real_initial_value(trailer, vrs["trailer"]["psi"], psi_0)
    execution.integer_initial_value(car, vrs["car"]["hitch_loads"], hitch_loads)
    if traction is not None:
        execution.integer_initial_value(car, vrs["car"]["drive"], 1)
        execution.real_initial_value(car, vrs["car"]["X_t"], traction)
    if loads:
        execution.integer_initial_value(trailer, vrs["trailer"]["own_loads"], 1)
        execution.integer_initial_value(car, vrs["car"]["axle_loads"], 1)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    reached = execution.simulate_until(target_time=int(round(t_end * NANOS)))
    value = lambda index, name, which: observer.last_real_values(index, [vrs[name][which]])[0]  # noqa: E731
    return (reached, execution.status().current_time / NANOS, value(car, "car", "phi"),
            value(trailer, "trailer", "psi"), value(trailer, "trailer", "shimmy_amplitude"))


def test_libcosim_runs_the_bistable_case_300_s_onto_the_large_cycle_with_hitch_loads():
    bistable = reference()["bistable"]
    u, psi_0 = bistable["u"], bistable["psi_0"]
    # Without: the delayed loop diverges once the articulation passes 0.18 rad, and the trailer discards the step.
    reached, t, *_ = libcosim(1e-3, 20.0, 0, u, psi_0)
    assert not reached and 13.0 < t < 14.0, t
    reached, t, _, _, amplitude = libcosim(1e-3, 300.0, 1, u, psi_0)
    assert reached and t == 300.0
    # The large cycle: the monolithic model's largest articulation over 290-300 s is 0.36562 rad; the held
    # scheme's first-order error at 1 ms takes 8.5e-4 off it.
    assert abs(amplitude - bistable["amplitude_290_300"]) < 2e-3, (amplitude, bistable["amplitude_290_300"])


def test_with_hitch_loads_libcosim_converges_at_order_1_and_is_the_package_s_held_master():
    bistable = reference()["bistable"]
    u, psi_0, t_end = bistable["u"], bistable["psi_0"], bistable["t"]
    want = bistable["monolithic"]
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        reached, _, phi, psi, _ = libcosim(h, t_end, 1, u, psi_0)
        assert reached
        errors.append(max(abs(phi - want[2]), abs(psi - want[4])))
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert all(abs(o - 1.0) < 0.1 for o in orders), (errors, orders)
    system = osp()
    for name, value in (("u", u), ("hitch_loads", 1)):
        system.set_initial("car", name, value)
    system.set_initial("trailer", "psi", psi_0)
    with Master(system, HELD_DELAYED) as master:
        probes = [master.probe("car", "phi"), master.probe("trailer", "psi")]
        master.run(t_end, 1e-3)
        own = [master.value(p) for p in probes]
    assert abs(own[0] - phi) < 1e-9 and abs(own[1] - psi) < 1e-9, (own, phi, psi)


@pytest.mark.parametrize("hitch_loads", [0, 1])
def test_the_bundled_files_connect_the_loads_model_and_keep_hitch_loads_off(hitch_loads):
    # Off by default: the bundled system's results are those without the connections (the own master's figures).
    system = osp()
    assert starts(system)["car"]["hitch_loads"] == 0
    names = {(a[1], b[1]) for a, b in system.connections}
    for v in ("loads_a_x", "loads_a_y", "dFx_da_x", "dFx_da_y", "dFy_da_x", "dFy_da_y"):
        assert (v, v) in names
    system.set_initial("car", "hitch_loads", hitch_loads)
    with Master(system, HELD_DELAYED) as master:
        master.run(3.0, 1e-3)
        psi = master.value(master.probe("trailer", "psi"))
    held = reference()["own_master_1ms"]["Jacobi, held, loop delayed"][4]
    # hitch_loads = 0 is the reference run to rounding; 1 changes it (the loop no longer lags a step).
    assert (abs(psi - held) < 1e-12) == (hitch_loads == 0), (hitch_loads, psi, held)


def test_the_package_s_pair_with_follow_loads_is_the_bundled_system_with_hitch_loads():
    bistable = reference()["bistable"]
    built = car_trailer(CAR_FMU, CASTER_FMU, dict(TRAILER, psi=bistable["psi_0"]), {"u": bistable["u"]},
                        follow_loads=True)
    bundled = osp()
    for name, value in (("u", bistable["u"]), ("hitch_loads", 1)):
        bundled.set_initial("car", name, value)
    bundled.set_initial("trailer", "psi", bistable["psi_0"])
    runs = []
    for system in (built, bundled):
        with Master(system, HELD_DELAYED) as master:
            master.run(15.0, 1e-3)
            runs.append(master.value(master.probe("trailer", "psi_rel")))
    assert abs(runs[0] - runs[1]) < 1e-12, runs


def braking_system(hitch_loads=1):
    """The bundled system braking straight with the speed driven, as the reference's run."""
    system, braking = osp(), reference()["braking"]
    for name, value in (("u", braking["u"]), ("drive", 1), ("X_t", braking["X_t"]), ("hitch_loads", hitch_loads)):
        system.set_initial("car", name, value)
    system.set_initial("trailer", "psi", braking["psi_0"])
    return system


def test_braking_with_the_speed_driven_libcosim_needs_hitch_loads_and_converges_with_it_at_order_1():
    braking = reference()["braking"]
    u, psi_0, t_end, want = braking["u"], braking["psi_0"], braking["t"], braking["monolithic"]
    # Held over a step, the longitudinal loop's gain is m_trailer / m = 2000 / 1730: it diverges within a second.
    reached, t, *_ = libcosim(1e-3, t_end, 0, u, psi_0, braking["X_t"])
    assert not reached and t < 1.0, t
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        reached, _, phi, psi, _ = libcosim(h, t_end, 1, u, psi_0, braking["X_t"])
        assert reached
        errors.append(max(abs(phi - want[2]), abs(psi - want[4])))
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert all(abs(o - 1.0) < 0.1 for o in orders), (errors, orders)
    # The own master delaying the loop too: not to rounding as with the speed held, but apart by a first-order
    # difference of the start (it halves with the step: 4.0e-6, 2.0e-6, 1.0e-6 rad in phi at 4, 2, 1 ms; the
    # masters start the delayed loop differently), a tenth of the scheme's error against the monolithic model.
    own = braking["own_master_1ms"]["Jacobi, held, loop delayed"]
    assert abs(phi - own[2]) < 2e-6 and abs(psi - own[4]) < 2e-6, (phi, psi, own)


def test_braking_with_the_loads_following_libcosim_converges_at_order_1_and_is_the_own_master_s_delayed_jacobi():
    # The trailer's own loads, its nose load through F_hz on the car's hitch, the car's axle loads: each FMU takes
    # its loads at a communication point and holds them over the step, first order in every scheme; the loads
    # move the trailer's yaw at 3 s by 1.2e-3 rad, more than ten times the error at 1 ms.
    braking = reference()["braking_loads"]
    u, psi_0, t_end, want = braking["u"], braking["psi_0"], braking["t"], braking["monolithic"]
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        reached, _, phi, psi, _ = libcosim(h, t_end, 1, u, psi_0, braking["X_t"], loads=True)
        assert reached
        errors.append(max(abs(phi - want[2]), abs(psi - want[4])))
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert all(abs(o - 1.0) < 0.1 for o in orders), (errors, orders)
    moved = abs(braking["held_loads"][4] - want[4])
    assert errors[-1] < 0.1 * moved, (errors, moved)
    own = braking["own_master_1ms"]["Jacobi, held, loop delayed"]
    assert abs(phi - own[2]) < 0.05 * errors[-1] and abs(psi - own[4]) < 0.05 * errors[-1], (phi, psi, own)


@pytest.mark.parametrize("run", [0, 1], ids=["accelerating through", "braking through"])
def test_through_the_snaking_speed_libcosim_converges_to_the_driven_model_at_order_1(run):
    # The reference's "through_the_snaking_speed" runs (tests/car_trailer.rs): from 0.95 u_crit at 2 m/s^2, and
    # from 1.05 u_crit at -1.1 m/s^2, the trailer turned by 0.01 rad, for 3 s with the traction M u'.
    # Accelerating, the errors are small (4.8e-6 rad at 4 ms: a first-order term and a higher one of like size,
    # the orders 0.61, 0.84, 0.92 from 4 to 0.5 ms in psi), so the steps are halved once more.
    through = reference()["through_the_snaking_speed"][run]
    want = through["monolithic"]
    errors = []
    for h in (2e-3, 1e-3, 5e-4):
        reached, _, phi, psi, _ = libcosim(h, through["t"], 1, through["u"], through["psi_0"], through["X_t"])
        assert reached
        errors.append(max(abs(phi - want[2]), abs(psi - want[4])))
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert all(abs(o - 1.0) < 0.2 for o in orders), (errors, orders)


@pytest.mark.parametrize("scheme, order", [(Scheme("jacobi", True, True), 2.0), (HELD_DELAYED, 1.0)])
def test_braking_with_the_speed_driven_the_package_s_master_converges_at_each_scheme_s_order(scheme, order):
    braking = reference()["braking"]
    t_end, want = braking["t"], braking["monolithic"]
    errors = []
    for h in (4e-3, 2e-3, 1e-3):
        with Master(braking_system(), scheme) as master:
            probes = [master.probe("car", "phi"), master.probe("trailer", "psi")]
            master.run(t_end, h)
            got = [master.value(p) for p in probes]
        errors.append(max(abs(got[0] - want[2]), abs(got[1] - want[4])))
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert all(abs(o - order) < 0.25 for o in orders), (errors, orders)
    name = "Jacobi, extrapolated, loop solved" if order == 2.0 else "Jacobi, held, loop delayed"
    own = braking["own_master_1ms"][name]
    assert abs(got[0] - own[2]) < 1e-9 and abs(got[1] - own[4]) < 1e-9, (got, own)
