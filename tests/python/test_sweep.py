"""The shimmy-map sweep (sweep/shimmy_sweep.py): a small grid through a Dask LocalCluster that the test starts
gives the serial path's numbers; the amplitudes at Table 1's l = 0.069 m are the limit-cycle branch's (shooting
with Floquet multipliers, `caster_wheel::analysis::periodic`, written by examples/sweep_reference.rs); a rerun
after an interruption finishes the map without recomputing what was done; a blow-up is recorded with its
reason."""

import csv
import json
import math
import os
import pathlib
import re
import sys

import pyarrow.parquet as pq

import shimmy_sweep  # on the path through conftest.py
from packaged import CASTER_FMU as FMU, SWEEP_REFERENCE as REFERENCE

# Three speeds on the shimmy branch at Table 1's l, one point inside the band at another l, and one with a
# negative caster length, where the straight line diverges and the run ends in the blow-up.
GRID = {"V": [0.5, 1.0, 1.5], "l": [0.03, 0.069], "tie": {"l_C": "l"}}
POINTS = shimmy_sweep.grid_points(GRID) + [{"V": 1.0, "l": -0.04, "l_C": -0.04}]


def verdicts(records):
    return [(r["point"], r["max_psi"], r["period"], r["settled"], r["status"]) for r in records]


def same(a, b):
    return all(
        pa == pb and (sa == sb or (math.isnan(sa) and math.isnan(sb))) and (ta == tb or (math.isnan(ta) and math.isnan(tb)))
        and xa == xb and ua == ub
        for (pa, sa, ta, xa, ua), (pb, sb, tb, xb, ub) in zip(a, b)
    ) and len(a) == len(b)


def test_a_local_cluster_gives_the_serial_numbers(tmp_path):
    serial, ran_serial, _ = shimmy_sweep.sweep(FMU, POINTS, tmp_path / "serial", serial=True)
    dask, ran_dask, _ = shimmy_sweep.sweep(FMU, POINTS, tmp_path / "dask", workers=2)
    assert ran_serial == ran_dask == len(POINTS)
    # The same FMU and the same inputs: bit for bit, whichever worker and in whatever order.
    assert same(verdicts(serial), verdicts(dask)), (verdicts(serial), verdicts(dask))
    assert [r["status"] for r in serial].count("failed") == 1
    # Each worker unpacked the FMU once and reused its instance (fmi2Reset between runs).
    instances = {r["instance"] for r in dask}
    assert len(instances) <= 2
    assert sorted(r["instance_run"] for r in dask if r["instance"] == min(instances))[-1] > 1


def limit_cycles():
    """The shooting branch at the speeds `cargo xtask test` asked for, by speed (to 1e-9 m/s)."""
    with open(REFERENCE) as f:
        return {round(c["V"], 9): c for c in json.load(f)["limit_cycles"]}


def test_at_every_default_grid_speed_on_the_branch_the_map_is_the_shooting_orbit(tmp_path):
    # Every point of the default map at Table 1's l with V from 0.3 to 1.5 m/s (49 speeds): the settled
    # amplitude and period, judged on the FMU's monitors, are those of the periodic orbit computed by shooting at
    # exactly that speed (measured: 1.25e-5 relative and 2.5e-7 s at worst).
    points = [p for p in shimmy_sweep.grid_points(shimmy_sweep.DEFAULT_GRID) if p["l"] == 0.069 and 0.3 <= p["V"] <= 1.5 + 1e-9]
    cycles = limit_cycles()
    assert len(points) == 49
    records, _, _ = shimmy_sweep.sweep(FMU, points, tmp_path, serial=True)
    for r in records:
        c = cycles[round(r["point"]["V"], 9)]
        assert r["settled"] and c["stable"], (r, c)
        assert abs(r["max_psi"] / c["max_psi"] - 1.0) <= 5e-5, (r, c)
        assert abs(r["period"] - c["period"]) <= 1e-6, (r, c)


def test_the_amplitudes_at_table_1_s_caster_length_are_the_limit_cycle_branch(tmp_path):
    cycles = limit_cycles()
    points = [p for p in POINTS if p["l"] == 0.069]
    records, _, _ = shimmy_sweep.sweep(FMU, points, tmp_path, serial=True)
    assert len(records) == 3
    for r in records:
        c = cycles[round(r["point"]["V"], 9)]
        assert r["settled"], r
        assert abs(r["max_psi"] - c["max_psi"]) < 1e-3, (r, c)
        assert abs(r["period"] - c["period"]) < 1e-3, (r, c)


