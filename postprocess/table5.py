"""Table 5 and Figure 9: P wave through the steel/aluminium interface (paper Sec. 5.1).

Usage: python postprocess/table5.py --runs runs --out results
Writes results/table5.csv, table5.md, table5_checks.csv, fig09_table5.png.
"""
import argparse
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn import load_case, materials  # noqa: E402
from rockdyn.checker import analytic  # noqa: E402
from rockdyn.references import paper  # noqa: E402
from rockdyn.tables import Check, deviation, load_metrics, markdown, within, write_checks  # noqa: E402

TOLERANCE = 0.005   # issue 2: reflected and transmitted strain within 0.5 % of the correct analytic


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    yade = load_metrics(rundir.default("yade", "table5", args.runs))
    check = load_metrics(rundir.default("checker", "table5", args.runs))
    case = load_case("table5")
    seg = case.params["bar"]["segments"]
    st, al = (materials.elastic(s["material"], "material") for s in seg)
    exact = analytic.table5(case.params["input"]["strain"], st["zp"], al["zp"], st["cp"], al["cp"])
    ref = paper()["table5"]

    keys = ("incident", "reflected", "transmitted")
    rows = [
        ["Lab (Johnson 2010, paper Table 5)", *(ref["lab"][k] for k in keys)],
        ["Paper analytic (Table 5; velocity ratio)", *(ref["analytic"][k] for k in keys)],
        ["Paper model, UDEC (Table 5)", *(ref["model"][k] for k in keys)],
        ["rockdyn YADE", *(yade[f"{k}_strain"] for k in keys)],
        ["rockdyn checker", *(check[f"{k}_strain"] for k in keys)],
        ["Analytic, strain ratio (correct)", exact["incident"], exact["reflected"], exact["transmitted"]],
    ]
    table = pd.DataFrame(rows, columns=["value_type", "incident_strain", "reflected_strain", "transmitted_strain"])
    for k in keys:
        table[f"{k}_deviation"] = [deviation(v, exact[k]) for v in table[f"{k}_strain"]]
    table.to_csv(out / "table5.csv", index=False)

    cols = ["Value type", "Incident", "Reflected", "Transmitted", "dev. reflected (%)", "dev. transmitted (%)"]
    md_rows = [[r[0], r[1], r[2], r[3], deviation(r[2], exact["reflected"]), deviation(r[3], exact["transmitted"])] for r in rows]
    checks = [Check("Table 5", f"{k} strain, {engine}", m[f"{k}_strain"], exact[k], "", within(TOLERANCE),
                    abs(deviation(m[f"{k}_strain"], exact[k])) <= TOLERANCE)
              for engine, m in (("YADE", yade), ("checker", check)) for k in ("reflected", "transmitted")]
    write_checks(out / "table5_checks.csv", checks)
    ok = all(c.passed for c in checks)
    text = ("## Table 5: strain amplitudes at a steel/aluminium interface (compression positive)\n\n"
            + markdown(cols, md_rows)
            + f"\nDeviations are from the correct analytic strain. Tolerance {100 * TOLERANCE:.1f} %: "
            + ("**pass**" if ok else "**FAIL**") + ".\n\n"
            + "The paper's analytic transmitted strain, 0.003940, is the particle-velocity ratio 2 Z1/(Z1+Z2) "
              "applied to strain. Strain is v/C (Eq. 6), so the transmitted strain is "
              "eps_t = 2 Z1/(Z1+Z2) * (C1/C2) * eps_i = "
              f"{exact['transmitted']:.6f}; the paper's own UDEC model ({ref['model']['transmitted']}) matches this, "
              "not its printed analytic value.\n")
    (out / "table5.md").write_text(text)
    figure(Path(args.runs), exact, out / "fig09_table5.png")


def figure(runs, exact, path):
    """Fig 9 equivalent: incident/reflected strain in the steel, transmitted in the aluminium."""
    y = pd.read_csv(rundir.default("yade", "table5", runs) / "histories.csv")
    c = pd.read_csv(rundir.default("checker", "table5", runs) / "histories.csv")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(1e3 * y.t, 1e3 * y.incident_strain, label="incident gauge (steel, 50 m): YADE")
    ax.plot(1e3 * y.t, 1e3 * y.transmitted_strain, label="transmitted gauge (aluminium, 150 m): YADE")
    ax.plot(1e3 * c.t, 1e3 * c.incident_strain, "k--", lw=0.8, label="checker")
    ax.plot(1e3 * c.t, 1e3 * c.transmitted_strain, "k--", lw=0.8)
    for k, style in (("incident", ":"), ("reflected", ":"), ("transmitted", ":")):
        ax.axhline(1e3 * exact[k], color="grey", ls=style, lw=0.8)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("strain (10⁻³, compression +)")
    ax.set_title("Fig 9 equivalent: incident, reflected and transmitted strain (dotted: analytic)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
