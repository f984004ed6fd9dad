"""YADE and LAMMPS side by side (issue 14): the same case files on both engines, the same metrics.

Tolerances (the tests' own, tests/test_lammps.py): where rockdyn's bond law maps exactly onto BPM, every wave
metric within 0.1 % of the incident amplitude of the same quantity and a joint's failure stress within
0.1 %; the elastic slope of a static test within 1 % and the direct-tension strength within 5 %; Table 6's
wave speeds within 2 %. Rows without a tolerance are shown, not checked, for the reason in their note.

Usage: python postprocess/engines.py --runs runs --out results   -> results/engines.{csv,md}, engines_checks.csv
"""
import argparse
from pathlib import Path

import pandas as pd

from rockdyn import rundir
from rockdyn.tables import Check, deviation, load_metrics, mark, markdown, within, write_checks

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
NOTES = {
    "joint-p45": "BPM's shear from acos of the bond angle: round-off ~1e-8 rad against ~1e-6 rad at 0.1 m/s "
                 "(tests/test_lammps.py compares at 10 m/s: within 0.1 %)",
    "ucs": "BPM's criterion Fr/Fcr + |Fs|/Fcs >= 1 gives a compressed joint a friction coefficient Fcs/Fcr "
           "(about 48) against YADE's tan(phi) = 0.62: stronger in compression, as derived (README)",
}
NOTES["joint-s"] = NOTES["joint-p45"]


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
        for which, quantity, unit in WAVE:
            key = f"{which}_{quantity}"
            scale = abs(y[f"incident_{quantity}"])
            diff = abs(lm[key] - y[key]) / scale if scale else float("nan")
            checked = case in EXACT
            note = NOTES[case] if which == "incident" and quantity == "strain" else "not checked (above)"
            rows.append([case, f"{key} ({unit})" if unit != "-" else key, y[key], lm[key], diff,
                         "0.1 % of incident" if checked else "-", mark(diff <= 1e-3) if checked else note])
            if checked:
                checks.append(Check("YADE and LAMMPS", f"{case}: {key}", lm[key], y[key], unit if unit != "-" else "",
                                    "0.1 % of the incident", diff <= 1e-3))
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
            checks.append(Check("YADE and LAMMPS", f"{case}: {label}", lm[key], y[key], "", within(tol), abs(d) <= tol))
    for case, key, label in BARS:
        y, lm = both(case)
        d = deviation(lm[key], y[key])
        rows.append([case, label, y[key], lm[key], abs(d), within(0.02), mark(abs(d) <= 0.02)])
        checks.append(Check("YADE and LAMMPS", f"{case}: {label}", lm[key], y[key], "m/s", within(0.02), abs(d) <= 0.02))

    cols = ["case", "quantity", "YADE", "LAMMPS", "difference", "tolerance", "verdict / note"]
    out = Path(args.out)
    pd.DataFrame(rows, columns=cols).to_csv(out / "engines.csv", index=False)
    shown = [r[:4] + [f"{100 * r[4]:.3g} %"] + r[5:] for r in rows]
    text = ("## YADE and LAMMPS side by side (beyond the paper)\n\n"
            "The same case files on YADE 2023.02a and on LAMMPS's BPM package (bond_style bpm/rotational, "
            "src/rockdyn/engines/lammps): same particles, bonds, time step and input. Differences of wave metrics "
            "are relative to the incident amplitude of the same quantity; others are relative to YADE.\n\n"
            + markdown(cols, shown))
    (out / "engines.md").write_text(text)
    write_checks(out / "engines_checks.csv", checks)


if __name__ == "__main__":
    main()
