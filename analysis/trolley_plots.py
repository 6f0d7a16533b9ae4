"""The trolley's figures (docs/coupling.md, "The trolley"), from what `cargo run --example trolley -- DIR` writes:

    python analysis/trolley_plots.py DIR

- DIR/trolley_limit_cycles.png: psi_1, psi_2 and theta against time at V = 1 m/s, from psi_1 = 0.01 rad and
  from psi_1 = psi_2 = 0.01 rad;
- DIR/trolley_turn.png: the vehicle entering a turn of R = 10 m: H's path with the trolley and its casters drawn
  every second, and the angles against time.
"""

import csv
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The trolley of the example (trolley_physics::Rig::default, the Trolley FMU's start values): pins d behind H at +-w, axle c behind H.
D, W, C, TRAIL = 1.6, 0.3, 0.8, 0.1


def columns(path, key=None):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    groups = {}
    for r in rows:
        groups.setdefault(r.get(key) if key else None, []).append(r)
    return {g: {c: [float(r[c]) for r in rs] for c in rs[0] if c != key} for g, rs in groups.items()}


def limit_cycles(out):
    runs = columns(out / "trolley_limit_cycles.csv", key="start")
    titles = {"psi_1": "from psi_1 = 0.01 rad, psi_2 = 0", "both": "from psi_1 = psi_2 = 0.01 rad (in phase)"}
    fig, axes = plt.subplots(2, 1, figsize=(11, 7.5), sharex=True)
    for ax, (start, title) in zip(axes, titles.items()):
        r = runs[start]
        ax.plot(r["t"], r["psi_1"], lw=0.6, color="#1f77b4", label="psi_1 (caster at +w)")
        ax.plot(r["t"], r["psi_2"], lw=0.6, color="#ff7f0e", alpha=0.8, label="psi_2 (caster at -w)")
        ax.plot(r["t"], [100 * x for x in r["theta"]], lw=0.8, color="#2ca02c", label="100 x theta (trolley)")
        ax.set_title(title, fontsize=11)
        ax.set_ylabel("rad")
        ax.set_ylim(-0.8, 0.8)
        ax.legend(fontsize=8, loc="lower right", ncol=3)
    axes[-1].set_xlabel("t, s")
    fig.suptitle("Two casters on a towed trolley, V = 1 m/s: both starts end on the anti-phase cycle", fontsize=12)
    fig.tight_layout()
    fig.savefig(out / "trolley_limit_cycles.png", dpi=110)
    plt.close(fig)


def turn(out):
    r = columns(out / "trolley_turn.csv")[None]
    fig, (path_ax, angle_ax) = plt.subplots(1, 2, figsize=(13, 5.5), gridspec_kw={"width_ratios": [1.2, 1]})
    path_ax.plot(r["x_H"], r["y_H"], color="grey", lw=1, label="path of the drawbar eye H")
    for k in range(0, len(r["t"]), 300):
        x, y, th = r["x_H"][k], r["y_H"][k], r["theta"][k]
        tb, nb = (math.cos(th), math.sin(th)), (-math.sin(th), math.cos(th))
        at = lambda a, b: (x + a * tb[0] + b * nb[0], y + a * tb[1] + b * nb[1])
        frame = [at(0, 0), at(-D, 0), at(-D, W), at(-D, -W), at(-D, 0)]
        path_ax.plot([p[0] for p in frame], [p[1] for p in frame], color="#2ca02c", lw=1.2)
        axle = [at(-C, 0.35), at(-C, -0.35)]
        path_ax.plot([p[0] for p in axle], [p[1] for p in axle], color="black", lw=2)
        for w, psi, colour in [(W, r["psi_1"][k], "#1f77b4"), (-W, r["psi_2"][k], "#ff7f0e")]:
            px, py = at(-D, w)
            path_ax.plot([px, px - 3 * TRAIL * math.cos(psi)], [py, py - 3 * TRAIL * math.sin(psi)], color=colour, lw=2)
    path_ax.set_aspect("equal")
    path_ax.set_xlabel("x, m")
    path_ax.set_ylabel("y, m")
    path_ax.set_title("every 3 s: the trolley (green), its axle, the casters (3x their trail)", fontsize=10)
    path_ax.legend(fontsize=8, loc="upper left")
    angle_ax.plot(r["t"], [p - t for p, t in zip(r["psi_1"], r["theta"])], lw=0.8, label="psi_1 - theta")
    angle_ax.plot(r["t"], [p - t for p, t in zip(r["psi_2"], r["theta"])], lw=0.8, label="psi_2 - theta")
    angle_ax.plot(r["t"], r["theta"], lw=1.2, color="#2ca02c", label="theta (the trolley's yaw)")
    angle_ax.set_xlabel("t, s")
    angle_ax.set_ylabel("rad")
    angle_ax.legend(fontsize=8)
    angle_ax.set_title("the casters' yaw relative to the trolley, and the trolley's", fontsize=10)
    fig.suptitle("Entering a turn of R = 10 m at V = 1 m/s (yaw rate ramped from 2 s over 2 s)", fontsize=12)
    fig.tight_layout()
    fig.savefig(out / "trolley_turn.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    out = pathlib.Path(sys.argv[1])
    limit_cycles(out)
    turn(out)
    print(f"wrote {out}/trolley_limit_cycles.png, trolley_turn.png")
