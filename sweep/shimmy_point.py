"""One point of a shimmy map, on a Dask worker or in the sweep's own process: the FMU unpacked once per process
and one instance reused with fmi2Reset, a run from psi = 0.01 rad until it has settled (docs/sweeps.md, "One
run, and when it has settled"), and its record.

A module of its own, imported by name, so that Dask ships `run_point` to the workers by reference (with the
instance cache the worker already has): `shimmy_sweep.py` uploads this file to a cluster's workers.
"""

import hashlib
import math
import os
import tempfile
import time

# The settling rule (docs/sweeps.md, "One run, and when it has settled").
STEP = 0.01  # communication step, s: the extrema are refined by a parabola through three samples
CHECK_EVERY = 100  # steps between checks of the rule
T_MIN = 10.0  # s simulated before any verdict
T_MAX = 400.0  # s: a run that has not settled by then is recorded as not settled
DECAYED = 1e-7  # rad: max|psi| over the last 2 s below this is the straight line (max_psi = 0)
SETTLED = 1e-5  # relative change of the extrema over the last two periods that counts as a steady cycle


def _extremum(t, p, i, h):
    """The extremum of the parabola through samples i-1, i, i+1: (time, |value|)."""
    a = 0.5 * (p[i - 1] - 2.0 * p[i] + p[i + 1])
    b = 0.5 * (p[i + 1] - p[i - 1])
    if a == 0.0:
        return t[i], abs(p[i])
    s = -b / (2.0 * a)
    return t[i] + s * h, abs(p[i] - b * b / (4.0 * a))


def settle(times, psi, h):
    """The verdict on a run so far: None to go on, or (max_psi, period, settled).

    - Decayed: max|psi| over the last 2 s is below DECAYED: (0, nan, True).
    - A steady cycle: the last five extrema of psi (both signs, refined by a parabola) change by less than
      SETTLED relative to the amplitude from one period to the next: (the larger of the last two, twice the mean
      spacing of the last four, True).
    """
    if times[-1] < T_MIN:
        return None
    if last_two_seconds(psi, h) < DECAYED:
        return 0.0, math.nan, True
    ext = []
    for i in range(max(1, len(psi) - 4 * int(round(4.0 / h))), len(psi) - 1):
        if (psi[i] - psi[i - 1]) * (psi[i + 1] - psi[i]) < 0.0:
            ext.append(_extremum(times, psi, i, h))
    if len(ext) < 6:
        return None
    amp = [a for _, a in ext[-6:]]
    change = max(abs(amp[k] - amp[k - 2]) for k in range(2, 6)) / amp[-1]
    if change > SETTLED:
        return None
    t_ext = [t for t, _ in ext[-5:]]
    period = 2.0 * (t_ext[-1] - t_ext[0]) / (len(t_ext) - 1)
    return max(amp[-2:]), period, True


_INSTANCES = {}
_DIGESTS = {}


def _instance(fmu_bytes):
    """This worker's FMU instance for these FMU bytes: unpacked and instantiated on first use, reset after."""
    from fmpy import calloc, extract, free, read_model_description
    from fmpy.fmi2 import (
        FMU2Slave,
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )

    # Hashed once per bytes object: a worker gets the same scattered object for every run.
    digest = _DIGESTS.get(id(fmu_bytes))
    if digest is None:
        digest = _DIGESTS[id(fmu_bytes)] = hashlib.sha256(fmu_bytes).hexdigest()
    entry = _INSTANCES.get(digest)
    if entry is None:
        folder = tempfile.mkdtemp(prefix="shimmy-sweep-")
        path = os.path.join(folder, "CasterWheel.fmu")
        with open(path, "wb") as f:
            f.write(fmu_bytes)
        md = read_model_description(path)
        slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(path, os.path.join(folder, "unpacked")),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="sweep",
        )
        # The FMU's log lines are the reasons of failed runs. It logs each message as its own format string, with
        # '%' doubled and no arguments.
        messages = []

        def log(_env, _name, _status, _category, message):
            messages.append(message.decode("utf-8", "replace").replace("%%", "%"))

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(log)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        slave.instantiate(callbacks=callbacks)
        entry = {
            "slave": slave,
            "vr": {v.name: v.valueReference for v in md.modelVariables},
            "fresh": True,
            "callbacks": callbacks,
            "messages": messages,
            "id": f"{os.getpid()}-{digest[:12]}",
            "runs": 0,
        }
        _INSTANCES[digest] = entry
    return entry


def run_point(fmu_bytes, point):
    """One run at `point` (FMU parameter names to values); a record with the point, the verdict and the costs."""
    entry = _instance(fmu_bytes)
    start = time.perf_counter()
    slave, vr = entry["slave"], entry["vr"]
    if not entry["fresh"]:
        slave.reset()
    entry["fresh"] = False
    entry["messages"].clear()
    entry["runs"] += 1
    record = dict(point)
    # Which instance ran it, and its how-manieth run: the evidence that workers reuse their instance.
    record["instance"], record["instance_run"] = entry["id"], entry["runs"]
    try:
        names = list(point)
        slave.setReal([vr[n] for n in names], [float(point[n]) for n in names])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        ready = time.perf_counter()
        psi_vr = [vr["psi"]]
        times, psi = [0.0], [slave.getReal(psi_vr)[0]]
        verdict = None
        k = 0
        while verdict is None and times[-1] < T_MAX:
            for _ in range(CHECK_EVERY):
                t = k * STEP
                slave.doStep(currentCommunicationPoint=t, communicationStepSize=(k + 1) * STEP - t)
                k += 1
                times.append(k * STEP)
                psi.append(slave.getReal(psi_vr)[0])
            verdict = settle(times, psi, STEP)
        if verdict is None:
            verdict = (last_two_seconds(psi, STEP), math.nan, False)
        record.update(max_psi=verdict[0], period=verdict[1], settled=verdict[2], status="ok", reason="")
        record["t_end"] = times[-1]
        record["run_s"] = time.perf_counter() - ready
        # fmi2Reset, the parameters and initialization: what a run costs beyond its steps (the unpacking and
        # instantiation happen once per worker, before `start`).
        record["overhead_s"] = ready - start
    except Exception as e:  # a Discard (the blow-up) or an error: recorded with its reason, the instance reset
        reason = entry["messages"][-1] if entry["messages"] else str(e)
        record.update(max_psi=math.nan, period=math.nan, settled=False, status="failed", reason=reason)
        record["t_end"] = last_successful_time(slave)
        record["run_s"] = time.perf_counter() - start
        record["overhead_s"] = math.nan
    try:
        slave.terminate()
    except Exception:
        pass  # an instance in error: fmi2Reset follows anyway
    return record


def last_successful_time(slave):
    """Where a failed run got to: fmi2LastSuccessfulTime after a discarded step (FMI 2.0 §4.2.3), NaN where the run
    failed before it stepped or the FMU cannot say."""
    from fmpy.fmi2 import fmi2LastSuccessfulTime

    try:
        return slave.getRealStatus(fmi2LastSuccessfulTime)
    except Exception:
        return math.nan


def last_two_seconds(psi, h):
    """max|psi| over the last 2 s of samples h apart."""
    return max(abs(x) for x in psi[-int(round(2.0 / h)):])
