"""The ejecting block (paper Sec. 5.4, Figs 17-20) beside the rigid-block closed form.

Usage: python postprocess/eject.py --runs runs --out results
Reads runs/{yade,checker}/eject/f<f>-ppv<ppv>-s<fraction>/metrics.json; writes results/eject.csv,
eject.md, fig17_threshold.png, fig18_velocity.png, fig19_acceleration.png, fig20_force.png.
"""
import argparse
import json
import re
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn.checker.analytic import ejection  # noqa: E402
from rockdyn.tables import markdown  # noqa: E402

NAME = re.compile(r"f(?P<f>[\d.]+)-ppv(?P<ppv>[\d.]+)-s(?P<frac>[\w.]+)")


def load(runs, engine):
    rows = []
    for path in sorted(rundir.default(engine, "eject", runs).glob("*/metrics.json")):
        m = json.loads(path.read_text())
        g = NAME.fullmatch(path.parent.name)
        strength = m.get("tensile_strength_used")
        rows.append({"engine": engine, "frequency": float(g["f"]), "ppv": float(g["ppv"]), "fraction": g["frac"],
                     "tensile_strength": strength, "ejected": m["ejected"], "ejection_velocity": m["ejection_velocity"],
                     "acceleration": m.get("acceleration_at_failure"), "block_mass": m["block_mass"],
                     "joint_area": m.get("joint_area", 1.0), "free_surface_velocity": m["free_surface_velocity"]})
    return pd.DataFrame(rows)


def threshold(runs, engine, f, ppv):
    """The bisected threshold (rockdyn.sweeps.ejection_threshold, 0.5 % bracket) of one (f, PPV)."""
    path = rundir.default(engine, "eject-threshold", runs) / f"f{f:g}-ppv{ppv:g}" / "threshold.json"
    return json.loads(path.read_text())["threshold"] if path.exists() else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    runs, out = Path(args.runs), Path(args.out)
    data = pd.concat([load(runs, "yade"), load(runs, "checker")], ignore_index=True)
    data.to_csv(out / "eject.csv", index=False)
    rows, thr = [], {}
    for (f, ppv), g in data.groupby(["frequency", "ppv"]):
        m, a = g.block_mass.iloc[0], g.joint_area.iloc[0]
        closed = ejection(f, ppv, 0.0, m, a)["threshold"]
        ty, tc = threshold(runs, "yade", f, ppv), threshold(runs, "checker", f, ppv)
        thr[(f, ppv)] = (ty, tc, closed)
        v0 = g[(g.engine == "yade") & (g.fraction == "0")].ejection_velocity
        rows.append([f, ppv, closed, ty, tc, (ty - closed) / closed, float(v0.iloc[0]) / (2 * ppv) if len(v0) else float("nan")])
    cols = ["f (Hz)", "PPV (m/s)", "threshold, closed form (Pa)", "threshold, YADE (Pa)", "threshold, checker (Pa)",
            "YADE vs closed form (%)", "v_eject(0) / 2 PPV (YADE)"]
    fit_rows = []
    for ppv in sorted({k[1] for k in thr}):
        fs = np.array(sorted(k[0] for k in thr if k[1] == ppv))
        ty = np.array([thr[(f, ppv)][0] for f in fs])
        ok = np.isfinite(ty)
        if ok.sum() >= 2:
            slope, icpt = np.polyfit(fs[ok], ty[ok], 1)
            pred = slope * fs[ok] + icpt
            r2 = 1 - np.sum((ty[ok] - pred) ** 2) / np.sum((ty[ok] - ty[ok].mean()) ** 2) if ok.sum() > 2 else 1.0
            fit_rows.append([ppv, slope, icpt, r2, slope / ppv])
    y = data[(data.engine == "yade") & data.ejected & data.acceleration.notna()]
    y = y[np.isfinite(y.tensile_strength) & (y.tensile_strength > 0)]
    force_slope = float(np.sum(y.block_mass * y.acceleration * y.tensile_strength * y.joint_area)
                        / np.sum((y.tensile_strength * y.joint_area) ** 2)) if len(y) else float("nan")
    text = ("## Ejecting block (Sec. 5.4, Figs 17-20)\n\n"
            "Threshold: bisection on the joint tensile strength to a 0.5 % bracket, in YADE and on the checker "
            "(rockdyn.sweeps.ejection_threshold); the closed form only sets the first upper bracket.\n\n" + markdown(cols, rows)
            + "\n" + markdown(["PPV (m/s)", "slope d(threshold)/df (Pa s)", "intercept (Pa)", "R^2", "slope / PPV"], fit_rows)
            + f"\nm a at failure against sigma_t A (YADE, through the origin): slope {force_slope:.4f} (paper Fig 20: 1).\n\n"
            + DERIVATION)
    (out / "eject.md").write_text(text)
    figures(data, thr, out)