def test_a_rerun_after_an_interruption_finishes_without_recomputing(tmp_path):
    first, ran, _ = shimmy_sweep.sweep(FMU, POINTS, tmp_path, serial=True, stop_after=3)
    assert ran == 3 and len(first) == 3
    before = (tmp_path / "points.jsonl").read_text().splitlines()
    rest, ran, _ = shimmy_sweep.sweep(FMU, POINTS, tmp_path, workers=2)
    assert ran == len(POINTS) - 3
    after = (tmp_path / "points.jsonl").read_text().splitlines()
    # The first three lines are untouched, each point is there once.
    assert after[:3] == before
    assert len(after) == len(POINTS)
    assert len({shimmy_sweep.key(json.loads(l)["point"]) for l in after}) == len(POINTS)
    # A rerun with nothing left runs nothing.
    _, ran, _ = shimmy_sweep.sweep(FMU, POINTS, tmp_path, serial=True)
    assert ran == 0
    whole, _, _ = shimmy_sweep.sweep(FMU, POINTS, tmp_path / "whole", serial=True)
    assert same(verdicts(rest), verdicts(whole))


def test_the_tables_hold_every_point_and_a_failure_says_why(tmp_path):
    records, _, _ = shimmy_sweep.sweep(FMU, POINTS, tmp_path, serial=True)
    shimmy_sweep.write_table(records, tmp_path)
    with open(tmp_path / "shimmy_map.csv") as f:
        rows = list(csv.DictReader(f))
    assert {"V", "l", "max_psi", "period", "settled"} <= set(rows[0])
    assert len(rows) == len(POINTS)
    table = pq.read_table(tmp_path / "shimmy_map.parquet").to_pydict()
    assert table["V"] == [float(r["V"]) for r in rows]
    assert table["max_psi"][:3] == [float(r["max_psi"]) for r in rows[:3]]
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1 and float(failed[0]["l"]) == -0.04
    assert "Discard" in failed[0]["reason"] or "discard" in failed[0]["reason"], failed[0]["reason"]
    # Its time is where the FMU says the run stopped (fmi2LastSuccessfulTime), the time its message names.
    named = re.search(r"at t = ([0-9.eE+-]+)", failed[0]["reason"])
    assert named, failed[0]["reason"]
    assert 0.0 < float(failed[0]["t_end"]) == float(named.group(1)), (failed[0]["t_end"], failed[0]["reason"])
    # Inside the unstable band the wheel shimmies; outside it (V = 1.5 m/s at l = 0.03 m, above the upper Hopf
    # speed there) the straight line is stable and the map has a settled zero.
    amplitude = {(float(r["V"]), float(r["l"])): float(r["max_psi"]) for r in rows if r["status"] == "ok"}
    assert amplitude[(1.0, 0.069)] > 0.5
    assert amplitude[(1.5, 0.03)] == 0.0


def test_an_existing_cluster_gets_the_module_and_the_fmu_it_is_sent(tmp_path):
    # A scheduler and a worker of their own, started as a user would (`dask scheduler`, `dask worker`) from an
    # empty directory and without this project on any path: the sweep's module must arrive by upload and the FMU
    # by scatter, as on a remote cluster.
    import subprocess
    import time

    dask = str(pathlib.Path(sys.executable).with_name("dask"))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    address_file = tmp_path / "scheduler.json"
    cwd = tmp_path / "elsewhere"
    cwd.mkdir()
    quiet = dict(cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    scheduler = subprocess.Popen(
        [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(address_file)],
        **quiet,
    )
    worker = None
    try:
        for _ in range(200):
            if address_file.exists() and address_file.read_text().strip():
                break
            time.sleep(0.05)
        address = json.loads(address_file.read_text())["address"]
        worker = subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard"], **quiet)
        records, ran, _ = shimmy_sweep.sweep(FMU, POINTS[:3], tmp_path / "remote", scheduler=address)
    finally:
        for p in (worker, scheduler):
            if p is not None:
                p.terminate()
                p.wait(timeout=20)
    serial, _, _ = shimmy_sweep.sweep(FMU, POINTS[:3], tmp_path / "serial", serial=True)
    assert ran == 3
    assert same(verdicts(records), verdicts(serial))
    assert len({r["instance"] for r in records}) == 1
