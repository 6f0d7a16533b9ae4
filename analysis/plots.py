"""Figures of `cargo xtask analyse` from analysis.json (PNG, and SVG for the two the README shows).

Usage: python plots.py analysis.json out_dir
"""

import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def save(fig, out, name, svg=False):
    fig.tight_layout()
    fig.savefig(os.path.join(out, name + ".png"), dpi=120)
    if svg:
        fig.savefig(os.path.join(out, name + ".svg"))
    plt.close(fig)


def tyre(d, out):
    t = d["tyre"]
    q = np.array(t["q"]) * 1e3
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax[0, 0].plot(q, t["F"])
    ax[0, 0].set_ylabel("F, N")
    ax[0, 1].plot(q, t["M"], color="C1")
    ax[0, 1].set_ylabel("M, N m")
    ax[1, 0].plot(q, t["F2"])
    ax[1, 0].set_ylabel("F″, N/m²")
    ax[1, 1].plot(q, t["M2"], color="C1")
    ax[1, 1].set_ylabel("M″, N/m")
    for a in ax.flat:
        a.grid(alpha=0.3)
        for x in (-t["q_crit"] * 1e3, 0, t["q_crit"] * 1e3):
            a.axvline(x, color="grey", lw=0.6, ls=":")
    for a in ax[1]:
        a.set_xlabel("q_L, mm")
    fig.suptitle("Tyre characteristics (paper eqs. 5–6): second derivatives jump at q_L = 0 (4 f2, 4 m2)")
    save(fig, out, "tyre")


def boundary_branches(rows):
    """The closed-form boundary as curves: the i-th speed over l while the number of speeds stays the same."""
    branches, current, count = [], [], -1
    for row in rows:
        speeds = row["V"] or []
        if len(speeds) != count:
            current = [([], []) for _ in speeds]
            branches.extend(current)
            count = len(speeds)
        for (bv, bl), v in zip(current, speeds):
            bv.append(v)
            bl.append(row["l"])
    return [b for b in branches if len(b[0]) > 1]


def stability_chart(d, out):
    c = d["stability_chart"]
    V, l = np.array(c["V"]), np.array(c["l"])
    stable = np.array(c["stable"], dtype=float)
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.pcolormesh(V, l, stable, cmap=matplotlib.colors.ListedColormap(["#f4b6b6", "white"]), shading="nearest",
                  rasterized=True)
    for i, (bv, bl) in enumerate(boundary_branches(c["oscillatory_boundary"])):
        ax.plot(bv, bl, "k-", lw=1.2, label="oscillatory boundary (Routh–Hurwitz, closed form)" if i == 0 else None)
    ax.axhline(c["static_boundaries"]["l"], color="k", ls="--", lw=1, label="static boundary (a real eigenvalue at 0)")
    ax.axhline(0.069, color="C0", lw=0.8, label="l = 0.069 m (Table 1)")
    ax.set_xlim(V[0], V[-1])
    ax.set_ylim(l[0], l[-1])
    ax.set_xlabel("towing speed V, m/s")
    ax.set_ylabel("caster length l = l_C, m")
    ax.set_title("Stability of the straight-line motion (shaded: unstable)")
    ax.legend(fontsize=8, loc="upper right")
    save(fig, out, "stability_chart", svg=True)


def normal_form(d, out):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    cycles = d["limit_cycles"]
    for ax, b in zip(axes, d["normal_form_branches"]):
        V = np.array(b["V"])
        ax.plot(V, b["constant_radius"], label="constant radius A0 = μπ/δ")
        ax.plot(V, b["first_harmonic"], "--", label="first harmonic (Galerkin)")
        ax.plot(V, b["exact_normal_form"], ":", lw=2, label="exact normal-form cycle")
        near = [c for c in cycles if min(V) <= c["V"] <= max(V)]
        ax.plot([c["V"] for c in near], [c["max_psi"] for c in near], "ko", ms=3, label="full model (shooting)")
        ax.set_xlabel("V, m/s")
        ax.set_ylabel("max |ψ|, rad")
        ax.set_title(f"Near the boundary V = {b['V_hopf']:.4f} m/s")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, out, "normal_form")


def portraits(d, out):
    fig, axes = plt.subplots(1, len(d["phase_portraits"]), figsize=(11, 4.8))
    for ax, p in zip(np.atleast_1d(axes), d["phase_portraits"]):
        ax.plot(p["simulation"]["psi"], p["simulation"]["Omega"], color="0.75", lw=0.5, label="FMU run from ψ = 0.01")
        ax.plot(p["orbit"]["psi"], p["orbit"]["Omega"], "k", lw=1.5, label="periodic orbit (shooting)")
        ax.plot(p["constant_radius"]["psi"], p["constant_radius"]["Omega"], "--", label="constant radius")
        ax.plot(p["first_harmonic"]["psi"], p["first_harmonic"]["Omega"], ":", lw=2, label="first harmonic")
        ax.set_xlabel("ψ, rad")
        ax.set_ylabel("Ω, rad/s")
        ax.set_title(f"V = {p['V']} m/s")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, out, "phase_portraits")


def bifurcation(d, out):
    fig, ax = plt.subplots(figsize=(8, 5))
    cycles = d["limit_cycles"]
    V = [c["V"] for c in cycles]
    psi = [c["max_psi"] if c["stable"] else np.nan for c in cycles]
    psi_u = [c["max_psi"] if not c["stable"] else np.nan for c in cycles]
    ax.plot(V, psi, "k-", label="periodic orbits, stable (Floquet)")
    ax.plot(V, psi_u, "k--", label="periodic orbits, unstable")
    for i, b in enumerate(d["normal_form_branches"]):
        ax.plot(b["V"], b["constant_radius"], "C0-", lw=1, label="constant radius" if i == 0 else None)
        ax.plot(b["V"], b["first_harmonic"], "C1--", lw=1, label="first harmonic" if i == 0 else None)
    sims = d["fmu_simulations"]
    ax.plot([s["V"] for s in sims], [s["max_psi"] for s in sims], "rs", ms=5, label="long FMU simulations")
    for h in d["hopf_points"]:
        ax.axvline(h["V"], color="grey", lw=0.6, ls=":")
    ax.set_ylim(0, 1.15 * max(c["max_psi"] for c in cycles))
    ax.set_xlabel("towing speed V, m/s")
    ax.set_ylabel("max |ψ|, rad")
    ax.set_title("Shimmy amplitude: bifurcation diagram (Table 1)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, out, "bifurcation", svg=True)


def main():
    with open(sys.argv[1]) as f:
        d = json.load(f)
    out = sys.argv[2]
    os.makedirs(out, exist_ok=True)
    for draw in (tyre, stability_chart, normal_form, portraits, bifurcation):
        draw(d, out)
        print(f"drew {draw.__name__}", file=sys.stderr)


if __name__ == "__main__":
    main()
