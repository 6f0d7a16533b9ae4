"""Manoeuvres with the car's speed driven (docs/car-trailer.md, "Speed that changes"): the Car FMU's `drive` = 1
takes a traction force X_t, and a driver holding a speed profile is a controller on the master's side, as on a
rig: X_t = M (u_ref' + k (u_ref - u)) with M the car's and the trailer's mass, set at each communication point
from the car's `speed` there (systems::car_trailer::drive's `Traction::Track`, whose controller is continuous:
the sampled one is first order in the step).

With `loads=True` the axle loads follow the motion: the trailer's `own_loads` = 1, its nose load `F_hz` on the
car's hitch, the car's `axle_loads` = 1 (the bundled files connect `F_hz` and give each tyre at its static load).
"""

from __future__ import annotations

from dataclasses import dataclass

from .iso9815 import SOLVED, smootherstep, straight
from .master import Master, Scheme
from .system import System


def speed_reference(u0: float, start: float, rate: float, to: float, t: float) -> tuple:
    """(u_ref, u_ref') at time t: u0 until `start`, then changing at `rate` until it reaches `to`, then held
    (`Traction::Track`'s reference)."""
    if rate == 0.0 or t < start:
        return u0, 0.0
    reached = start + (to - u0) / rate
    if t < reached:
        return u0 + rate * (t - start), rate
    return to, 0.0


def driven(system: System, speed: float, loads: bool = False) -> System:
    """`system` from straight running at `speed` with the car's speed a state driven by X_t (and the trailer's loads
    followed in the car's step, which the longitudinal loop needs: its gain held over a step is m_trailer / m), the
    axle loads following where `loads`."""
    overrides = {"car": {"drive": 1, "hitch_loads": 1}}
    if loads:
        overrides["car"]["axle_loads"] = 1
        overrides["trailer"] = {"own_loads": 1}
    return straight(system, speed).with_initial(overrides)


@dataclass
class TurnBraking:
    """Braking in a steady turn: the car's largest yaw rate after the braking starts (rad/s), and at the end the
    car's heading phi, the articulation psi_rel (rad), the yaw rate r (rad/s) and the speed (m/s)."""

    peak_yaw_rate: float
    phi: float
    psi_rel: float
    r: float
    speed: float


def braking_in_a_turn(system: System, speed: float, steer: float, brake_at: float, deceleration: float,
                      to_speed: float, t_end: float, ramp: float = 2.0, gain: float = 1.0, h: float = 1e-3,
                      loads: bool = False, scheme: Scheme = SOLVED) -> TurnBraking:
    """From straight running at `speed`, the steer brought to `steer` (delta, rad) over `ramp` seconds
    (`smootherstep`) and held; at `brake_at` the speed profile falls at `deceleration` (m/s^2) to `to_speed`, the
    driver's controller of gain `gain` (1/s) following it, to `t_end`."""
    with Master(driven(system, speed, loads), scheme) as master:
        delta, traction = master.probe("car", "delta"), master.probe("car", "X_t")
        u, r, phi, articulation = (master.probe(*p) for p in [("car", "speed"), ("car", "r"), ("car", "phi"),
                                                              ("trailer", "psi_rel")])
        mass = master.value(master.probe("car", "m")) + master.value(master.probe("trailer", "m"))
        peak = 0.0
        for k in range(int(round(t_end / h))):
            t = k * h
            u_ref, u_ref_rate = speed_reference(speed, brake_at, -deceleration, to_speed, t)
            master.set_input(delta, *smootherstep(steer, ramp, t))
            master.set_input(traction, mass * (u_ref_rate + gain * (u_ref - master.value(u))))
            master.advance_to((k + 1) * h)
            if master.time > brake_at:
                peak = max(peak, abs(master.value(r)))
        return TurnBraking(peak, master.value(phi), master.value(articulation), master.value(r), master.value(u))
