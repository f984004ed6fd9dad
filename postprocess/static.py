"""Static suite (paper Sec. 4, Figs 3-7): stress-strain curves, failure pictures, macro properties,
Mohr-Coulomb fit of peak and residual strengths.

Usage: python postprocess/static.py --runs runs --out results --tension direct-tension --compression ucs triaxial-2MPa ...
Writes results/static.csv, static.md, fig03_sample.png, fig04_tension.png, fig05_compression.png,
fig06_failure.png, fig07_velocity.png. No pass/fail checks: the paper sets no tolerance for these.
"""
import argparse
import math
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn.references import paper  # noqa: E402
from rockdyn.tables import deviation, load_metrics, markdown  # noqa: E402


def mohr_coulomb(sigma3, sigma1):
    """c (Pa) and phi (deg) from a straight line sigma1 = a + b sigma3 through the points."""
    if len(sigma3) < 2:
        return float("nan"), float("nan")
    b, a = np.polyfit(sigma3, sigma1, 1)
    s = (b - 1) / (b + 1)
    phi = math.asin(max(-1.0, min(1.0, s)))
    return float(a * (1 - s) / (2 * math.cos(phi))), math.degrees(phi)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    ap.add_argument("--tension", default="direct-tension")
    ap.add_argument("--compression", nargs="+", default=["ucs"])
    args = ap.parse_args()
    runs, out = Path(args.runs), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t = load_metrics(rundir.default("yade", args.tension, runs))
    comp = [(name, load_metrics(rundir.default("yade", name, runs))) for name in args.compression]
    comp.sort(key=lambda c: c[1]["confinement"])
    s3 = [m["confinement"] for _, m in comp]
    c_peak, phi_peak = mohr_coulomb(s3, [m["peak_stress"] for _, m in comp])
    c_res, phi_res = mohr_coulomb(s3, [m["residual_stress"] for _, m in comp])
    ucs = comp[0][1]
    rock, st, t6 = paper()["materials"]["rock"], paper()["static"], paper()["table6"]
    rows = [
        ["tensile strength (Pa)", st["tensile_strength"], t["peak_stress"], "Sec. 4.1 text"],
        ["modulus, tension slope (Pa)", st["tension_modulus"], t["modulus_2d"], "Sec. 4.1 text"],
        ["modulus, compression slope (Pa)", t6["static_young"], ucs["modulus_2d"], "Sec. 5.3 text"],
        ["Poisson's ratio (plane strain)", t6["poisson"], ucs["poisson"], "Table 6 (dynamic)"],
        ["UCS (Pa)", float("nan"), ucs["peak_stress"], "Fig 5 (not printed)"],
        ["Mohr-Coulomb c of peaks (Pa)", rock["cohesion"], c_peak, "Table 2 (intact input)"],
        ["Mohr-Coulomb phi of peaks (deg)", rock["friction_angle"], phi_peak, "Table 2 (intact input)"],
        ["Mohr-Coulomb c of residuals (Pa)", rock["residual_cohesion"], c_res, "Table 2 (intact input)"],
        ["Mohr-Coulomb phi of residuals (deg)", rock["friction_angle"], phi_res, "Table 2 (intact input)"],
    ]
    table = pd.DataFrame(rows, columns=["property", "paper", "rockdyn", "paper source"])
    table["deviation"] = [deviation(r[2], r[1]) if not math.isnan(r[1]) else float("nan") for r in rows]
    table.to_csv(out / "static.csv", index=False)
    curves = [[name, m["confinement"], m["peak_stress"], m["residual_stress"], m["modulus_2d"], m["poisson"],
               m["broken_tension_joint"] + m["broken_shear_joint"], m["broken_tension_intra"] + m["broken_shear_intra"]]
              for name, m in [(args.tension, t)] + comp]
    (out / "static.md").write_text(
        "## Static behaviour (Sec. 4)\n\n"
        + markdown(["property", "paper", "rockdyn", "paper source", "deviation (%)"],
                   [r + [d] for r, d in zip(rows, table["deviation"])])
        + "\n" + markdown(["case", "confinement (Pa)", "peak (Pa)", "residual (Pa)", "slope E' (Pa)", "nu", "broken joint bonds",
                           "broken intact bonds"], curves)
        + f"\nQuasi-static: local damping {t['damping']}, density scale {t['density_scale']}, strain rates "
          f"{t['strain_rate']:g} /s (tension) and {ucs['strain_rate']:g} /s (compression). The slope E' of a plane-strain "
          "monolayer is E/(1 - nu^2); nu is converted from the in-plane ratio nu' = nu/(1 - nu).\n")
    figures(runs, args.tension, comp, out)


