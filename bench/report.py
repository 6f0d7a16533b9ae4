"""Merges the Rust and Python records of `cargo xtask bench`, prints one table, and writes it as JSON, as
Markdown and as a work-precision plot (error at t = 10 s against wall time).

Usage: python report.py rust.json python.json out_dir
"""

import json
import os
import platform
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STOP = 10.0


def load(rust_path, python_path):
    with open(rust_path) as f:
        rust = json.load(f)
    with open(python_path) as f:
        python = json.load(f)
    records = rust["records"] + python["records"]
    for r in records:
        ref = rust["references"][format_speed(r["speed"])]["state"]
        r["error_psi"] = abs(r["final_state"][0] - ref[0])
        r["error_max"] = max(abs(a - b) for a, b in zip(r["final_state"], ref))
    return rust, records


def format_speed(v):
    return str(int(v)) if float(v).is_integer() else str(v)


def table(records):
    head = "| contender | V m/s | comm step s | tol | wall ms | × real time | rhs evals | events | psi error rad |"
    rows = [head, "|" + "---|" * 9]
    for r in sorted(records, key=lambda r: (r["speed"], r["comm_step"], r["contender"], r["tol"] or 0)):
        tol = f"{r['tol']:.0e}" if r["tol"] else "—"
        rhs = r["rhs_evals"] if r["rhs_evals"] is not None else "—"
        rows.append(f"| {r['contender']} | {r['speed']:g} | {r['comm_step']:g} | {tol} | {r['wall_s'] * 1e3:.3f} | "
                    f"{STOP / r['wall_s']:,.0f} | {rhs} | {r['events']} | {r['error_psi']:.1e} |")
    return "\n".join(rows)


def targets(rust, records):
    lines = []
    for v in sorted({r["speed"] for r in records}):
        pick = [r for r in records if r["speed"] == v and r["comm_step"] == 1e-3]
        fmu = [r for r in pick if r["contender"] == "FMU via C ABI (Rust)"]
        scipy = [r for r in pick if r["contender"] == "scipy DOP853" and r["error_psi"] <= 1e-8]
        good = [r for r in fmu if r["error_psi"] <= 1e-8]
        if not good:
            lines.append(f"- V = {v}: no FMU run at 1 ms reaches 1e-8 rad")
            continue
        best = min(good, key=lambda r: r["wall_s"])
        lines.append(f"- V = {v} m/s, 1 ms steps, psi error ≤ 1e-8 rad: the FMU through its C ABI (tol {best['tol']:.0e}, "
                     f"error {best['error_psi']:.1e}) runs {STOP / best['wall_s']:,.0f}× faster than real time.")
        if scipy:
            ref = min(scipy, key=lambda r: r["wall_s"])
            match = [r for r in fmu if r["error_psi"] <= ref["error_psi"]]
            same_tol = [r for r in fmu if r["tol"] == ref["tol"]]
            ours = min(match, key=lambda r: r["wall_s"]) if match else same_tol[0]
            verdict = "at equal or better error" if match else "at the same tolerance (its error is not smaller)"
            lines.append(f"  Against scipy DOP853's fastest run at ≤ 1e-8 rad (tol {ref['tol']:.0e}, error "
                         f"{ref['error_psi']:.1e}, {ref['wall_s'] * 1e3:.1f} ms) the FMU {verdict} "
                         f"(tol {ours['tol']:.0e}, error {ours['error_psi']:.1e}) is {ref['wall_s'] / ours['wall_s']:,.0f}× faster.")
        floor = best["rhs_evals"] * rust["rhs_evaluation_s"]
        lines.append(f"  Floor: {best['rhs_evals']} rhs evaluations × {rust['rhs_evaluation_s'] * 1e9:.0f} ns = "
                     f"{floor * 1e3:.3f} ms of the {best['wall_s'] * 1e3:.3f} ms the run takes ({floor / best['wall_s']:.0%}).")
    lines.append(f"- A communication step that needs no new internal step costs "
                 f"{rust['do_step_without_new_internal_step_s'] * 1e9:.0f} ns through the C ABI (rust-fmi's wrapper included).")
    return "\n".join(lines)


def plot(records, path):
    speeds = sorted({r["speed"] for r in records})
    fig, axes = plt.subplots(1, len(speeds), figsize=(6 * len(speeds), 4.8), squeeze=False)
    contenders = sorted({r["contender"] for r in records})
    markers = "os^vD<>ph*"
    for ax, v in zip(axes[0], speeds):
        for i, c in enumerate(contenders):
            pts = sorted(((r["wall_s"], max(r["error_psi"], 1e-16)) for r in records
                          if r["contender"] == c and r["speed"] == v and r["comm_step"] == 1e-3))
            if pts:
                ax.loglog(*zip(*pts), marker=markers[i % len(markers)], label=c)
        ax.set_title(f"V = {v} m/s, 10 s, 1 ms communication steps")
        ax.set_xlabel("wall time, s (median)")
        ax.set_ylabel("|psi(10 s) − reference|, rad")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    rust, records = load(sys.argv[1], sys.argv[2])
    out = sys.argv[3]
    os.makedirs(out, exist_ok=True)
    text = table(records)
    summary = targets(rust, records)
    machine = f"{platform.machine()}, {os.cpu_count()} cores, {platform.platform()}"
    refs = ", ".join(f"V = {k}: uncertainty {v['uncertainty']:.1e}" for k, v in rust["references"].items())
    print(text)
    print()
    print(summary)
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump({"machine": machine, "references": rust["references"],
                   "do_step_without_new_internal_step_s": rust["do_step_without_new_internal_step_s"],
                   "rhs_evaluation_s": rust["rhs_evaluation_s"], "records": records}, f, indent=1)
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write(f"Machine: {machine}. Reference: RK4 with events, Richardson-extrapolated ({refs}).\n\n")
        f.write(summary + "\n\n" + text + "\n")
    plot(records, os.path.join(out, "work-precision.png"))


if __name__ == "__main__":
    main()
