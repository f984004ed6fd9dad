"""YADE and LAMMPS side by side (issue 14): the same case files on both engines, the same metrics.

Tolerances (the tests' own, tests/test_lammps.py): where rockdyn's bond law maps exactly onto BPM, every wave
metric within 0.1 % of the incident amplitude of the same quantity and a joint's failure stress within
0.1 %; the elastic slope of a static test within 1 % and the direct-tension strength within 5 %; Table 6's
wave speeds within 2 %. Rows without a tolerance are shown, not checked, for the reason in their note.

Usage: python postprocess/engines.py --runs runs --out results   -> results/engines.{csv,md}, engines_drift.csv,
       engines_checks.csv
"""
import argparse
from pathlib import Path

import pandas as pd

from rockdyn import rundir
from rockdyn.tables import Check, deviation, load_metrics, mark, markdown, split_unit, within, write_checks

EXACT = ["table5", "joint-p", "joint-soft", "joint-tension", "joint-tension-reflection"]
SMALL_ANGLE = ["joint-p45", "joint-s"]
WAVE = [("incident", "strain", "-"), ("reflected", "strain", "-"), ("transmitted", "strain", "-"),
        ("incident", "stress", "Pa"), ("reflected", "stress", "Pa"), ("transmitted", "stress", "Pa"),
        ("incident", "velocity", "m/s"), ("reflected", "velocity", "m/s"), ("transmitted", "velocity", "m/s")]
STATIC = [("direct-tension", "modulus_2d", "slope E' (Pa)", 0.01), ("direct-tension", "poisson_2d", "Poisson ratio", 0.02),
          ("direct-tension", "peak_stress", "tensile strength (Pa)", 0.05),
          ("ucs", "modulus_2d", "slope E' (Pa)", 0.01), ("ucs", "poisson_2d", "Poisson ratio", 0.02),
          ("ucs", "peak_stress", "UCS (Pa)", None)]
BARS = [("wavespeed-p", "wave_speed", "Cp (m/s)"), ("wavespeed-s", "wave_speed", "Cs (m/s)")]
# the drift on both engines and two samples (seeds): (law, run of seed 1, run of seed 2); checked against the
# YADE seed-to-seed scatter: |LAMMPS - YADE| on each sample within |YADE seed 1 - YADE seed 2|
DRIFT_LAWS = [("calibrated (Table 2-3)", "drift", "drift-seed2"), ("tension only (no cohesion)", "drift-tension", "drift-tension-seed2")]
DRIFT = [("static_broken_bonds", "static broken bonds", ""), ("convergence_horizontal", "convergence, horizontal", ""),
         ("dynamic_broken_bonds", "dynamic broken bonds", ""), ("ejected_mass", "ejected mass (kg/m)", "kg/m"),
         ("ejection_velocity_mean", "ejection velocity, mass-weighted mean (m/s)", "m/s"),
         ("energy_demand_max", "energy demand, max (kJ/m2)", "kJ/m2")]
