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

# The settling rule (docs/sweeps.md, "One run, and when it has settled"), judged on the FMU's shimmy monitors: the
# extrema of psi and the amplitude of each complete period, located inside the FMU on its integrator's dense
# output, so that a run is a few dozen steps of 1 s with one read of the monitors after each.
RULE = 2  # the rule's version: records of another are run again
STEP = 1.0  # communication step, s
T_MIN = 10.0  # s simulated before any verdict
T_MAX = 400.0  # s: a run that has not settled by then is recorded as not settled
DECAYED = 1e-7  # rad: |psi| now and at the extrema of the last 2 s below this is the straight line (max_psi = 0)
SETTLED = 1e-6  # |relative change| of the amplitude from one period to the next, twice in a row: a steady cycle
MONITORS = ["psi", "psi_max", "t_psi_max", "psi_min", "t_psi_min", "shimmy_amplitude", "shimmy_period", "shimmy_growth"]


class Verdict:
    """The rule, fed the monitors after each step: `verdict` is None to go on, or (max_psi, period, settled).

    - Decayed: |psi| now and at every extremum of the last 2 s is below DECAYED: (0, nan, True).
    - A steady cycle: the amplitude changed by less than SETTLED from one complete period to the next, at two
      reads in a row that each saw a new period: (the last period's amplitude, its period, True).
    """

    def __init__(self):
        self.periods = 0
        self.calm = 0
        self.verdict = None

    def read(self, t, values, periods):
        psi, psi_max, t_max, psi_min, t_min, amplitude, period, growth = values
        if periods > self.periods:
            # The growth is defined from the second complete period on (0 before).
            self.calm = self.calm + 1 if periods >= 2 and abs(growth) < SETTLED else 0
            self.periods = periods
        if t < T_MIN:
            return None
        # An extremum not located yet shows 0 at the start time, which adds nothing to the largest.
        recent = [abs(psi)] + [abs(p) for p, tp in ((psi_max, t_max), (psi_min, t_min)) if t - tp <= 2.0]
        if max(recent) < DECAYED:
            self.verdict = (0.0, math.nan, True)
        elif self.calm >= 2:
            self.verdict = (amplitude, period, True)
        return self.verdict

    def unsettled(self, values):
        """What a run that did not settle shows: the last complete period's amplitude and period, if any."""
        amplitude, period = values[5], values[6]
        if self.periods == 0:
            # No complete period (the monitors show 0): the angle now, and no period.
            return (abs(values[0]), math.nan, False)
        return (amplitude, period, False)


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
        fmi2Integer,
        fmi2Real,
        fmi2ValueReference,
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
        vr = {v.name: v.valueReference for v in md.modelVariables}
        entry = {
            "slave": slave,
            "vr": vr,
            "reads": (_array(fmi2ValueReference, fmi2Real, [vr[n] for n in MONITORS]),
                      _array(fmi2ValueReference, fmi2Integer, [vr["shimmy_periods"]])),
            "fresh": True,
            "callbacks": callbacks,
            "messages": messages,
            "id": f"{os.getpid()}-{digest[:12]}",
            "runs": 0,
        }
        _INSTANCES[digest] = entry
    return entry


def _array(vr_type, value_type, vrs):
    """Value references as a ctypes array, and an array for their values."""
    return (vr_type * len(vrs))(*vrs), (value_type * len(vrs))()


def run_points(fmu_bytes, points):
    """The runs of several points, one after another on this process's instance: one Dask task, so that the
    scheduler's cost per task is shared by the batch."""
    return [run_point(fmu_bytes, point) for point in points]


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
    record["rule"] = RULE
    # Which instance ran it, and its how-manieth run: the evidence that workers reuse their instance.
    record["instance"], record["instance_run"] = entry["id"], entry["runs"]
    try:
        names = list(point)
        slave.setReal([vr[n] for n in names], [float(point[n]) for n in names])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        ready = time.perf_counter()
        t, verdict, values = _steps(slave, entry["reads"])
        record.update(max_psi=verdict[0], period=verdict[1], settled=verdict[2], status="ok", reason="")
        record["t_end"] = t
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


def _steps(slave, reads):
    """Steps of STEP from 0 until the rule has a verdict or T_MAX: (the time reached, the verdict, the monitors).

    fmpy's own `getReal` builds its ctypes arrays at each call (about 6 us, against the step's 1.5 us), so the
    reads go to its checked fmi2GetReal and fmi2GetInteger with arrays made once per instance. Those raise on a
    status above fmi2Warning, as `doStep` does.
    """
    from fmpy.fmi2 import fmi2True

    (real_vr, reals), (integer_vr, integers) = reads
    do_step, get_real, get_integer, c = slave.fmi2DoStep, slave.fmi2GetReal, slave.fmi2GetInteger, slave.component
    rule = Verdict()
    # The first read is one step before T_MIN: no verdict comes earlier, and the rule needs only the reads from
    # there on (the monitors at a time do not depend on how the run got there), which saves a quarter of a
    # typical run's calls.
    t, k, verdict = 0.0, round(T_MIN / STEP) - 2, None
    while verdict is None and t < T_MAX:
        k += 1
        do_step(c, t, k * STEP - t, fmi2True)
        t = k * STEP
        get_real(c, real_vr, len(reals), reals)
        get_integer(c, integer_vr, 1, integers)
        verdict = rule.read(t, reals, integers[0])
    values = list(reals)
    return t, verdict if verdict is not None else rule.unsettled(values), values


def last_successful_time(slave):
    """Where a failed run got to: fmi2LastSuccessfulTime after a discarded step (FMI 2.0 §4.2.3), NaN where the run
    failed before it stepped or the FMU cannot say."""
    from fmpy.fmi2 import fmi2LastSuccessfulTime

    try:
        return slave.getRealStatus(fmi2LastSuccessfulTime)
    except Exception:
        return math.nan
