"""Packing seeds 1-10 of every workflow case that has a particle sample, and small walled boxes.

  python benchmarks/packing_seeds.py [--out results/packing_seeds.csv]

For each case file of workflows/cases with a [sample] table (periodic in y for the bar2d kind) and for
walled boxes of 10 x 20 and 15 x 30 diameters at porosity 0.18 and 0.19, packs seeds 1-10 with
rockdyn.samples.packing.pack and writes whether it converged (largest overlap <= 0.005 r), that overlap
(in mean radii), the FIRE iterations and the wall time.
"""
import argparse
import time
from pathlib import Path

import pandas as pd

from rockdyn import load_case
from rockdyn.samples import packing

ROOT = Path(__file__).resolve().parents[1]


def boxes():
    """(name, width, height, mean_radius, spread, porosity, periodic_y) of every box to pack."""
    for path in sorted((ROOT / "workflows" / "cases").glob("*.toml")):
        case = load_case(path.stem)
        sp = case.params.get("sample")
        if sp:
            yield path.stem, sp["width"], sp["height"], sp["mean_radius"], sp["radius_spread"], sp["porosity"], case.kind == "bar2d"
    for diameters in (10, 15):
        for porosity in (0.18, 0.19):
            yield (f"box {diameters} x {2 * diameters} d", diameters * 0.04, 2 * diameters * 0.04, 0.02, 0.3, porosity, False)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=str(ROOT / "results" / "packing_seeds.csv"))
    ap.add_argument("--seeds", type=int, default=10)
    args = ap.parse_args()
    rows = []
    for name, w, h, r, spread, porosity, periodic in boxes():
        for seed in range(1, args.seeds + 1):
            t0 = time.perf_counter()
            p = packing.pack(w, h, r, spread, porosity, seed, periodic_y=periodic)
            rows.append({"case": name, "porosity": porosity, "seed": seed, "particles": p["x"].size, "converged": p["converged"],
                         "max_overlap_r": p["max_overlap"] / r, "iterations": p["sweeps"], "seconds": time.perf_counter() - t0})
        done = pd.DataFrame([row for row in rows if row["case"] == name and row["porosity"] == porosity])
        print(f"{name:28s} porosity {porosity:.2f}: {done.converged.sum()}/{len(done)} packed, largest overlap "
              f"{done.max_overlap_r.max():.4f} r, iterations {done.iterations.min()}-{done.iterations.max()}, "
              f"{done.seconds.mean():.2f} s each", flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(args.out, index=False)


if __name__ == "__main__":
    main()
