"""Shimmy maps: parameter sweeps of the CasterWheel FMU, with fmpy as the importer, distributed with Dask.

    python sweep/shimmy_sweep.py FMU --out DIR [--scheduler tcp://host:port] [--grid FILE] [--workers N]
                                 [--reference JSON] [--stop-after N]

Each grid point is one run from psi = 0.01 rad, long enough to settle (see `settle`), and gives max|psi| on the
settled motion (0 where the straight line is stable), the period and whether the run settled. The results go
to DIR/points.jsonl as they arrive, one line a point, so a rerun into the same DIR skips the points already
done and an interrupted sweep loses nothing. At the end DIR/shimmy_map.csv, DIR/shimmy_map.parquet and
DIR/shimmy_map.png are written from all the points.

Each Dask worker unpacks the FMU once (its bytes are scattered to the workers, so a remote cluster needs no
shared file system) and reuses one instance, with fmi2Reset between runs: the run of one point is
`shimmy_point.py`, which is uploaded to the workers.
"""

import argparse
import csv
import itertools
import json
import math
import os
import pathlib
import sys
import time

import shimmy_point
from shimmy_point import run_point, run_points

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


def load_done(jsonl):
    done = {}
    if jsonl.exists():
        with open(jsonl) as f:
            for line in f:
                line = line.strip()
                if line:
                    record = json.loads(line)
                    # A point judged by another version of the rule (or before it had one) is run again.
                    if record.get("rule") == shimmy_point.RULE:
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


BATCHES_PER_WORKER = 8


def batches(todo, workers):
    """The points in batches, one Dask task each, BATCHES_PER_WORKER a worker: the scheduler's and the client's
    cost per task is paid a few dozen times instead of once a point, and the batches still even out between the
    workers. A batch takes every len(batches)-th point, so that each holds its share of the grid's slow corners."""
    count = min(len(todo), workers * BATCHES_PER_WORKER)
    return [todo[i::count] for i in range(count)]


def run_distributed(fmu_bytes, todo, keep, scheduler, workers):
    from dask.distributed import Client, LocalCluster, as_completed
    from distributed.diagnostics.plugin import UploadFile

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count(), threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
    else:
        client = Client(scheduler)
    try:
        # The workers import the point's module by name, uploaded from here: no shared file system or PYTHONPATH
        # needed. A local cluster's scheduler runs in this process, which imports it already; a remote one gets
        # it too.
        if cluster is None:
            client.upload_file(shimmy_point.__file__)
        else:
            client.register_plugin(UploadFile(shimmy_point.__file__))
        shared = client.scatter(fmu_bytes, broadcast=True)
        workers = max(len(client.scheduler_info()["workers"]), 1)
        futures = {
            client.submit(run_points, shared, batch, pure=False): batch for batch in batches(todo, workers)
        }
        n = 0
        for future in as_completed(futures):
            for point, record in zip(futures[future], future.result()):
                keep(n, point, record)
                n += 1
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


COLUMNS = ["max_psi", "period", "settled", "status", "reason", "t_end", "run_s", "overhead_s", "instance", "instance_run", "rule"]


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


LABELS = {
    "V": "towing speed V, m/s",
    "l": "caster length l, m",
    "l_C": "distance l_C of the centre of gravity, m",
    "d_t": "torsional damping d_t at the king pin, N m s/rad",
    "k_t": "torsional stiffness k_t at the king pin, N m/rad",
    "sigma": "relaxation length sigma, m",
    "a": "half contact length a, m",
    "m": "mass m, kg",
    "J_C": "moment of inertia J_C, kg m2",
}


def plane(points):
    """The two parameters the grid varies, V across where it is one of them; None unless exactly two vary (a tied
    parameter follows its source and does not count)."""
    varying = [n for n in points[0] if len({p[n] for p in points}) > 1]
    # Of names that always agree (l and l_C), the first in the grid's order.
    free, seen = [], []
    for n in varying:
        if not any(all(q[n] == q[m] for q in points) for m in seen):
            free.append(n)
        seen.append(n)
    if len(free) != 2:
        return None
    return tuple(sorted(free, key=lambda n: n != "V"))


def draw_map(records, out, reference):
    """The amplitude over the grid's plane; over the (V, l) plane with the closed-form Hopf boundary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    xname, yname = plane([r["point"] for r in records])
    xs = sorted({r["point"][xname] for r in records})
    ys = sorted({r["point"][yname] for r in records})
    amp = np.full((len(ys), len(xs)), np.nan)
    for r in records:
        amp[ys.index(r["point"][yname]), xs.index(r["point"][xname])] = r["max_psi"]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    edges = lambda x: np.concatenate(([x[0] - (x[1] - x[0]) / 2], (np.array(x[1:]) + x[:-1]) / 2, [x[-1] + (x[-1] - x[-2]) / 2]))
    mesh = ax.pcolormesh(edges(xs), edges(ys), np.degrees(amp), cmap="magma_r", shading="flat")
    fig.colorbar(mesh, ax=ax, label="max |psi| on the settled motion, deg")
    failed = [r for r in records if r["status"] != "ok"]
    unsettled = [r for r in records if r["status"] == "ok" and not r["settled"]]
    at = lambda rs, n: [r["point"][n] for r in rs]
    if failed:
        ax.plot(at(failed, xname), at(failed, yname), "bx", ms=2, mew=0.6, label="failed (Discard: the blow-up, or rolling backwards)")
    if unsettled:
        ax.plot(at(unsettled, xname), at(unsettled, yname), "c+", ms=4, label=f"not settled in {shimmy_point.T_MAX:.0f} s")
    if reference and (xname, yname) == ("V", "l"):
        for i, b in enumerate(boundary_branches(reference)):
            v, l = zip(*b)
            ax.plot(v, l, "-", color="#1f77b4", lw=1.6, label="Hopf boundary (closed form)" if i == 0 else None)
        ax.axhline(0.069, color="grey", lw=0.6, ls=":")
    ax.set_xlim(edges(xs)[0], edges(xs)[-1])
    ax.set_ylim(edges(ys)[0], edges(ys)[-1])
    ax.set_xlabel(LABELS.get(xname, xname))
    tied = [n for n in records[0]["point"] if n != yname and all(r["point"][n] == r["point"][yname] for r in records)]
    ax.set_ylabel(LABELS.get(yname, yname) + "".join(f" (= {n})" for n in tied))
    ax.set_title(f"Shimmy amplitude: {len(records)} FMU runs from psi = 0.01 rad")
    if failed or unsettled or reference:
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
        drawn = plane(points) is not None
        if drawn:
            draw_map(records, args.out, reference)
        print(f"wrote {args.out}/shimmy_map.csv, .parquet" + (", .png" if drawn else ""))
    else:
        print(f"{len(points) - len(records)} points to go: run again into {args.out} to finish")


if __name__ == "__main__":
    main()
