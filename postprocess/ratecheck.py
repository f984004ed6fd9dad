"""Quasi-static check (issue 3): the static results change by less than 2 % when the loading rate halves.

Usage: python postprocess/ratecheck.py --runs runs --out results   -> results/ratecheck.md
"""
import argparse
from pathlib import Path

from rockdyn.tables import deviation, load_metrics, markdown, mark

TOLERANCE = 0.02


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    runs = Path(args.runs) / "yade"
    rows = []
    for base in ("direct-tension", "ucs"):
        full, half = load_metrics(runs / base), load_metrics(runs / f"{base}-halfrate")
        for key in ("peak_stress", "modulus_2d"):
            d = deviation(half[key], full[key])
            rows.append([base, key, full["strain_rate"], full[key], half["strain_rate"], half[key], f"{100 * d:+.2f} %",
                         mark(abs(d) <= TOLERANCE)])
    cols = ["case", "quantity", "rate (1/s)", "value", "half rate (1/s)", "value at half rate", "change", f"within {100 * TOLERANCE:.0f} %"]
    Path(args.out, "ratecheck.md").write_text("## Quasi-static check: halving the loading rate\n\n" + markdown(cols, rows))


if __name__ == "__main__":
    main()
