"""Voronoi seed sensitivity (paper Sec. 3.2 warns of it): direct tension and UCS for seeds 1-5.

Usage: python postprocess/seeds.py --runs runs --out results --seeds 1 2 3 4 5
Writes results/seeds.csv, seeds.md, fig_seeds.png.
"""
import argparse
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn.tables import display_unit, load_metrics, markdown, split_unit  # noqa: E402

PROPS = [("direct-tension", "peak_stress", "tensile strength (Pa)"), ("direct-tension", "modulus_2d", "tension slope E' (Pa)"),
         ("ucs", "peak_stress", "UCS (Pa)"), ("ucs", "modulus_2d", "compression slope E' (Pa)"), ("ucs", "poisson", "Poisson's ratio")]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    args = ap.parse_args()
    out = Path(args.out)
    rows, values = [], {}
    for base, key, label in PROPS:
        v = np.array([load_metrics(rundir.default("yade", f"{base}-seed{s}", args.runs))[key] for s in args.seeds])
        values[label] = v
        rows.append([label, *v, v.mean(), v.std(ddof=1), v.std(ddof=1) / abs(v.mean())])
    cols = ["property", *[f"seed {s}" for s in args.seeds], "mean", "std", "cov"]
    pd.DataFrame(rows, columns=cols).to_csv(out / "seeds.csv", index=False)
    (out / "seeds.md").write_text("## Voronoi seed sensitivity (seeds " + ", ".join(map(str, args.seeds)) + ")\n\n"
                                  + markdown(cols[:-1] + ["cov (%)"], rows)
                                  + "\nstd is the sample standard deviation; cov = std / mean.\n")
    fig, axes = plt.subplots(1, len(values), figsize=(3 * len(values), 3))
    for ax, (label, v) in zip(axes, values.items()):
        name, unit = split_unit(label)
        shown, scale = display_unit(unit, v)
        ax.plot(args.seeds, v / scale, "o-")
        ax.axhline(v.mean() / scale, color="grey", lw=0.8)
        ax.set_title(f"{name} ({shown})" if unit else label, fontsize=8)
        ax.set_xlabel("Voronoi seed")
    fig.tight_layout()
    fig.savefig(out / "fig_seeds.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