# both engines run YADE's bond law (LAMMPS: rockdyn's plugin, bond_style rockdyn/cohfrict): every drift metric is
# checked against YADE's seed-to-seed scatter
DRIFT_UNCHECKED = set()
DRIFT_SHOWN = {}
NOTES = {
    "ucs": "a brittle sample's failure path can fork between the engines: compared over seeds in tests/test_lammps.py",
}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    rows, checks = [], []

    def both(case):
        return tuple(load_metrics(rundir.default(e, case, args.runs)) for e in ("yade", "lammps"))

    for case in EXACT + SMALL_ANGLE:
        y, lm = both(case)
        worst = None                       # the case's check: its wave metric furthest from YADE's
        for which, quantity, unit in WAVE:
            key = f"{which}_{quantity}"
            scale = abs(y[f"incident_{quantity}"])
            diff = abs(lm[key] - y[key]) / scale if scale else float("nan")
            checked = case in EXACT
            note = NOTES.get(case, "") if which == "incident" and quantity == "strain" else "not checked (above)"
            rows.append([case, f"{key} ({unit})" if unit != "-" else key, y[key], lm[key], diff,
                         "0.1 % of incident" if checked else "-", mark(diff <= 1e-3) if checked else note])
            if checked and (worst is None or diff > worst[0]):
                worst = (diff, key, unit)
        if worst is not None:
            diff, key, unit = worst
            checks.append(Check("YADE and LAMMPS", f"{case}: {key} (the wave metric furthest from YADE's)", lm[key], y[key],
                                unit if unit != "-" else "", "0.1 % of the incident", diff <= 1e-3))
        if "failure_stress_normal" in y:
            d = deviation(lm["failure_stress_normal"], y["failure_stress_normal"])
            rows.append([case, "failure_stress_normal (Pa)", y["failure_stress_normal"], lm["failure_stress_normal"], abs(d),
                         within(1e-3), mark(abs(d) <= 1e-3)])
            checks.append(Check("YADE and LAMMPS", f"{case}: joint failure stress", lm["failure_stress_normal"],
                                y["failure_stress_normal"], "Pa", within(1e-3), abs(d) <= 1e-3))
    for case, key, label, tol in STATIC:
        y, lm = both(case)
        d = deviation(lm[key], y[key])
        rows.append([case, label, y[key], lm[key], abs(d), within(tol) if tol else "-", mark(abs(d) <= tol) if tol else NOTES[case]])
        if tol:
            name, unit = split_unit(label)
            checks.append(Check("YADE and LAMMPS", f"{case}: {name}", lm[key], y[key], unit, within(tol), abs(d) <= tol))
    for case, key, label in BARS:
        y, lm = both(case)
        d = deviation(lm[key], y[key])
        rows.append([case, label, y[key], lm[key], abs(d), within(0.02), mark(abs(d) <= 0.02)])
        checks.append(Check("YADE and LAMMPS", f"{case}: {split_unit(label)[0]}", lm[key], y[key], "m/s", within(0.02),
                            abs(d) <= 0.02))

    drift_rows = []
    for law, first, second in DRIFT_LAWS:
        (y1, l1), (y2, l2) = both(first), both(second)
        for key, label, unit in DRIFT:
            scatter = abs(y1[key] - y2[key])
            diff = max(abs(l1[key] - y1[key]), abs(l2[key] - y2[key]))
            checked = (law, key) not in DRIFT_UNCHECKED and key not in DRIFT_SHOWN
            verdict = (mark(diff <= scatter) if checked else DRIFT_SHOWN.get(key)
                       or "not checked: " + NOTES["ucs"].split(":")[0])
            drift_rows.append([law, label, y1[key], y2[key], l1[key], l2[key], scatter, diff, verdict])
            if checked:
                checks.append(Check("YADE and LAMMPS", f"drift, {law}: {label.split(' (')[0]}", l1[key], y1[key], unit,
                                    f"the seed scatter, {scatter:.4g}", diff <= scatter))

    cols = ["case", "quantity", "YADE", "LAMMPS", "difference", "tolerance", "verdict / note"]
    out = Path(args.out)
    pd.DataFrame(rows, columns=cols).to_csv(out / "engines.csv", index=False)
    drift_cols = ["law", "quantity", "YADE seed 1", "YADE seed 2", "LAMMPS seed 1", "LAMMPS seed 2",
                  "YADE seed scatter", "LAMMPS - YADE (worse seed)", "verdict / note"]
    pd.DataFrame(drift_rows, columns=drift_cols).to_csv(out / "engines_drift.csv", index=False)
    shown = [r[:4] + [f"{100 * r[4]:.3g} %"] + r[5:] for r in rows]
    text = ("## YADE and LAMMPS side by side (beyond the paper)\n\n"
            "The same case files on YADE 2023.02a and on LAMMPS with YADE's bond law (rockdyn's plugin, bond_style "
            "rockdyn/cohfrict, src/rockdyn/engines/lammps): same particles, bonds, time step and input. Differences of wave metrics "
            "are relative to the incident amplitude of the same quantity; others are relative to YADE.\n\n"
            + markdown(cols, shown)
            + "\n### The drift on both engines\n\n"
              "drift.toml (3.5 m horseshoe, 10/10 MPa, P wave 2 m/s at 40 Hz) on two samples (seed 2: packing seed 2, "
              "Voronoi seed 3), with the calibrated bond law and with the tension-only law (cohesion infinite: "
              "bonds fail in tension alone). LAMMPS is checked against YADE "
              "within YADE's own seed-to-seed scatter.\n\n"
            + markdown(drift_cols, drift_rows))
    (out / "engines.md").write_text(text)
    write_checks(out / "engines_checks.csv", checks)


if __name__ == "__main__":
    main()
