"""Single-joint tests (paper Sec. 5.2, Figs 10-13): transmission, shear failure, tensile failure.

Usage: python postprocess/joints.py --runs runs --out results
Writes results/joints.csv, joints.md, joints_checks.csv, fig11_joints.png, fig13_shear_failure.png,
fig_soft_joint.png, fig_joint_tension.png.
"""
import argparse
import math
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn import load_case, materials  # noqa: E402
from rockdyn.checker import analytic  # noqa: E402
from rockdyn.references import paper  # noqa: E402
from rockdyn.tables import Check, deviation, load_metrics, mark, markdown, within, write_checks  # noqa: E402


def joint_props(name):
    case = load_case(name)
    jp = case.params["joint"]
    props = materials.joint(None if jp["properties"] == "none" else jp["properties"], jp, "joint")
    rock = materials.elastic(case.params["bar"]["segments"][0]["material"], "material")
    return case, jp, props, rock


def _within(name, what, value, reference, unit, tolerance):
    return Check("Single joint", f"{name}: {what}", value, reference, unit, within(tolerance),
                 abs(deviation(value, reference)) <= tolerance)


def rows_for(runs):
    """The table's rows and the checks behind each row's result (a row passes when all its checks do)."""
    get = lambda engine, name: load_metrics(rundir.default(engine, name, runs))  # noqa: E731
    rows, checks = [], []

    def add(row, tolerance, row_checks):
        rows.append(row + [tolerance, mark(all(c.passed for c in row_checks))])
        checks.extend(row_checks)

    for name, label in (("joint-p", "P, joint at 0 deg"), ("joint-p45", "P, joint at 45 deg"), ("joint-s", "S, joint at 0 deg")):
        case, jp, props, rock = joint_props(name)
        wave = case.params["bar"]["wave"]
        k = analytic.inclined_joint_stiffness(props["kn"], props["ks"], jp["angle"], wave)
        z = rock["zp"] if wave == "P" else rock["zs"]
        t = analytic.joint_transmission(2 * math.pi * case.params["input"]["frequency"], z, k)
        y, c = get("yade", name), get("checker", name)
        add([name, f"{label}: transmitted/incident stress", "virtually unaltered", t,
             y["transmission_stress"], c["transmission_stress"], deviation(y["transmission_stress"], t)], "≥ 0.99",
            [Check("Single joint", f"{name}: transmitted/incident stress, {engine}", m["transmission_stress"], t, "", "≥ 0.99",
                   m["transmission_stress"] >= 0.99) for engine, m in (("YADE", y), ("checker", c))])
    case, jp, props, rock = joint_props("joint-soft")
    y, c = get("yade", "joint-soft"), get("checker", "joint-soft")
    i = y["spectral_frequencies"].index(case.params["input"]["frequency"])
    f = y["spectral_frequencies"][i]
    t = analytic.joint_transmission(2 * math.pi * f, rock["zp"], props["kn"])
    add(["joint-soft", f"soft joint kn = {props['kn'] / 1e9:g} GPa/m: T magnitude at {f:g} Hz",
         "(beyond the paper)", t, y["spectral_transmission"][i], c["spectral_transmission"][i],
         deviation(y["spectral_transmission"][i], t)], within(0.02),
        [_within("joint-soft", f"|T| at {f:g} Hz, YADE", y["spectral_transmission"][i], t, "", 0.02)])
    ref = paper()["joint_tests"]
    y, c = get("yade", "joint-shear-failure"), get("checker", "joint-shear-failure")
    t = analytic.shear_transmitted(y["incident_stress"], ref["shear_failure_cohesion"])
    for key, what in (("transmitted_stress", "raw"), ("transmitted_stress_filtered", "low-pass 5 f")):
        add(["joint-shear-failure", f"transmitted peak shear stress, {what} (Pa)", ref["shear_failure_transmitted"], t,
             y[key], c[key], deviation(y[key], t)], within(0.05),
            [_within("joint-shear-failure", f"transmitted peak shear stress, {what}, YADE", y[key], t, "Pa", 0.05)])
    strength = paper()["joints"]["voronoi"]["tensile_strength"]
    for name in ("joint-tension", "joint-tension-reflection"):
        y, c = get("yade", name), get("checker", name)
        split = bool(y["split_at_joint"] and c["split_at_joint"])
        add([name, "joint normal stress at failure (Pa); bar split at joint", strength, strength,
             y["failure_stress_normal"], c["failure_stress_normal"], deviation(y["failure_stress_normal"], strength)],
            within(0.02) + ", split",
            [_within(name, "joint normal stress at failure, YADE", y["failure_stress_normal"], strength, "Pa", 0.02),
             Check("Single joint", f"{name}: bar split at the joint, YADE and checker", split, True, "", "-", split)])
    return rows, checks


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    runs, out = Path(args.runs), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, checks = rows_for(runs)
    cols = ["case", "quantity", "paper", "analytic", "rockdyn YADE", "rockdyn checker", "YADE vs analytic", "tolerance", "result"]
    pd.DataFrame(rows, columns=cols).to_csv(out / "joints.csv", index=False)
    write_checks(out / "joints_checks.csv", checks)
    (out / "joints.md").write_text(
        "## Single joint (Sec. 5.2)\n\n" + markdown([c if c != "YADE vs analytic" else "YADE vs analytic (%)" for c in cols], rows)
        + "\nAnalytic: displacement-discontinuity transmission |T| = 1/sqrt(1 + (omega Z/2k)^2) (Pyrak-Nolte et al. 1990) "
          "with k the joint stiffness in the bar's free direction; for the shear failure, min(incident, c); for tension, "
          "the joint's tensile strength (Table 3).\n")
    fig11(runs, out / "fig11_joints.png")
    fig13(runs, out / "fig13_shear_failure.png")
    fig_soft(runs, out / "fig_soft_joint.png")
    fig_tension(runs, out / "fig_joint_tension.png")


