"""The drift at the paper's rock mass (Table 1's 0.25 m blocks): the seeded study and the convergence study.

Usage: python postprocess/drift_study.py study|convergence --runs runs --out results [--engine lammps]
Reads runs/<engine>/drift-paper-rock/<cell>-<resolution>-<domain>-s<seed>/metrics.json (the Snakefile's
lammps_drift_paper_rock; tags there) and writes
  study:        results/drift_study.csv (one row per run) and drift_study.md: per cell the mean, standard deviation
                and count over seeds of every metric below, the cells where the wave breaks the far field flagged;
  convergence:  results/drift_convergence.csv and .md and fig_drift_convergence.png: the same metrics of the base
                cell against resolution (particle diameters per mean block edge) and domain, mean and standard
                deviation over seeds, and for each metric the coarsest resolution from which it moves by less than
                its seed scatter.
Runs that are missing are listed, not invented: the tables say how many seeds each value is over.
"""
import argparse
import json
import re
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

TAG = re.compile(r"^(?P<cell>.+)-d(?P<diameters>[0-9]+)-w(?P<domain>[0-9]+)-s(?P<seed>[0-9]+)$")
METRICS = [("dynamic_broken_bonds", "", "dynamic broken bonds"), ("dynamic_failure_depth", "m", "failure depth"),
           ("ejected_mass", "t/m", "ejected mass"), ("ejection_velocity_mean", "m/s", "ejection velocity, mass mean"),
           ("ejection_velocity_max", "m/s", "ejection velocity, max"), ("energy_demand_max", "kJ/m2", "energy demand, max"),
           ("energy_demand_mean", "kJ/m2", "energy demand, mean over the stretches"),
           ("static_broken_bonds", "", "static broken bonds"), ("far_field_fraction", "", "far-field share of dynamic breaks")]
# A cell where this share of the wave's breaks lies nearer the boundary than the opening: the incident wave breaks the
# rock mass itself, and what the drift adds is no longer the answer.
FAR_FIELD_FLAG = 0.25


def load(runs: Path, engine: str) -> pd.DataFrame:
    """One row per finished run: its tag's parts and the metrics (masses in t/m)."""
    rows = []
    for path in sorted((runs / engine / "drift-paper-rock").glob("*/metrics.json")):
        match = TAG.match(path.parent.name)
        if not match:
            continue
        m = json.loads(path.read_text())
        stretches = path.parent / "stretches.csv"
        demand = pd.read_csv(stretches) if stretches.exists() else None
        side = json.loads((path.parent / "params.json").read_text())["case"]["sample"]["width"]
        row = {"tag": path.parent.name, "cell": match["cell"], "diameters": int(match["diameters"]),
               "domain": float(side), "seed": int(match["seed"])}
        row.update({k: m.get(k) for k, _, _ in METRICS if k in m})
        row["ejected_mass"] = m["ejected_mass"] / 1000.0
        row["energy_demand_mean"] = float(demand["energy_demand"].mean()) if demand is not None else np.nan
        row["far_field_fraction"] = m["dynamic_broken_far_field"] / max(1, m["dynamic_broken_bonds"])
        row["wall_time"] = m.get("wall_time")
        rows.append(row)
    return pd.DataFrame(rows)


