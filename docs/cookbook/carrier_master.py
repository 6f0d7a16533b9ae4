"""A master of your own in Python that drives the king pin: the six carrier inputs (V, V_y along the ground axes,
a_x, a_y, the carrier's yaw theta and its rate) set before each step. Here the carrier tows straight along a
heading `heading`; any motion works the same way, with the accelerations and yaw rate that belong to it."""

import math

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from _paths import CASTER_FMU


def carrier(t, speed, heading):
    """The carrier's motion at time t: constant speed along a fixed heading."""
    return dict(V=speed * math.cos(heading), V_y=speed * math.sin(heading), a_x=0.0, a_y=0.0,
                theta=heading, theta_dot=0.0)


def main(fmu=CASTER_FMU, heading=0.3, psi_rel0=0.01, stop=5.0, step=1e-3):
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="CasterWheel",
                      instanceName="caster")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    u = carrier(0.0, 1.0, heading)
    # psi is the yaw in ground axes: the caster starts psi_rel0 off the carrier's heading.
    start = dict(u, psi=heading + psi_rel0)
    slave.setReal([vr[n] for n in start], list(start.values()))
    slave.exitInitializationMode()
    rows, t = [], 0.0
    for k in range(int(round(stop / step))):
        u = carrier(t, 1.0, heading)
        slave.setReal([vr[n] for n in u], list(u.values()))
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        t = (k + 1) * step
        rows.append((t, *slave.getReal([vr["psi_rel"], vr["F_x"], vr["F_y"]])))
    slave.terminate()
    slave.freeInstance()
    print(f"t = {t:.3f} s: psi_rel = {rows[-1][1]:.6f} rad, loads on the carrier F_x = {rows[-1][2]:.3f} N, "
          f"F_y = {rows[-1][3]:.3f} N")
    return rows


if __name__ == "__main__":
    main()
