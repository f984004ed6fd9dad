"""Quasi-static check (issue 3): the static results change by less than 2 % when the loading rate halves.

Usage: python postprocess/ratecheck.py --runs runs --out results   -> results/ratecheck.md, ratecheck_checks.csv
"""
import argparse
from pathlib import Path

from rockdyn import rundir  # noqa: E402
from rockdyn.tables import Check, deviation, load_metrics, mark, markdown, split_unit, within, write_checks

TOLERANCE = 0.02
QUANTITIES = {"peak_stress": "peak stress (Pa)", "modulus_2d": "slope E' (Pa)"}


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    rows, checks = [], []
    for base in ("direct-tension", "ucs"):
        full, half = (load_metrics(rundir.default("yade", c, args.runs)) for c in (base, f"{base}-halfrate"))
        for key, label in QUANTITIES.items():
            d = deviation(half[key], full[key])
            checks.append(Check("Rate check", f"{base}: {split_unit(label)[0]} at half rate", half[key], full[key], "Pa",
                                within(TOLERANCE), abs(d) <= TOLERANCE))
            rows.append([base, label, full["strain_rate"], full[key], half["strain_rate"], half[key], d, mark(checks[-1].passed)])
    cols = ["case", "quantity", "rate (1/s)", "value", "half rate (1/s)", "value at half rate", "change (%)",
            f"within {100 * TOLERANCE:.0f} %"]
    Path(args.out, "ratecheck.md").write_text("## Quasi-static check: halving the loading rate\n\n" + markdown(cols, rows))
    write_checks(Path(args.out, "ratecheck_checks.csv"), checks)


if __name__ == "__main__":
    main()
