"""Table 6: wave speeds and elastic constants back-calculated in the Voronoi rock (paper Sec. 5.3).

Usage: python postprocess/table6.py --runs runs --out results
Writes results/table6.csv, table6.md, table6_checks.csv, fig14_wavespeed.png.
"""
import argparse
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn.references import paper  # noqa: E402
from rockdyn.tables import Check, deviation, load_metrics, markdown, show, split_unit, within, write_checks  # noqa: E402

TOLERANCE = 0.05    # the paper's claim: within 5 % of the static values (Sec. 5.3)


def elastic_from_speeds(cp, cs, rho):
    """E and nu from Cp, Cs (paper Eqs 8-9)."""
    g, m = rho * cs ** 2, rho * cp ** 2
    nu = (m - 2 * g) / (2 * (m - g))
    return 2 * g * (1 + nu), nu


def tension_check(run_dir):
    """The direct-tension slope E' (Pa) of the calibration sample: YADE's run and the network solve of the
    same discs and bonds (from the run's params.json)."""
    import json

    from rockdyn.model import Model
    from rockdyn.samples import network

    res = network.model_tension_test(Model.from_json(json.loads((run_dir / "params.json").read_text())["model"]))
    return {"network": res["modulus_2d"], "yade": load_metrics(run_dir)["modulus_2d"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    out = Path(args.out)
    yade = lambda case: rundir.default("yade", case, args.runs)  # noqa: E731
    p, s = load_metrics(yade("wavespeed-p")), load_metrics(yade("wavespeed-s"))
    rho = paper()["materials"]["rock"]["density"]
    t6 = paper()["table6"]
    st = p["expected"]
    net = p["network_static"]
    cp, cs = p["wave_speed"], s["wave_speed"]
    e, nu = elastic_from_speeds(cp, cs, rho)
    e_net, nu_net = elastic_from_speeds(net["cp"], net["cs"], rho)
    e_paper, nu_paper = elastic_from_speeds(t6["cp"], t6["cs"], rho)
    rows = [
        ["p-wave speed (m/s)", t6["cp"], cp, p["wave_speed_first_arrival"], net["cp"], st["cp"]],
        ["s-wave speed (m/s)", t6["cs"], cs, s["wave_speed_first_arrival"], net["cs"], st["cs"]],
        ["Cp/Cs", t6["cp_over_cs"], cp / cs, p["wave_speed_first_arrival"] / s["wave_speed_first_arrival"], net["cp"] / net["cs"],
         st["cp"] / st["cs"]],
        ["Young's modulus (Pa)", t6["young"], e, float("nan"), e_net, st["young"]],
        ["Poisson's ratio", t6["poisson"], nu, float("nan"), nu_net, st["poisson"]],
        ["damping ratio (P; S)", t6["damping_ratio"], p["damping_ratio"], s["damping_ratio"], 0.0, 0.0],
    ]
    columns = ["property", "paper", "rockdyn (cross-correlation)", "rockdyn (first arrival; S damping)",
               "static, same bar network (checker)", "static, calibration sample"]
    table = pd.DataFrame(rows, columns=columns)
    table["deviation_from_network"] = [deviation(r[2], r[4]) if r[4] else float("nan") for r in rows]
    table["deviation_from_calibration"] = [deviation(r[2], r[5]) if r[5] else float("nan") for r in rows]
    table.to_csv(out / "table6.csv", index=False)
    checks = {static: [Check("Table 6", f"{split_unit(r[0])[0]} vs static, {static}", r[2], r[column], "m/s", within(TOLERANCE),
                             abs(deviation(r[2], r[column])) <= TOLERANCE) for r in rows[:2]]
              for static, column in (("same bar network", 4), ("calibration sample", 5))}
    write_checks(out / "table6_checks.csv", checks["same bar network"] + checks["calibration sample"])
    ok_net = all(c.passed for c in checks["same bar network"])
    ok_cal = all(c.passed for c in checks["calibration sample"])
    md = [r + [a, b] for r, a, b in zip(rows, table.deviation_from_network, table.deviation_from_calibration)]
    m_cal = st["constrained"]
    check = tension_check(yade("direct-tension"))
    (out / "table6.md").write_text(
        "## Table 6: dynamic properties of the Voronoi rock (Sec. 5.3)\n\n"
        + markdown(columns + ["vs same network (%)", "vs calibration (%)"], md)
        + f"\nThe paper's claim is agreement of the wave speeds within {100 * TOLERANCE:.0f} % of the static values. "
          f"Against the static moduli of the **same bar network** (rockdyn.samples.network: a direct sparse solve of the "
          f"bar's discs and bonds under uniaxial strain and simple shear, no YADE; M = {net['constrained'] / 1e9:.2f} GPa, "
          f"G = {net['shear'] / 1e9:.2f} GPa): **{'pass' if ok_net else 'FAIL'}**. Against the values implied by the "
          f"calibration sample's E' and nu (the 1 x 2 m direct-tension sample, M = E'/(1 - nu'^2) = {m_cal / 1e9:.2f} GPa "
          f"with nu' = nu/(1 - nu) of the plane-strain model): **{'pass' if ok_cal else 'FAIL'}**. The difference "
          f"between the two static columns is not dynamics: the same solver gives the calibration sample's direct-tension "
          f"slope E' = {check['network'] / 1e9:.2f} GPa against YADE's {check['yade'] / 1e9:.2f} GPa "
          f"({show(check['network'] / check['yade'] - 1, '%')}), and the bar's own network is "
          f"{show(net['constrained'] / m_cal - 1, '%')} in M: another "
          f"realisation of the Voronoi joints (tests/test_bar2d.py, report: Where rockdyn departs). "
          f"The paper's own Cp and Cs imply E = {e_paper / 1e9:.1f} GPa and nu = {nu_paper:.2f} (Eqs 8-9), not the "
          f"printed {t6['young'] / 1e9:.1f} GPa. The damping ratio here is the apparent one from the amplitude decay "
          "between the gauges, zeta = C ln(A1/A2)/(omega d): with zero material damping it measures scattering and "
          "dispersion by the random packing and the joints.\n")
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, name, comp in ((axes[0], "wavespeed-p", "vx"), (axes[1], "wavespeed-s", "vy")):
        h = pd.read_csv(yade(name) / "histories.csv")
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