def summary(table: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Mean, standard deviation (ddof 1; NaN for one seed) and seed count of every metric per group."""
    keys = [k for k, _, _ in METRICS]
    g = table.groupby(by)[keys]
    out = g.mean().add_suffix("_mean").join(g.std(ddof=1).add_suffix("_std"))
    out["seeds"] = table.groupby(by).size()
    return out.reset_index()


def _cell(mean: float, std: float) -> str:
    return f"{mean:.3g}" if not np.isfinite(std) else f"{mean:.3g} ± {std:.2g}"


def markdown_table(s: pd.DataFrame, by: list[str]) -> list[str]:
    heads = by + [f"{label} ({unit})" if unit else label for _, unit, label in METRICS] + ["seeds"]
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for _, r in s.iterrows():
        values = [f"{r[b]:g}" if isinstance(r[b], float) else str(r[b]) for b in by] + [_cell(r[f"{k}_mean"], r[f"{k}_std"]) for k, _, _ in METRICS] + [str(int(r["seeds"]))]
        lines.append("| " + " | ".join(values) + " |")
    return lines


def study(table: pd.DataFrame, out: Path) -> None:
    sel = table[(table.diameters == 4) & (table.domain < 20)]
    sel.to_csv(out / "drift_study.csv", index=False)
    s = summary(sel, ["cell"])
    flagged = s[s.far_field_fraction_mean > FAR_FIELD_FLAG].cell.tolist()
    md = ["## The drift at the paper's rock mass: the seeded study", "",
          f"Table 1's 0.25 m blocks, 4 particle diameters per block edge, 15.5 m square, on LAMMPS; mean ± standard "
          f"deviation over the seeds (packing s, Voronoi s + 1). Cells where more than {FAR_FIELD_FLAG:.0%} of the wave's "
          "breaks lie nearer the boundary than the opening (the wave breaks the rock mass itself, the drift no longer "
          "matters): " + (", ".join(flagged) if flagged else "none") + ".", ""] + markdown_table(s, ["cell"])
    (out / "drift_study.md").write_text("\n".join(md) + "\n")


def settled_from(s: pd.DataFrame, key: str):
    """The coarsest resolution (diameters per edge) from which the mean moves to every finer one by less than the
    larger seed standard deviation of the two; None when none does (or one resolution)."""
    s = s.sort_values("diameters")
    d, mean, std = s.diameters.to_numpy(), s[f"{key}_mean"].to_numpy(), s[f"{key}_std"].to_numpy()
    for i in range(len(d) - 1):
        if all(abs(mean[j] - mean[i]) < np.nanmax([std[i], std[j], -np.inf]) for j in range(i + 1, len(d))):
            return int(d[i])
    return None


def convergence(table: pd.DataFrame, out: Path) -> None:
    base = table[table.cell == "base"]
    base.to_csv(out / "drift_convergence.csv", index=False)
    s = summary(base, ["diameters", "domain"])
    at15 = s[s.domain < 20]
    settled = {label: settled_from(at15, k) for k, _, label in METRICS}
    md = ["## The drift at the paper's rock mass: convergence", "",
          "drift.toml (PPV 2 m/s, 40 Hz, P) at Table 1's blocks, each resolution with its rock recalibrated to the same "
          "macro targets (workflows/materials/drift-paper*.toml), 15.5 m and 25 m squares; mean ± standard deviation over "
          "the seeds.", ""] + markdown_table(s, ["diameters", "domain"]) + [
          "", "Resolution (diameters per edge) from which each metric moves by less than its seed scatter (15.5 m): "
          + "; ".join(f"{k}: {v if v is not None else 'not settled'}" for k, v in settled.items()) + "."]
    (out / "drift_convergence.md").write_text("\n".join(md) + "\n")
    keys = [m for m in METRICS if m[0] != "static_broken_bonds"][:6]
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    for ax, (k, unit, label) in zip(axes.ravel(), keys):
        for dom, g in s.groupby("domain"):
            g = g.sort_values("diameters")
            ax.errorbar(g.diameters, g[f"{k}_mean"], yerr=g[f"{k}_std"].fillna(0), marker="o", capsize=3,
                        label=f"{dom:g} m square")
        ax.set(xlabel="particle diameters per block edge", ylabel=f"{label} ({unit})" if unit else label)
    axes[0, 0].legend()
    fig.suptitle("The drift at Table 1's blocks against resolution and domain (mean and standard deviation over seeds)")
    fig.tight_layout()
    fig.savefig(out / "fig_drift_convergence.png", dpi=130)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("study", "convergence"))
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    ap.add_argument("--engine", default="lammps")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(exist_ok=True)
    table = load(Path(args.runs), args.engine)
    if table.empty:
        raise SystemExit(f"drift_study: no runs in {Path(args.runs) / args.engine / 'drift-paper-rock'}")
    (study if args.what == "study" else convergence)(table, out)


if __name__ == "__main__":
    main()
