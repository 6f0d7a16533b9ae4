"""The Python contenders of `cargo xtask bench`: FMPy on our FMU (Co-Simulation, and CVode on Model Exchange),
and scipy's solve_ivp (DOP853, LSODA) on the same equations written in Python with event functions.

Usage: python contenders.py CasterWheel.fmu out.json [repeats]
"""

import json
import re
import sys
import time

import numpy as np
from fmpy import simulate_fmu
from scipy.integrate import solve_ivp

SPEEDS = [1.0, 1.6]
COMM_STEPS = [1e-3, 1e-2, 10.0]
TOLERANCES = [1e-6, 1e-8, 1e-10]
STOP = 10.0
STATES = ["psi", "Omega", "qL"]
NOMINAL = np.array([0.1, 1.0, 0.01])

# Paper Table 1.
m, J_C, k_t, d_t, a, sigma = 5.236, 0.164, 0.0, 0.61, 0.04, 0.12
f1, f2, f3 = 1502.64, 4181.35, 3878.44
m1, m2, m3, m4 = 19.78, 165.16, 459.60, 426.30
l, l_C = 0.069, 0.069
J = J_C + m * l_C**2
Q_CRIT = f2 / (3 * f3)
MU_FZ = (f3 * Q_CRIT - f2) * Q_CRIT * Q_CRIT + f1 * Q_CRIT
# Each region: (its sign side, sliding?, lower surface level or None, upper surface level or None).
REGIONS = {-2: (-1, True, None, -Q_CRIT), -1: (-1, False, -Q_CRIT, 0.0), 1: (1, False, 0.0, Q_CRIT),
           2: (1, True, Q_CRIT, None)}
BELOW = {-1: -2, 1: -1, 2: 1}
ABOVE = {-2: -1, -1: 1, 1: 2}


def region_of(q):
    return -2 if q < -Q_CRIT else -1 if q < 0 else 1 if q < Q_CRIT else 2


def rhs(region, V, x):
    psi, omega, q = x
    side, sliding, _, _ = REGIONS[region]
    if sliding:
        F, M = side * MU_FZ, 0.0
    else:
        F = f3 * q**3 - side * f2 * q**2 + f1 * q
        M = side * m4 * q**4 - m3 * q**3 + side * m2 * q**2 - m1 * q
    return [omega, (M - l * F - d_t * omega - k_t * psi) / J,
            V * np.sin(psi) - (a - l) * omega + q / sigma * (q * omega - V * np.cos(psi))]


def scipy_run(method, V, comm, tol):
    x, t = np.array([0.01, 0.0, 0.0]), 0.0
    region = region_of(x[2])
    grid = np.linspace(0.0, STOP, int(round(STOP / comm)) + 1)
    nfev = events = 0
    while t < STOP:
        _, _, lower, upper = REGIONS[region]
        functions, targets = [], []
        for level, direction, beyond in [(lower, -1, BELOW.get(region)), (upper, 1, ABOVE.get(region))]:
            if level is None:
                continue
            g = (lambda lv: lambda _t, y: y[2] - lv)(level)
            g.terminal, g.direction = True, direction
            functions.append(g)
            targets.append(beyond)
        t_eval = grid[grid > t]
        sol = solve_ivp(lambda _t, y: rhs(region, V, y), (t, STOP), x, method=method, rtol=tol, atol=tol * NOMINAL,
                        events=functions, t_eval=t_eval)
        nfev += sol.nfev
        hit = [k for k, te in enumerate(sol.t_events) if len(te)]
        if sol.status == 1 and hit:
            k = hit[0]
            t, x = sol.t_events[k][0], sol.y_events[k][0]
            region = targets[k]
            events += 1
        else:
            t, x = STOP, sol.y[:, -1]
    return x, nfev, events


def fmpy_run(fmu, kind, V, comm, tol, count=False):
    messages = []

    def logger(_env, _name, _status, _category, message):
        messages.append(message.decode(errors="replace").replace("%%", "%"))

    options = dict(fmi_type=kind, stop_time=STOP, output_interval=comm, relative_tolerance=tol,
                   start_values={"V": V}, output=STATES + ["regime"])
    if kind == "ModelExchange":
        options["solver"] = "CVode"
    if count:
        options.update(debug_logging=True, logger=logger)
    r = simulate_fmu(fmu, **options)
    x = np.array([r[s][-1] for s in STATES])
    if not count:
        return x, None, None
    stats = next(m for m in messages if m.startswith("statistics"))
    rhs_evals = int(re.search(r"(\d+) right-hand-side", stats).group(1))
    events = int(np.count_nonzero(np.diff(r["regime"]))) if kind == "ModelExchange" else \
        int(re.search(r"(\d+) events", stats).group(1))
    return x, rhs_evals, events


def timed(repeats, f):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = f()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), result


def main():
    fmu, out = sys.argv[1], sys.argv[2]
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    records = []
    for V in SPEEDS:
        for comm in COMM_STEPS:
            for tol in TOLERANCES:
                for kind, name in [("CoSimulation", "FMPy CS"), ("ModelExchange", "FMPy ME + CVode")]:
                    wall, (x, _, _) = timed(repeats, lambda: fmpy_run(fmu, kind, V, comm, tol))
                    _, rhs_evals, events = fmpy_run(fmu, kind, V, comm, tol, count=True)
                    records.append(dict(contender=name, speed=V, comm_step=comm, tol=tol, wall_s=wall,
                                        rhs_evals=rhs_evals, events=events, final_state=list(x)))
                for method in ["DOP853", "LSODA"]:
                    wall, (x, nfev, events) = timed(repeats, lambda: scipy_run(method, V, comm, tol))
                    records.append(dict(contender=f"scipy {method}", speed=V, comm_step=comm, tol=tol, wall_s=wall,
                                        rhs_evals=int(nfev), events=events, final_state=list(map(float, x))))
                print(f"V = {V}, step {comm}, tol {tol}: done", file=sys.stderr)
    with open(out, "w") as f:
        json.dump({"records": records}, f, indent=1)


if __name__ == "__main__":
    main()
