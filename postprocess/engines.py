"""YADE and LAMMPS side by side (issue 14): the same case files on both engines, the same metrics.

Tolerances (the tests' own, tests/test_lammps.py): where rockdyn's bond law maps exactly onto BPM, every wave
metric within 0.1 % of the incident amplitude of the same quantity and a joint's failure stress within
0.1 %; the elastic slope of a static test within 1 % and the direct-tension strength within 5 %; Table 6's
wave speeds within 2 %; the drift's metrics as means over samples, paired by sample (the 95 % interval of the mean
LAMMPS - YADE difference holds zero). Rows without a tolerance are shown, not checked, for the reason in their note.

Usage: python postprocess/engines.py --runs runs --out results   -> results/engines.{csv,md}, engines_drift.csv,
       engines_checks.csv
"""
import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from rockdyn import rundir
from rockdyn.tables import (Check, deviation, load_metrics, mark, markdown, seeds_mean_sd, split_unit, within,
                            write_checks)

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
# the drift on both engines over samples (seeds): (law, its runs, seed 1 first). One run's damage forks on round-off,
# rank count or the static tolerance by some 30 % (README, "One bond law on both engines"), so the engines are
# compared as means: paired by sample, LAMMPS - YADE, the check passes when the 95 % confidence interval of the mean
# difference (Student's t, n - 1 degrees of freedom) holds zero, i.e. the samples do not show the engines to differ
TENSION = "tension only (no cohesion)"
DRIFT_LAWS = [("calibrated (Table 2-3)", ["drift", "drift-seed2", "drift-seed3", "drift-seed4"]),
              (TENSION, ["drift-tension", "drift-tension-seed2"])]
DRIFT = [("static_broken_bonds", "static broken bonds", ""), ("convergence_horizontal", "convergence, horizontal", ""),
         ("dynamic_broken_bonds", "dynamic broken bonds", ""), ("ejected_mass", "ejected mass (kg/m)", "kg/m"),
         ("ejection_velocity_mean", "ejection velocity, mass-weighted mean (m/s)", "m/s"),
         ("energy_demand_max", "energy demand, max (kJ/m2)", "kJ/m2")]
# both engines run YADE's bond law (LAMMPS: rockdyn's plugin, bond_style rockdyn/cohfrict): every drift metric is
# checked as a mean over samples, but for the tension-only law's static stage, shown: no bond breaks in shear before
# the wave (its static broken bonds and convergence are the calibrated law's, sample by sample), and its two samples
# would check again, with half the samples, what the calibrated law's four check
DRIFT_SHOWN = {(TENSION, key): "shown: the static stage, checked with the calibrated law's samples"
               for key in ("static_broken_bonds", "convergence_horizontal")}
NOTES = {
    "ucs": "a brittle sample's failure path can fork between the engines: compared over seeds in tests/test_lammps.py",
}


def paired_difference(a, b, confidence=0.95):
    """Mean of a - b over paired samples and the half-width of its two-sided confidence interval (Student's t)."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    if d.size < 2:
        raise ValueError(f"a paired difference needs at least 2 samples, got {d.size}")
    return d.mean(), stats.t.ppf(0.5 + confidence / 2, d.size - 1) * d.std(ddof=1) / np.sqrt(d.size)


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
    for law, cases in DRIFT_LAWS:
        runs = [both(case) for case in cases]
        for key, label, unit in DRIFT:
            yade, lammps = (np.array([r[i][key] for r in runs], dtype=float) for i in (0, 1))
            mean, half = paired_difference(lammps, yade)
            ok = abs(mean) <= half
            checked = (law, key) not in DRIFT_SHOWN
            verdict = mark(ok) if checked else DRIFT_SHOWN[law, key]
            drift_rows.append([law, label, " / ".join(f"{v:.4g}" for v in yade), " / ".join(f"{v:.4g}" for v in lammps),
                               seeds_mean_sd(yade, 4), seeds_mean_sd(lammps, 4),
                               mean, half, verdict])
            if checked:
                checks.append(Check("YADE and LAMMPS", f"drift, {law}: {label.split(' (')[0]}, mean over {len(cases)} samples",
                                    lammps.mean(), yade.mean(), unit,
                                    f"95 % interval of the paired mean difference, ± {half:.4g}", ok))

    cols = ["case", "quantity", "YADE", "LAMMPS", "difference", "tolerance", "verdict / note"]
    out = Path(args.out)
    pd.DataFrame(rows, columns=cols).to_csv(out / "engines.csv", index=False)
    drift_cols = ["law", "quantity", "YADE, seed by seed", "LAMMPS, seed by seed", "YADE mean ± sd", "LAMMPS mean ± sd",
                  "LAMMPS - YADE, mean paired difference", "its 95 % interval (±)", "verdict / note"]
    pd.DataFrame(drift_rows, columns=drift_cols).to_csv(out / "engines_drift.csv", index=False)
    shown = [r[:4] + [f"{100 * r[4]:.3g} %"] + r[5:] for r in rows]
    text = ("## YADE and LAMMPS side by side (beyond the paper)\n\n"
            "The same case files on YADE 2023.02a and on LAMMPS with YADE's bond law (rockdyn's plugin, bond_style "
            "rockdyn/cohfrict, src/rockdyn/engines/lammps): same particles, bonds, time step and input. Differences of wave metrics "
            "are relative to the incident amplitude of the same quantity; others are relative to YADE.\n\n"
            + markdown(cols, shown)
            + "\n### The drift on both engines\n\n"
              "drift.toml (3.5 m horseshoe, 10/10 MPa, P wave 2 m/s at 40 Hz) on samples 1-4 (seed s: packing seed s, "
              "Voronoi seed s + 1) with the calibrated bond law, and on samples 1-2 with the tension-only law (cohesion "
              "infinite: bonds fail in tension alone). One run's damage forks on round-off by some 30 %, so the engines "
              "are compared as means: a check passes when the 95 % interval of the mean LAMMPS - YADE difference, "
              "paired by sample (Student's t), holds zero.\n\n"
            + markdown(drift_cols, drift_rows))
    (out / "engines.md").write_text(text)
    write_checks(out / "engines_checks.csv", checks)


if __name__ == "__main__":
    main()
