"""The package's braking in a turn (casterwheel.manoeuvres) on the bundled car and trailer against the monolithic
model driven by the same speed controller (`cargo run --release --example car_trailer -- target/cosim
--reference`, its "turn_braking" entry): at 16 m/s, the steer brought to 0.04 rad over 2 s, braking at 8 s at
6 m/s^2 to 7 m/s, to 12 s. The controller X_t = M (u_ref' + (u_ref - u)) is sampled at each communication point
and the loads are held over a step, so the run converges at order 1, with the loads held and with them following;
the loads following raise the car's largest yaw rate by a third (the rear axle unloads), far beyond the error.
"""

import json
import math

import pytest

from casterwheel import System
from casterwheel.manoeuvres import braking_in_a_turn, speed_reference
from packaged import CAR_TRAILER_DIR, CAR_TRAILER_REFERENCE


def reference():
    with open(CAR_TRAILER_REFERENCE) as f:
        return json.load(f)["turn_braking"]


def test_the_speed_reference_ramps_from_its_start_to_its_end_and_holds():
    assert speed_reference(16.0, 8.0, -6.0, 7.0, 7.9) == (16.0, 0.0)
    assert speed_reference(16.0, 8.0, -6.0, 7.0, 9.0) == (10.0, -6.0)
    assert speed_reference(16.0, 8.0, -6.0, 7.0, 9.6) == (7.0, 0.0)
    assert speed_reference(16.0, 8.0, 0.0, 16.0, 9.0) == (16.0, 0.0)


@pytest.mark.parametrize("loads", [False, True])
def test_braking_in_a_turn_converges_to_the_monolithic_model_at_order_1(loads):
    ref = reference()
    want = ref["following" if loads else "held"]
    system = System.from_osp(CAR_TRAILER_DIR / "OspSystemStructure.xml")
    errors, last = [], None
    for h in (4e-3, 2e-3, 1e-3):
        last = braking_in_a_turn(system, ref["u"], ref["steer"], ref["brake_at"], ref["deceleration"], ref["to"],
                                 ref["t"], ramp=ref["ramp"], h=h, loads=loads)
        # The speed, the yaw rate at the end and the largest yaw rate: each first order (measured with the loads
        # following at 1 ms: 2.3e-5 m/s, 4.4e-7 rad/s, 1.5e-5 rad/s).
        errors.append([abs(last.speed - want["final"][3]), abs(last.r - want["final"][2]),
                       abs(last.peak_yaw_rate - want["peak_yaw_rate"])])
    for k in range(2 if not loads else 3):
        orders = [math.log2(a[k] / b[k]) for a, b in zip(errors[:-1], errors[1:])]
        assert all(abs(o - 1.0) < 0.15 for o in orders), (k, errors, orders)
    assert abs(last.phi - want["final"][0]) < 1e-4 and abs(last.psi_rel - want["final"][1]) < 1e-6, (last, want)
    if loads:
        held = ref["held"]["peak_yaw_rate"]
        assert last.peak_yaw_rate > 1.3 * held, (last.peak_yaw_rate, held)
        assert errors[-1][2] < 1e-3 * (last.peak_yaw_rate - held), errors
