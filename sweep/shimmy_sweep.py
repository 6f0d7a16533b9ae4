"""Shimmy maps: parameter sweeps of the CasterWheel FMU, with fmpy as the importer, distributed with Dask.

    python sweep/shimmy_sweep.py FMU --out DIR [--scheduler tcp://host:port] [--grid FILE] [--workers N]
                                 [--reference JSON] [--stop-after N]

Each grid point is one run from psi = 0.01 rad, long enough to settle (see `settle`), and gives max|psi| on the
settled motion (0 where the straight line is stable), the period and whether the run settled. The results go
to DIR/points.jsonl as they arrive, one line a point, so a rerun into the same DIR skips the points already
done and an interrupted sweep loses nothing. At the end DIR/shimmy_map.csv, DIR/shimmy_map.parquet and
DIR/shimmy_map.png are written from all the points.

Each Dask worker unpacks the FMU once (its bytes are scattered to the workers, so a remote cluster needs no
shared file system) and reuses one instance, with fmi2Reset between runs.
"""

import argparse
import csv
import hashlib
import itertools
import json
import math
import os
import pathlib
import sys
import tempfile
import time

# The settling rule (docs/sweeps.md, "One run, and when it has settled").
STEP = 0.01  # communication step, s: the extrema are refined by a parabola through three samples
CHECK_EVERY = 100  # steps between checks of the rule
T_MIN = 10.0  # s simulated before any verdict
T_MAX = 400.0  # s: a run that has not settled by then is recorded as not settled
DECAYED = 1e-7  # rad: max|psi| over the last 2 s below this is the straight line (max_psi = 0)
SETTLED = 1e-5  # relative change of the extrema over the last two periods that counts as a steady cycle

DEFAULT_GRID = {
    "V": {"from": 0.05, "to": 2.0, "step": 0.025},
    "l": {"from": -0.05, "to": 0.30, "step": 0.00625, "include": [0.069]},
    "tie": {"l_C": "l"},
}


def axis(spec):
    """The values of one grid axis: a list, or {from, to, step} with optional extra values to include."""
    if isinstance(spec, list):
        return sorted(float(v) for v in spec)
    n = int(round((spec["to"] - spec["from"]) / spec["step"]))
    values = {round(spec["from"] + k * spec["step"], 12) for k in range(n + 1)}
    values.update(float(v) for v in spec.get("include", []))
    return sorted(values)


def grid_points(grid):
    """Every combination of the axes, as dicts of FMU parameter names to values; `tie` copies one to another."""
    names = [n for n in grid if n not in ("tie", "fixed")]
    axes = [axis(grid[n]) for n in names]
    points = []
    for values in itertools.product(*axes):
        point = dict(zip(names, values))
        for target, source in grid.get("tie", {}).items():
            point[target] = point[source]
        point.update(grid.get("fixed", {}))
        points.append(point)
    return points


def key(point):
    return tuple(sorted((k, round(float(v), 12)) for k, v in point.items()))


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


def load_done(jsonl):
    done = {}
    if jsonl.exists():
        with open(jsonl) as f:
            for line in f:
                line = line.strip()
                if line:
                    record = json.loads(line)
                    done[key(record["point"])] = record
    return done


_SHOWN = {"at": 0.0, "tenth": -1}


def _progress(done, total, started):
    """A progress bar on a terminal (redrawn at most 5 times a second), a line every tenth elsewhere."""
    now = time.perf_counter()
    rate = done / max(now - started, 1e-9)
    eta = (total - done) / rate if rate > 0 else math.inf
    width = 40
    filled = int(width * done / max(total, 1))
    text = f"[{'#' * filled}{'.' * (width - filled)}] {done}/{total}  {rate:.1f} runs/s  eta {eta:.0f} s"
    if sys.stderr.isatty():
        if now - _SHOWN["at"] >= 0.2 or done == total:
            _SHOWN["at"] = now
            sys.stderr.write("\r" + text + " ")
            sys.stderr.flush()
    elif done * 10 // max(total, 1) != _SHOWN["tenth"]:
        _SHOWN["tenth"] = done * 10 // max(total, 1)
        sys.stderr.write(text + "\n")
        sys.stderr.flush()