def _curve(run):
    h = pd.read_csv(run / "histories.csv")
    return h


def figures(runs, tension, comp, out):
    from rockdyn.samples import Sample, plot

    plot(Sample.load(rundir.default("yade", tension, runs) / "sample.npz"), out / "fig03_sample.png")
    h = _curve(rundir.default("yade", tension, runs))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(-1e6 * h.axial_strain, -h.axial_stress / 1e6)
    ax.set_xlabel("axial strain (10⁻⁶)")
    ax.set_ylabel("tensile stress (MPa)")
    ax.set_title("Fig 4 equivalent: direct tension")
    fig.tight_layout()
    fig.savefig(out / "fig04_tension.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    cmap = plt.get_cmap("viridis")
    for k, (name, m) in enumerate(comp):
        h = _curve(rundir.default("yade", name, runs))
        load = h.axial_strain > 0
        ax.plot(1e3 * h.axial_strain[load], h.axial_stress[load] / 1e6, color=cmap(k / max(1, len(comp) - 1)),
                label=f"{m['confinement'] / 1e6:g} MPa")
    ax.set_xlabel("axial strain (10⁻³)")
    ax.set_ylabel("axial stress (MPa)")
    ax.set_title("Fig 5 equivalent: compression at confinement 0-10 MPa")
    ax.legend(title="confinement", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig05_compression.png", dpi=110)
    plt.close(fig)

    picks = [c for c in comp if c[1]["confinement"] in (0.0, 4e6, 8e6)] or comp[:3]
    fig6, axes6 = plt.subplots(1, len(picks), figsize=(3.2 * len(picks), 6), squeeze=False)
    fig7, axes7 = plt.subplots(1, len(picks), figsize=(3.2 * len(picks), 6), squeeze=False)
    for ax6, ax7, (name, m) in zip(axes6[0], axes7[0], picks):
        final = pd.read_csv(rundir.default("yade", name, runs) / "final.csv")
        bonds = pd.read_csv(rundir.default("yade", name, runs) / "bonds.csv")
        xy = final[["x", "y"]].to_numpy()
        for state, joint, colour, label in ((1, 1, "tab:red", "joint, tension"), (2, 1, "tab:orange", "joint, shear"),
                                             (1, 0, "tab:blue", "intact, tension"), (2, 0, "tab:green", "intact, shear")):
            sel = (bonds.state == state) & (bonds.joint == joint)
            segs = np.stack([xy[bonds.i[sel].to_numpy(int)], xy[bonds.j[sel].to_numpy(int)]], axis=1)
            ax6.add_collection(LineCollection(segs, colors=colour, linewidths=2, label=f"{label} ({sel.sum()})"))
        ax6.scatter(final.x, final.y, s=1, c="lightgrey")
        ax6.set_aspect("equal")
        ax6.set_title(f"{m['confinement'] / 1e6:g} MPa", fontsize=9)
        ax6.legend(fontsize=6, loc="upper right")
        speed = np.hypot(final.vx, final.vy)
        ax7.quiver(final.x, final.y, final.vx, final.vy, speed, scale=None)
        ax7.set_aspect("equal")
        ax7.set_title(f"{m['confinement'] / 1e6:g} MPa", fontsize=9)
    fig6.suptitle("Fig 6 equivalent: broken bonds by mode and kind at the end of each test")
    fig7.suptitle("Fig 7 equivalent: particle velocity vectors at the end of each test")
    for f, name in ((fig6, "fig06_failure.png"), (fig7, "fig07_velocity.png")):
        f.tight_layout()
        f.savefig(out / name, dpi=110)
        plt.close(f)


if __name__ == "__main__":
    main()