def _hist(runs, engine, name):
    return pd.read_csv(rundir.default(engine, name, runs) / "histories.csv")


def fig11(runs, path):
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), sharey=True)
    for ax, name in zip(axes, ("joint-p", "joint-p45", "joint-s")):
        y, c = _hist(runs, "yade", name), _hist(runs, "checker", name)
        ax.plot(1e3 * y.t, y.incident_v, label="incident side (YADE)")
        ax.plot(1e3 * y.t, y.transmitted_v, label="transmitted side (YADE)")
        ax.plot(1e3 * c.t, c.transmitted_v, "k--", lw=0.8, label="transmitted (checker)")
        ax.set_title(name)
        ax.set_xlabel("time (ms)")
    axes[0].set_ylabel("particle velocity (m/s)")
    axes[0].legend(fontsize=7)
    fig.suptitle("Fig 11 equivalent: a wave across one intact joint (Table 3 stiffness)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig13(runs, path):
    from rockdyn.analysis.signals import lowpass

    y, c = _hist(runs, "yade", "joint-shear-failure"), _hist(runs, "checker", "joint-shear-failure")
    m = load_metrics(rundir.default("yade", "joint-shear-failure", runs))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(1e3 * y.t, y.incident_stress / 1e6, label="incident side: incident + reflected (YADE)")
    ax.plot(1e3 * y.t, y.transmitted_stress / 1e6, label="transmitted side (YADE)")
    ax.plot(1e3 * y.t, lowpass(y.t, y.transmitted_stress, m["filter_cutoff"]) / 1e6, label="transmitted, low-pass 5 f")
    ax.plot(1e3 * y.t, y.joint_shear_stress / 1e6, ":", label="shear stress in the joint bond")
    ax.plot(1e3 * c.t, c.transmitted_stress / 1e6, "k--", lw=0.8, label="transmitted (checker)")
    ax.axhline(16, color="grey", lw=0.8)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("shear stress (MPa)")
    ax.set_title("Fig 13 equivalent: 36 MPa shear wave across a c = 16 MPa, phi = 0 joint")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_soft(runs, path):
    case, jp, props, rock = joint_props("joint-soft")
    y, c = (load_metrics(rundir.default(e, "joint-soft", runs)) for e in ("yade", "checker"))
    f = np.linspace(1, 2 * case.params["input"]["frequency"], 200)
    t = [analytic.joint_transmission(2 * math.pi * fi, rock["zp"], props["kn"]) for fi in f]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(f, t, label="|T| (Pyrak-Nolte et al. 1990)")
    ax.plot(y["spectral_frequencies"], y["spectral_transmission"], "o", label="YADE")
    ax.plot(c["spectral_frequencies"], c["spectral_transmission"], "x", label="checker")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("transmitted / incident amplitude")
    ax.set_title(f"Soft joint, kn = {props['kn'] / 1e9:g} GPa/m")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig_tension(runs, path):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, name in zip(axes, ("joint-tension", "joint-tension-reflection")):
        y = _hist(runs, "yade", name)
        ax.plot(1e3 * y.t, y.joint_normal_stress / 1e6, label="joint normal stress (compression +)")
        ax.plot(1e3 * y.t, y.incident_stress / 1e6, label="incident gauge stress")
        ax2 = ax.twinx()
        ax2.plot(1e3 * y.t, 1e3 * y.joint_opening, "k:", label="joint opening")
        ax2.set_ylabel("opening (mm)")
        ax.axhline(-0.5, color="grey", lw=0.8)
        ax.set_title(name)
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("stress (MPa)")
        ax.legend(fontsize=7, loc="lower left")
    fig.suptitle("Joint tensile failure: applied tension and reflection at a free end (Table 3: 0.5 MPa)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
