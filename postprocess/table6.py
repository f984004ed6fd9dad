"""Table 6: wave speeds and elastic constants back-calculated in the Voronoi rock (paper Sec. 5.3).

Usage: python postprocess/table6.py --runs runs --out results
Writes results/table6.csv, table6.md, fig14_wavespeed.png.
"""
import argparse
import math
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn.references import paper  # noqa: E402
from rockdyn.tables import deviation, load_metrics, markdown  # noqa: E402

TOLERANCE = 0.05    # the paper's claim: within 5 % of the static values


def elastic_from_speeds(cp, cs, rho):
    """E and nu from Cp, Cs (paper Eqs 8-9)."""
    g, m = rho * cs ** 2, rho * cp ** 2
    nu = (m - 2 * g) / (2 * (m - g))
    return 2 * g * (1 + nu), nu


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    runs, out = Path(args.runs) / "yade", Path(args.out)
    p, s = load_metrics(runs / "wavespeed-p"), load_metrics(runs / "wavespeed-s")
    rho = paper()["materials"]["rock"]["density"]
    t6 = paper()["table6"]
    st = p["expected"]
    cp, cs = p["wave_speed"], s["wave_speed"]
    e, nu = elastic_from_speeds(cp, cs, rho)
    e_paper, nu_paper = elastic_from_speeds(t6["cp"], t6["cs"], rho)
    rows = [
        ["p-wave speed (m/s)", t6["cp"], cp, p["wave_speed_first_arrival"], st["cp"]],
        ["s-wave speed (m/s)", t6["cs"], cs, s["wave_speed_first_arrival"], st["cs"]],
        ["Cp/Cs", t6["cp_over_cs"], cp / cs, p["wave_speed_first_arrival"] / s["wave_speed_first_arrival"], st["cp"] / st["cs"]],
        ["Young's modulus (Pa)", t6["young"], e, float("nan"), st["young"]],
        ["Poisson's ratio", t6["poisson"], nu, float("nan"), st["poisson"]],
        ["damping ratio (P; S)", t6["damping_ratio"], p["damping_ratio"], s["damping_ratio"], 0.0],
    ]
    table = pd.DataFrame(rows, columns=["property", "paper", "rockdyn (cross-correlation)", "rockdyn (first arrival; S damping)", "static"])
    table["deviation_from_static"] = [deviation(r[2], r[4]) if r[4] else float("nan") for r in rows]
    table.to_csv(out / "table6.csv", index=False)
    ok = all(abs(d) <= TOLERANCE for d in table.deviation_from_static[:2])
    md = [r + [f"{100 * d:+.1f} %" if not math.isnan(d) else "-"] for r, d in zip(rows, table.deviation_from_static)]
    (out / "table6.md").write_text(
        "## Table 6: dynamic properties of the Voronoi rock (Sec. 5.3)\n\n"
        + markdown(["property", "paper", "rockdyn (cross-correlation)", "rockdyn (first arrival; S damping)", "static (calibration)", "vs static"], md)
        + f"\nStatic: from the calibrated slope E' and nu (plane strain) and rho = {rho:g} kg/m3. Wave speeds within "
          f"{100 * TOLERANCE:.0f} % of the static ones: **{'pass' if ok else 'FAIL'}**. The paper's own Cp and Cs imply "
          f"E = {e_paper / 1e9:.1f} GPa and nu = {nu_paper:.2f} (Eqs 8-9), not the printed {t6['young'] / 1e9:.1f} GPa. "
          "The damping ratio here is the apparent one from the amplitude decay between the gauges, "
          "zeta = C ln(A1/A2)/(omega d): with zero material damping it measures scattering and dispersion by the "
          "random packing and the joints.\n")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, name, comp in ((axes[0], "wavespeed-p", "vx"), (axes[1], "wavespeed-s", "vy")):
        h = pd.read_csv(runs / name / "histories.csv")
        for g in ("near", "far"):
            ax.plot(1e3 * h.t, h[f"{g}_{comp}"], label=g)
        ax.set_title(name)
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("particle velocity (m/s)")
        ax.legend()
    fig.suptitle("Fig 14 model: pulses at two gauges 4 m apart in the Voronoi rock")
    fig.tight_layout()
    fig.savefig(out / "fig14_wavespeed.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