def sweep(fmu, points, out, scheduler=None, workers=None, stop_after=None, serial=False):
    """Runs the points not yet in out/points.jsonl; returns all the records (old and new), in grid order."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jsonl = out / "points.jsonl"
    done = load_done(jsonl)
    todo = [p for p in points if key(p) not in done]
    if stop_after is not None:
        todo = todo[:stop_after]
    fmu_bytes = pathlib.Path(fmu).read_bytes()
    started = time.perf_counter()
    with open(jsonl, "a") as f:

        def keep(i, point, record):
            record = {"point": point, **{k: v for k, v in record.items() if k not in point}}
            f.write(json.dumps(record) + "\n")
            f.flush()
            done[key(point)] = record
            _progress(i + 1, len(todo), started)

        if serial:
            for i, point in enumerate(todo):
                keep(i, point, run_point(fmu_bytes, point))
        elif todo:
            run_distributed(fmu_bytes, todo, keep, scheduler, workers)
    if todo and sys.stderr.isatty():
        sys.stderr.write("\n")
    elapsed = time.perf_counter() - started
    records = [done[key(p)] for p in points if key(p) in done]
    return records, len(todo), elapsed


def run_distributed(fmu_bytes, todo, keep, scheduler, workers):
    from dask.distributed import Client, LocalCluster, as_completed

    here = str(pathlib.Path(__file__).resolve().parent)
    cluster = None
    if scheduler is None:
        # The workers import this module by name.
        os.environ["PYTHONPATH"] = here + os.pathsep + os.environ.get("PYTHONPATH", "")
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    else:
        client = Client(scheduler)
        client.upload_file(__file__)
    try:
        shared = client.scatter(fmu_bytes, broadcast=True)
        futures = {client.submit(run_point, shared, p, pure=False): (i, p) for i, p in enumerate(todo)}
        for n, future in enumerate(as_completed(futures)):
            _, point = futures[future]
            keep(n, point, future.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


COLUMNS = ["max_psi", "period", "settled", "status", "reason", "t_end", "run_s", "overhead_s", "instance", "instance_run"]


def write_table(records, out):
    out = pathlib.Path(out)
    names = list(records[0]["point"]) if records else []
    rows = [[r["point"][n] for n in names] + [r.get(c) for c in COLUMNS] for r in records]
    with open(out / "shimmy_map.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names + COLUMNS)
        w.writerows(rows)
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns = {n: [r["point"][n] for r in records] for n in names}
    for c in COLUMNS:
        columns[c] = [r.get(c) for r in records]
    pq.write_table(pa.table(columns), out / "shimmy_map.parquet")


def boundary_branches(reference):
    """The closed-form boundary as curves: the i-th speed over l while the number of speeds stays the same."""
    branches, current, count = [], [], -1
    for row in reference["boundary"]:
        speeds = row["V"]
        if len(speeds) != count:
            current = [[] for _ in speeds]
            branches.extend(current)
            count = len(speeds)
        for branch, v in zip(current, speeds):
            branch.append((v, row["l"]))
    return [b for b in branches if len(b) > 1]


def draw_map(records, out, reference):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    vs = sorted({r["point"]["V"] for r in records})
    ls = sorted({r["point"]["l"] for r in records})
    amp = np.full((len(ls), len(vs)), np.nan)
    for r in records:
        amp[ls.index(r["point"]["l"]), vs.index(r["point"]["V"])] = r["max_psi"]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    edges = lambda x: np.concatenate(([x[0] - (x[1] - x[0]) / 2], (np.array(x[1:]) + x[:-1]) / 2, [x[-1] + (x[-1] - x[-2]) / 2]))
    mesh = ax.pcolormesh(edges(vs), edges(ls), np.degrees(amp), cmap="magma_r", shading="flat")
    fig.colorbar(mesh, ax=ax, label="max |psi| on the settled motion, deg")
    failed = [r for r in records if r["status"] != "ok"]
    unsettled = [r for r in records if r["status"] == "ok" and not r["settled"]]
    if failed:
        ax.plot([r["point"]["V"] for r in failed], [r["point"]["l"] for r in failed], "bx", ms=2, mew=0.6, label="failed (Discard: the blow-up, or rolling backwards)")
    if unsettled:
        ax.plot([r["point"]["V"] for r in unsettled], [r["point"]["l"] for r in unsettled], "c+", ms=4, label=f"not settled in {T_MAX:.0f} s")
    if reference:
        for i, b in enumerate(boundary_branches(reference)):
            v, l = zip(*b)
            ax.plot(v, l, "-", color="#1f77b4", lw=1.6, label="Hopf boundary (closed form)" if i == 0 else None)
    ax.axhline(0.069, color="grey", lw=0.6, ls=":")
    ax.set_xlim(edges(vs)[0], edges(vs)[-1])
    ax.set_ylim(edges(ls)[0], edges(ls)[-1])
    ax.set_xlabel("towing speed V, m/s")
    ax.set_ylabel("caster length l = l_C, m")
    ax.set_title(f"Shimmy amplitude: {len(records)} FMU runs from psi = 0.01 rad")
    ax.legend(fontsize=8, loc="upper right")
    fig.savefig(pathlib.Path(out) / "shimmy_map.png", dpi=130, bbox_inches="tight")
    plt.close(fig)


def summary(records, ran, elapsed):
    ok = [r for r in records if r["status"] == "ok"]
    lines = [f"{len(records)} points ({ran} run now in {elapsed:.1f} s, {ran / max(elapsed, 1e-9):.2f} runs/s)"]
    lines.append(f"  settled {sum(r['settled'] for r in ok)}, not settled {sum(not r['settled'] for r in ok)}, failed {len(records) - len(ok)}")
    if ok:
        run = sum(r["run_s"] for r in ok) / len(ok)
        over = sum(r["overhead_s"] for r in ok) / len(ok)
        lines.append(f"  per run: FMU stepping {run * 1e3:.1f} ms, reset and initialization {over * 1e3:.2f} ms ({over / run:.2%})")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("fmu")
    parser.add_argument("--out", required=True)
    parser.add_argument("--scheduler")
    parser.add_argument("--grid")
    parser.add_argument("--workers", type=int)
    parser.add_argument("--reference")
    parser.add_argument("--stop-after", type=int, help="stop after this many new points (to test resuming)")
    parser.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    args = parser.parse_args(argv)
    grid = DEFAULT_GRID
    if args.grid:
        with open(args.grid) as f:
            grid = json.load(f)
    points = grid_points(grid)
    records, ran, elapsed = sweep(args.fmu, points, args.out, args.scheduler, args.workers, args.stop_after, args.serial)
    print(summary(records, ran, elapsed))
    if len(records) == len(points):
        write_table(records, args.out)
        reference = None
        if args.reference:
            with open(args.reference) as f:
                reference = json.load(f)
        plane = all(len({r["point"][n] for r in records}) > 1 for n in ("V", "l") if n in points[0])
        drawn = {"V", "l"} <= set(points[0]) and plane
        if drawn:
            draw_map(records, args.out, reference)
        print(f"wrote {args.out}/shimmy_map.csv, .parquet" + (", .png" if drawn else ""))
    else:
        print(f"{len(points) - len(records)} points to go: run again into {args.out} to finish")


if __name__ == "__main__":
    # Through the module's own name, so that Dask ships `run_point` to the workers by reference: pickled from
    # `__main__` it would travel by value with a fresh instance cache, and every run would unpack the FMU again.
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    import shimmy_sweep

    shimmy_sweep.main()