DERIVATION = """**Rigid-block closed form (beyond the paper).** For a block much shorter than the wavelength, the block
moves with the free surface until the joint fails: v_s(t) = 2 v(t) = PPV (1 - cos 2 pi f t) (Eq. 10 doubled at
the free surface), so a(t) = 2 pi f PPV sin(2 pi f t). While a > 0 the bar pushes the block; from t = 1/(2f)
the surface decelerates and the joint must pull the block back with m |a|. It fails when m |a| = sigma_t A:
the threshold is sigma_t* = 2 pi f PPV m / A (linear in f and in PPV, Fig 17); with s = sigma_t / sigma_t*
the block leaves at v_e = PPV (1 + sqrt(1 - s^2)), from 2 PPV at s = 0 to PPV at the threshold (Fig 18),
with |a| = sigma_t A / m at failure (Figs 19-20). The paper's peak acceleration PPV pi f (Eq. 11) is that
of the incident wave; at the free surface it doubles.
"""


def figures(data, thr, out):
    colours = {20.0: "tab:blue", 40.0: "tab:orange", 60.0: "tab:green"}
    marks = {1.0: "o", 2.0: "s", 3.0: "^"}
    fig, ax = plt.subplots(figsize=(6, 4))
    for ppv in sorted({k[1] for k in thr}):
        fs = sorted(k[0] for k in thr if k[1] == ppv)
        ax.plot(fs, [thr[(f, ppv)][0] / 1e6 for f in fs], marks[ppv], label=f"YADE, PPV {ppv:g} m/s")
        ax.plot(fs, [thr[(f, ppv)][1] / 1e6 for f in fs], "k+", ms=10)
        ff = np.linspace(0, max(fs), 20)
        ax.plot(ff, [ejection(f, ppv, 0, data.block_mass.iloc[0], data.joint_area.iloc[0])["threshold"] / 1e6 for f in ff], "k--", lw=0.7)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("threshold tensile strength (MPa)")
    ax.set_title("Fig 17 equivalent (+: checker, dashed: rigid-block closed form)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig17_threshold.png", dpi=110)
    plt.close(fig)

    y = data[(data.engine == "yade") & np.isfinite(data.tensile_strength)]
    for name, key, ylabel, title in (("fig18_velocity.png", "ejection_velocity", "ejection velocity (m/s)", "Fig 18 equivalent"),
                                     ("fig19_acceleration.png", "acceleration", "block deceleration at joint failure (m/s2)", "Fig 19 equivalent")):
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        for (f, ppv), g in y.groupby(["frequency", "ppv"]):
            g = g[g.ejected].sort_values("tensile_strength")
            ax.plot(g.tensile_strength / 1e6, g[key], marks[ppv], color=colours.get(f, "k"), label=f"{f:g} Hz, {ppv:g} m/s")
            m, a = g.block_mass.iloc[0] if len(g) else 1, g.joint_area.iloc[0] if len(g) else 1
            star = ejection(f, ppv, 0, m, a)["threshold"]
            s = np.linspace(0, star, 50)
            ax.plot(s / 1e6, [ejection(f, ppv, si, m, a)["velocity" if key == "ejection_velocity" else "acceleration"] for si in s],
                    "-", color=colours.get(f, "k"), lw=0.6)
        ax.set_xlabel("joint tensile strength (MPa)")
        ax.set_ylabel(ylabel)
        ax.set_title(title + " (lines: rigid-block closed form)", fontsize=9)
        ax.legend(fontsize=6, ncol=3)
        fig.tight_layout()
        fig.savefig(out / name, dpi=110)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 4.5))
    e = y[y.ejected & y.acceleration.notna()]
    ax.plot(e.tensile_strength * e.joint_area / 1e3, e.block_mass * e.acceleration / 1e3, "o", label="YADE")
    lim = float((e.tensile_strength * e.joint_area).max() / 1e3) if len(e) else 1
    ax.plot([0, lim], [0, lim], "k--", lw=0.8, label="m a = sigma_t A")
    ax.set_xlabel("sigma_t A (kN)")
    ax.set_ylabel("m a at failure (kN)")
    ax.set_title("Fig 20 equivalent", fontsize=9)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig20_force.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
