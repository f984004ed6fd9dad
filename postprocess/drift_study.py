"""The drift at the paper's rock mass (Table 1's 0.25 m blocks): the seeded study and the convergence study.

Usage: python postprocess/drift_study.py rock|study|convergence --runs runs --out results [--engine lammps]
Reads runs/<engine>/drift-paper-rock/<cell>-<resolution>-<domain>-s<seed>/metrics.json (the Snakefile's
lammps_drift_paper_rock; tags there) and writes
  rock:         results/drift_rock.csv and .md and fig_drift_rock.png: drift.toml's cell at 4 diameters per block edge
                in the 15.5 m square (what `make paper` runs), seed by seed and their mean and standard deviation,
                with where the bonds break (distance from the opening) and the energy demand around the perimeter;
  study:        results/drift_study.csv (one row per run), drift_study.md and fig_drift_study.png: per cell the mean,
                standard deviation and count over seeds of every metric below, the cells where the wave breaks the far
                field flagged;
  convergence:  results/drift_convergence.csv and .md and fig_drift_convergence.png: the same metrics of the base
                cell against resolution (particle diameters per mean block edge) and domain, mean and standard
                deviation over seeds, and for each metric the coarsest resolution from which it moves by less than
                its seed scatter.
  study also restates Sec. 5.4's thesis (at one PPV, more damage at a higher frequency?) on the cells' means, a
  difference counting only where it exceeds the two cells' combined seed scatter, and paired by seed, and the same
  quantities against PPV at one frequency; every table
  carries the share of the wall's bonds the wave broke and says how many failure depths sit at their domain's bound.
Runs that are missing are listed, not invented: the tables say how many seeds each value is over.
"""
import argparse
import json
import re
import tomllib
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import references  # noqa: E402
from rockdyn._paths import data_dir  # noqa: E402
from rockdyn.tables import mean_sd, seeds_mean_sd  # noqa: E402
from rockdyn.checker import analytic  # noqa: E402
from rockdyn.analysis.drift import boundary_distance, static_work, wall_distance  # noqa: E402
from rockdyn.model import Model  # noqa: E402

TAG = re.compile(r"^(?P<cell>.+)-d(?P<diameters>[0-9]+)-w(?P<domain>[0-9]+)-s(?P<seed>[0-9]+)$")
METRICS = [("dynamic_broken_bonds", "", "dynamic broken bonds"),
           ("dynamic_broken_share", "", "share of the bonds the wave broke"), ("dynamic_failure_depth", "m", "failure depth"),
           ("ejected_mass", "t/m", "ejected mass"), ("ejection_velocity_mean", "m/s", "ejection velocity, mass mean"),
           ("ejection_velocity_max", "m/s", "ejection velocity, max"), ("energy_demand_max", "kJ/m2", "energy demand, max"),
           ("energy_demand_mean", "kJ/m2", "energy demand, mean over the stretches"),
           ("static_broken_bonds", "", "static broken bonds"), ("far_field_fraction", "", "far-field share of dynamic breaks"),
           ("wall_broken_share", "", "share of the wall's bonds the wave broke")]
# "the wall's bonds": those within this distance (m) of the opening's outline, four of Table 1's block edges
WALL_SKIN = 1.0
# A cell where this share of the wave's breaks lies nearer the boundary than the opening: the incident wave breaks the
# rock mass itself, and what the drift adds is no longer the answer.
FAR_FIELD_FLAG = 0.25
# What Sec. 5.4's thesis is restated on: the ejection (mass, speed), the support's energy demand and the damage at
# the wall and overall (not the failure depth: at the paper's rock mass it sits at its domain's bound, depth_bound_note)
THESIS_KEYS = ("ejected_mass", "ejection_velocity_mean", "energy_demand_max", "wall_broken_share",
               "dynamic_broken_share")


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
        params = json.loads((path.parent / "params.json").read_text())
        case = params["case"]
        side = case["sample"]["width"]
        row = {"tag": path.parent.name, "cell": match["cell"], "diameters": int(match["diameters"]),
               "domain": float(side), "seed": int(match["seed"]),
               "boundary": case["dynamic"].get("boundary", "dead"),      # runs before 2026-12-24: the dead load
               "exterior": case["dynamic"].get("exterior_stiffness", 1.0)}   # the far-field springs' share of 2 G / r
        row.update({k: m.get(k) for k, _, _ in METRICS if k in m})
        row["ejected_mass"] = m["ejected_mass"] / 1000.0
        row["energy_demand_mean"] = float(demand["energy_demand"].mean()) if demand is not None else np.nan
        row["far_field_fraction"] = m["dynamic_broken_far_field"] / max(1, m["dynamic_broken_bonds"])
        row["front"] = m.get("dynamic_break_front")                 # runs before 2026-12-24 do not have it
        row.update(ppv_wall_max=m["ppv_wall_max"], ppv_free_field=m["ppv_free_field"])        # for beside_the_field
        row["dynamic_broken_share"] = m["dynamic_broken_bonds"] / max(1, m["bonds"])    # a count grows with resolution
        row["wall_time"] = m.get("wall_time")
        energy = m.get("energy_balance") or {}
        row["static_work"] = energy.get("static_work")                        # J/m; runs before 2026-12-24: computed
        if row["static_work"] is None and energy:
            row["static_work"] = static_work(Model.from_json(params["model"]), pd.read_csv(path.parent / "static.csv"),
                                             pd.read_csv(path.parent / "final.csv"))
        row["incident_energy"] = energy.get("incident")                        # J/m
        row["density"] = m["network"]["density"]                                 # kg/m3
        row["edge_length"] = case["sample"]["edge_length"]                        # mean block edge, m
        rock = _rock(case)
        row["tensile_strength"] = rock["tensile_strength"]                      # the rock mass's T as calibrated, Pa
        row["impedance"] = m["network"]["density"] * m["network"]["cp"]       # rho Cp of the rock network, Pa s/m
        row["lateral"] = m["network"]["lateral"]                               # sxx / syy of the plane P wave
        row["ucs"] = rock["ucs"]                                                 # Pa, as calibrated
        row["sxx"], row["syy"] = case["insitu"]["sxx"], case["insitu"]["syy"]    # in-situ, Pa
        row["wall_broken_share"], row["failure_depth_bound"] = wall_damage(path.parent)
        rows.append(row)
    return pd.DataFrame(rows)


def _write_table(table: pd.DataFrame, path: Path) -> None:
    """A table of runs as CSV: its scalar columns (a run's break front is a record, kept in its metrics.json)."""
    table.drop(columns="front", errors="ignore").to_csv(path, index=False)


def _rock(case: dict) -> dict:
    """The macro properties the run's rock achieved in its calibration (workflows/materials/<micro>.toml)."""
    return tomllib.loads((data_dir("materials") / f"{case['material']['micro']}.toml").read_text())["achieved"]


def summary(table: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Mean, standard deviation (ddof 1; NaN for one seed) and seed count of every metric per group."""
    keys = [k for k, _, _ in METRICS]
    g = table.groupby(by)[keys]
    out = g.mean().add_suffix("_mean").join(g.std(ddof=1).add_suffix("_std"))
    out["seeds"] = table.groupby(by).size()
    return out.reset_index()


def markdown_table(s: pd.DataFrame, by: list[str]) -> list[str]:
    heads = by + [f"{label} ({unit})" if unit else label for _, unit, label in METRICS] + ["seeds"]
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for _, r in s.iterrows():
        values = [f"{r[b]:g}" if isinstance(r[b], float) else str(r[b]) for b in by] + [mean_sd(r[f"{k}_mean"], r[f"{k}_std"]) for k, _, _ in METRICS] + [str(int(r["seeds"]))]
        lines.append("| " + " | ".join(values) + " |")
    return lines


def study_runs(table: pd.DataFrame, diameters: int = 4) -> pd.DataFrame:
    """The study's resolution (particle diameters per block edge) and domain, the 15.5 m square."""
    return table[(table.diameters == diameters) & (table.domain < 20)]


def flagged_cells(s: pd.DataFrame) -> list[str]:
    return s[s.far_field_fraction_mean > FAR_FIELD_FLAG].cell.tolist()


_ORDINALS = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth")


def damage_origin(front: dict) -> str:
    """Where a run's dynamic damage began, from its break front (metrics.json's dynamic_break_front): the incident
    wave broke the far field by itself if more than FAR_FIELD_FLAG of the first eighth of the breaks lie there;
    the damage spread from the opening if the far field broke only later."""
    share = front["far_field_share"]
    if not share:
        return "too few breaks"
    if share[0] > FAR_FIELD_FLAG:
        return "the wave broke the far field from the first eighth of the breaks"
    later = [k for k, v in enumerate(share) if v > FAR_FIELD_FLAG]
    if not later:
        return "near the opening throughout"
    return (f"spread from the opening: the far field's share {share[0]:.2f} in the first eighth, above "
            f"{FAR_FIELD_FLAG:.0%} from the {_ORDINALS[later[0]]} eighth on (at {front['time'][later[0]] * 1e3:.0f} ms)")


def _origin_lines(sel: pd.DataFrame, cells: list[str]) -> list[str]:
    """Per flagged cell and seed, damage_origin of its run (runs without a break front are left out)."""
    lines = []
    for cell in cells if "front" in sel else []:
        runs = sel[(sel.cell == cell) & sel.front.notna()].sort_values("seed")
        lines += [f"- {cell}, seed {r.seed}: {damage_origin(r.front)}" for r in runs.itertuples()]
    return lines


def _grid_cell(v: str, f: str) -> str:
    """The PPV x f grid's cell at PPV v (m/s) and f (Hz); v2-f40 is drift.toml's base."""
    return "base" if (v, f) == ("2", "40") else f"v{v}-f{f}"


GRID_PPV = ("1", "2", "3")      # m/s, the PPV x f grid's (the Snakefile's DRIFT_PPV)
GRID_F = ("20", "40", "60")     # Hz (DRIFT_F)
_GRID_F_LABEL, _GRID_PPV_LABEL = " -> ".join(GRID_F), " -> ".join(GRID_PPV)


def _steps(values: tuple[str, ...], unit: str) -> list[str]:
    """The names of a grid direction's steps: "20 -> 40 Hz", "40 -> 60 Hz"."""
    return [f"{a} -> {b} {unit}" for a, b in zip(values, values[1:])]


# the grid's rows walked in one direction: per PPV the cells at 20, 40, 60 Hz (Sec. 5.4's steps in f), or per f the
# cells at PPV 1, 2, 3 m/s; each row (label, cells, names of the two steps)
_FREQUENCY_ROWS = [(f"PPV {v} m/s, {_GRID_F_LABEL} Hz", [_grid_cell(v, f) for f in GRID_F],
                    (f"PPV {v} m/s", *_steps(GRID_F, "Hz"))) for v in GRID_PPV]
_PPV_ROWS = [(f"{f} Hz, PPV {_GRID_PPV_LABEL} m/s", [_grid_cell(v, f) for v in GRID_PPV],
              (f"{f} Hz", *_steps(GRID_PPV, "m/s"))) for f in GRID_F]


def _verdict(step: float, band: float) -> str:
    """"up" or "down" where a step exceeds its band of scatter, else "within scatter"; "one seed" without a band."""
    return ("one seed" if not np.isfinite(band) else "up" if step > band else "down" if -step > band
            else "within scatter")


def _trend(s: pd.DataFrame, rows: list, key: str) -> list[str]:
    """A line per row with two or more of its cells; a missing cell is "-", a step to or from it "no cell"."""
    lines = []
    for label, cells, _ in rows:
        found = [s[s.cell == c] for c in cells]
        if sum(not r.empty for r in found) < 2:
            continue
        m = [np.nan if r.empty else float(r[f"{key}_mean"].iloc[0]) for r in found]
        sd = [np.nan if r.empty else float(r[f"{key}_std"].iloc[0]) for r in found]
        steps = [("no cell" if found[i].empty or found[i + 1].empty
                  else _verdict(m[i + 1] - m[i], np.hypot(sd[i], sd[i + 1]))) for i in range(2)]
        lines.append(f"- {label}: " + " -> ".join("-" if r.empty else mean_sd(a, b) for r, a, b in zip(found, m, sd))
                     + f" ({steps[0]}, then {steps[1]})")
    return lines


def _paired(table: pd.DataFrame, rows: list, key: str) -> list[str]:
    """Per row with two or more of its cells, each step between two present cells paired by seed."""
    lines = []
    for _, cells, (where, *names) in rows:
        per_seed = [table[table.cell == c].set_index("seed")[key] for c in cells]
        if sum(not r.empty for r in per_seed) < 2:
            continue
        steps = []
        for i, step in enumerate(names):
            if per_seed[i].empty or per_seed[i + 1].empty:
                continue
            d = (per_seed[i + 1] - per_seed[i]).dropna()
            sd = float(d.std(ddof=1)) if len(d) > 1 else np.nan
            mean = float(d.mean())
            steps.append(f"{step} {mean_sd(mean, sd, signed=True)} over {len(d)} seed{'s' if len(d) != 1 else ''} "
                         f"({_verdict(mean, sd)})")
        if steps:
            lines.append(f"  - paired by seed at {where}: " + "; ".join(steps))
    return lines


def _steps(s: pd.DataFrame, table: pd.DataFrame, rows: list, key: str) -> list[str]:
    """Row by row, the steps between the cells' means and below them the same steps paired by seed."""
    return [line for row in rows for line in _trend(s, [row], key) + _paired(table, [row], key)]


def frequency_trend(s: pd.DataFrame, key: str = "ejected_mass") -> list[str]:
    """Sec. 5.4's thesis on the study's means: per PPV, the metric at 20 -> 40 -> 60 Hz and each step's verdict,
    "up" or "down" where the step exceeds the combined standard deviation sqrt(s1^2 + s2^2) of the two cells, else
    "within scatter" (and "one seed" where a cell has fewer than two)."""
    return _trend(s, _FREQUENCY_ROWS, key)


def paired_steps(table: pd.DataFrame, key: str = "ejected_mass") -> list[str]:
    """The same steps in f paired by seed: a seed's cells share their sample and static state, so per PPV and step
    the per-seed differences' mean and standard deviation (ddof 1) over the seeds both cells have, "up" or "down"
    where the mean exceeds that standard deviation, else "within scatter" ("one seed" below two)."""
    return _paired(table, _FREQUENCY_ROWS, key)


def ppv_trend(s: pd.DataFrame, key: str = "ejected_mass") -> list[str]:
    """The other direction of the grid: per f, the metric at PPV 1 -> 2 -> 3 m/s, judged as frequency_trend."""
    return _trend(s, _PPV_ROWS, key)


def ppv_paired_steps(table: pd.DataFrame, key: str = "ejected_mass") -> list[str]:
    """The steps in PPV paired by seed, judged as paired_steps."""
    return _paired(table, _PPV_ROWS, key)


# what a cell's run breaks and ejects beside its no-wave baseline: the relaxing static state's own damage is not the wave's
WAVE_OWN_KEYS = ("dynamic_broken_bonds", "dynamic_broken_share", "wall_broken_share", "ejected_mass")
NOWAVE = re.compile(r"^nowave-f(?P<f>[0-9.]+)$")


def wave_own(table: pd.DataFrame) -> list[str]:
    """Per cell of the PPV x f grid with runs of its frequency's no-wave baseline (cell nowave-f<Hz>: the same
    sample, static state and duration, no wave), the wave's own damage: the cell's metric minus the baseline's,
    paired by seed, mean ± standard deviation (ddof 1) over the seeds both have, for each of WAVE_OWN_KEYS."""
    base = {m["f"]: table[table.cell == c].set_index("seed") for c in table.cell.unique() if (m := NOWAVE.match(c))}
    labels = {k: (label, unit) for k, unit, label in METRICS}
    lines = []
    for v in GRID_PPV:
        for f in GRID_F:
            cell = _grid_cell(v, f)
            runs = table[table.cell == cell].set_index("seed")
            if runs.empty or f not in base:
                continue
            seeds = runs.index.intersection(base[f].index)
            if seeds.empty:
                continue
            parts = []
            for key in WAVE_OWN_KEYS:
                d = (runs.loc[seeds, key] - base[f].loc[seeds, key]).to_numpy(float)
                label, unit = labels[key]
                parts.append(f"{label} {seeds_mean_sd(d)}{f' {unit}' if unit else ''}")
            lines.append(f"- PPV {v} m/s, {f} Hz (against nowave-f{f}, seed{'s' if len(seeds) > 1 else ''} "
                         f"{', '.join(str(i) for i in seeds)}): " + "; ".join(parts))
    return lines


# a cell's twin on the other boundary: <boundary>-<cell> (the same sample and static state)
BOUNDARY_PREFIX = r"^(?:dead|spring|ext[0-9.]+)-"
BOUNDARY_KEYS = (("dynamic_broken_bonds", 1, "{:.0f}", "broken bonds"), ("far_field_fraction", 1, "{:.2f}", "far-field share"),
                 ("ejected_mass", 1, "{:.2f}", "ejected t/m"), ("static_work", 1e-3, "{:.0f}", "static forces' work kJ/m"))


BOUNDARIES = {"dead": "the dead-load boundary (the in-situ reactions held whatever the boundary moves: the paper's)",
              "spring": "the viscous-spring boundary (the rock mass beyond the square as Lame's stiffness 2 G / r)"}


def on_boundaries(table: pd.DataFrame) -> str:
    """Which boundary the runs' dynamic stage had (dynamic.boundary), in words: 'on <one>' or, mixed, how many on each."""
    if table.empty:
        return "on no runs"
    counts = table.boundary.value_counts()
    if len(counts) == 1:
        return "on " + BOUNDARIES[counts.index[0]]
    return "on mixed boundaries (" + ", ".join(f"{n} runs {b}" for b, n in counts.items()) + ")"


def boundary_effect(table: pd.DataFrame) -> list[str]:
    """Per cell run on more than one boundary (<cell> beside its twins <boundary>-<cell>: the same sample and static
    state; which run is which, its own dynamic.boundary and dynamic.exterior_stiffness say), seed by seed, for each
    of BOUNDARY_KEYS: the dead-load boundary's value -> the viscous-spring boundary's (an intact exterior), and the
    intact exterior's -> a damaged one's (ext<share>-<cell>: the springs at that share of 2 G / r)."""
    lines = []
    twins = table.assign(twin=table.cell.str.replace(BOUNDARY_PREFIX, "", regex=True))
    for cell, runs in sorted(twins.groupby("twin")):
        spring = runs[(runs.boundary == "spring") & (runs.exterior == 1)].set_index("seed")
        others = [("dead load -> spring", runs[runs.boundary == "dead"], False)] + [
            (f"intact exterior -> {share:g} of its stiffness", soft, True)
            for share, soft in runs[(runs.boundary == "spring") & (runs.exterior < 1)].groupby("exterior")]
        for what, other, after in others:
            other = other.set_index("seed")
            for seed in sorted(other.index.intersection(spring.index)):
                a, b = (spring, other) if after else (other, spring)
                parts = [f"{label} {fmt.format(a.at[seed, k] * scale)} -> {fmt.format(b.at[seed, k] * scale)}"
                         for k, scale, fmt, label in BOUNDARY_KEYS]
                lines.append(f"- {cell}, seed {seed}, {what}: " + "; ".join(parts))
    return lines


def incident_pulses(impedance: float, density: float, edge: float, tension: float) -> list[str]:
    """Per PPV of the grid, Eq. 10's pulse at 20, 40, 60 Hz: its peak acceleration pi f PPV (Eq. 11), the energy it
    carries per unit area of wavefront, the integral of rho Cp v(t)^2 over 0 <= t <= 1/f, 3 rho Cp PPV^2 / (8 f)
    (impedance rho Cp in Pa s/m), and Sec. 5.4's 1D threshold for a skin one block edge thick (m; density in kg/m3)
    held at a free face by joints of tensile strength `tension` (Pa): 2 pi f PPV rho L (rockdyn.checker.analytic)."""
    lines = []
    fs = [float(f) for f in GRID_F]
    for v in map(float, GRID_PPV):
        ppa = " -> ".join(f"{np.pi * f * v:.0f}" for f in fs)
        energy = " -> ".join(f"{3 * impedance * v ** 2 / (8 * f) / 1e3:.0f}" for f in fs)
        block = [analytic.ejection(f, v, tension, density * edge, 1.0) for f in fs]
        ejects = [f"{f:g}" for f, b in zip(fs, block) if b["ejected"]]
        threshold = " -> ".join(f"{b['threshold'] / 1e3:.0f}" for b in block)
        lines.append(f"- PPV {v:g} m/s, {_GRID_F_LABEL} Hz: peak acceleration {ppa} m/s2, energy {energy} kJ/m2; a "
                     f"{edge:g} m skin's threshold {threshold} kPa "
                     f"against T = {tension / 1e6:.2f} MPa: " + (f"ejects at {', '.join(ejects)} Hz" if ejects else "holds"))
    return lines


def wall_overstress(sxx: float, syy: float, impedance: float, lateral: float, ucs: float, ppv: float,
                    f: float) -> tuple[float, float]:
    """The springline's quasi-static demand under Eq. 10's P pulse from below (ka << 1: the opening sees the pulse
    as a slowly varying far field): the hoop stress of a circle 3 sv(t) - sh(t), sv = syy + rho Cp v(t) (Eq. 6),
    sh = sxx + lateral rho Cp v(t), v(t) = PPV (1 - cos 2 pi f t) / 2 for 0 <= t <= 1/f. Returns its peak (Pa) and
    how long (s) it exceeds the UCS (Pa): where v(t) > v*, (1 - arccos(1 - 2 v* / PPV) / pi) / f."""
    static, gain = 3 * syy - sxx, (3 - lateral) * impedance
    v_star = (ucs - static) / gain
    share = 1.0 if v_star <= 0 else 0.0 if v_star >= ppv else 1 - np.arccos(1 - 2 * v_star / ppv) / np.pi
    return static + gain * ppv, share / f


def _overstress_lines(sel: pd.DataFrame) -> list[str]:
    """Per PPV of the grid, wall_overstress at 20, 40, 60 Hz for the grid's rock and in-situ stress (its cells')."""
    grid = sel[sel.cell.str.match(r"^(base|v[0-9.]+-f[0-9.]+)$")]
    if grid.empty:
        return []
    rock = [float(grid[k].mean()) for k in ("sxx", "syy", "impedance", "lateral", "ucs")]
    lines = []
    for v in map(float, GRID_PPV):
        peak, _ = wall_overstress(*rock, v, float(GRID_F[0]))        # the peak does not depend on f
        times = " -> ".join(f"{wall_overstress(*rock, v, float(f))[1] * 1e3:.1f}" for f in GRID_F)
        lines.append(f"- PPV {v:g} m/s: peak {peak / 1e6:.0f} MPa against a UCS of {rock[4] / 1e6:.1f} MPa; above it "
                     f"for {times} ms at {_GRID_F_LABEL} Hz")
    return lines


def study(table: pd.DataFrame, out: Path, diameters: int = 4) -> None:
    sel = study_runs(table, diameters)
    _write_table(sel, out / "drift_study.csv")
    s = summary(sel, ["cell"])
    flagged = flagged_cells(s)
    grid = sel.loc[~sel.cell.str.match(BOUNDARY_PREFIX)]
    md = ["## The drift at the paper's rock mass: the seeded study", "",
          f"Table 1's 0.25 m blocks, {diameters} particle diameters per block edge, 15.5 m square, on LAMMPS; the "
          f"cells {on_boundaries(grid)}, the dead-/spring-<cell> rows their twins on the "
          f"other boundary; mean ± standard deviation over the seeds (packing s, Voronoi s + 1). Cells where more than "
          f"{FAR_FIELD_FLAG:.0%} of the wave's "
          "breaks lie nearer the boundary than the opening (the damage reaches the domain's boundary, so the square "
          "bounds it): " + (", ".join(flagged) if flagged else "none") + ".", ""] + markdown_table(s, ["cell"]) + [
          "", depth_bound_note(sel)]
    origins = _origin_lines(sel, flagged)
    if origins:
        md += ["", "Where a flagged cell's damage began (metrics.json's dynamic_break_front: the wave's breaks in "
               "eighths, in the order they broke; damage spreading from the opening breaks the far field only in the "
               "later eighths, an incident wave that breaks the rock mass by itself from the first):", ""] + origins
    md += ["", "**Sec. 5.4's thesis at the paper's rock mass** (at one PPV, is a higher frequency, with its higher "
           "acceleration pi f PPV, more damaging to the rock surface?), a step counted only beyond the two cells' "
           "combined seed scatter, and again paired by seed (a seed's cells share their sample and static state):"]
    trends = [(label, unit, _steps(s, sel, _FREQUENCY_ROWS, key)) for key, unit, label in METRICS
              if key in THESIS_KEYS]
    for label, unit, trend in trends if trends[0][2] else []:
        md += ["", f"{label}{f' ({unit})' if unit else ''}:", ""] + trend
    md += [] if trends[0][2] else ["", "- no PPV of the grid has two of its frequency cells (run `drift_study`)."]
    by_ppv = [(label, unit, _steps(s, sel, _PPV_ROWS, key)) for key, unit, label in METRICS if key in THESIS_KEYS]
    if by_ppv[0][2]:
        md += ["", "**The same quantities against PPV at one frequency** (the incident stress rho Cp PPV, Eq. 6, and "
               "the pulse's energy grow with PPV), judged the same way:"]
        for label, unit, trend in by_ppv:
            md += ["", f"{label}{f' ({unit})' if unit else ''}:", ""] + trend
    own = wave_own(sel)
    if own:
        md += ["", "**The wave's own damage**: a cell's run less its frequency's no-wave baseline (nowave-f<Hz>: the "
               "same sample and static state, the dynamic stage as long, no wave), paired by seed. The static state at "
               "the in-situ tolerance is not at rest: undamped, it breaks bonds and can loosen a fragment by itself.",
               ""] + own
    springs = boundary_effect(sel)
    if springs:
        md += ["", "**The boundary as a loading system**: the in-situ reactions held as dead loads (the paper's "
               "boundary) do work on a rock mass that closes as it fails, a loading system of no stiffness; the "
               "viscous-spring boundary (dynamic.boundary = spring) resists that closure with the stiffness of the rock "
               "mass beyond, Lame's 2 G / r, and ext<g>-<cell> with that resistance at g of it (dynamic.exterior_stiffness: "
               "an exterior as damaged as the rock beside the sides, side_rock, left it). Each cell on more than one "
               "boundary, seed by seed (the static forces' work over the dynamic stage beside the incident pulse's "
               "energy):", ""] + springs
    if len(sel):
        md += ["", "The incident pulses (Eq. 10): at one PPV the peak acceleration rises with f and the energy the pulse "
               "carries falls as 1 / f (rho Cp v^2 integrated over the pulse, 3 rho Cp PPV^2 / (8 f); rho Cp = "
               f"{sel.impedance.mean() / 1e6:.2f} MPa s/m, the rock network's); Sec. 5.4's 1D law says a skin of one "
               "block edge at a free face ejects where 2 pi f PPV rho L exceeds the joints' tensile strength T (the "
               "rock's, as calibrated):", ""] + incident_pulses(
            sel.impedance.mean(), sel.density.mean(), sel.edge_length.mean(), sel.tensile_strength.mean())
        over = _overstress_lines(sel)
        md += ["", "The wall in compression, which Sec. 5.4's 1D law leaves out: at ka = 2 pi f a / Cp < 0.3 the "
               "opening sees the pulse as a slowly varying far field, and the springline's hoop stress of a circle, "
               "3 sv - sh (sv = syy + rho Cp v(t), sh = sxx + nu/(1 - nu) rho Cp v(t)), rises with v(t) to a peak "
               "set by the PPV alone; how long it stays above the UCS is a fixed share of the pulse, so it falls as "
               "1 / f (`wall_overstress`):", ""] + over if over else []
    (out / "drift_study.md").write_text("\n".join(md) + "\n")
    (out / "fig_drift_study.png").unlink(missing_ok=True)          # none for a table without the grid's cells
    if len(grid):
        study_figure(sel, s, out, f"{diameters} particle diameters per block edge, the cells {on_boundaries(grid)}")


# the study figure's panels: Sec. 5.4's quantities and the far-field share the flag reads
STUDY_FIGURE_KEYS = THESIS_KEYS + ("far_field_fraction",)
# PPV 2 m/s, 40 Hz's variants (Sec. 5.2's stress ratio, an S wave), drawn beside the base cell at 40 Hz
SIDE_CELLS = {"k0.5": "v", "k2": "^", "S": "D"}


def study_figure(sel: pd.DataFrame, s: pd.DataFrame, out: Path, subtitle: str):
    """fig_drift_study.png: each of STUDY_FIGURE_KEYS against the frequency, a line per PPV (mean and standard
    deviation over seeds, each seed a hollow marker beside it), the cells' twins on the other boundary dashed, and
    PPV 2 m/s's stress-ratio and S-wave cells beside the base at 40 Hz; a panel whose runs span more than 30 times
    on a log axis (a zero below it). Returns the (closed) figure."""
    labels = {k: (label, unit) for k, unit, label in METRICS}
    cells = s.set_index("cell")
    twin = sorted({m.group(0) for c in cells.index if (m := re.match(BOUNDARY_PREFIX, c))})
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5))
    for ax, key in zip(axes.ravel(), STUDY_FIGURE_KEYS):
        for n, v in enumerate(GRID_PPV):
            color = f"C{n}"
            # the cells at f, their seeds to the right; the twins to the left, their seeds as squares
            for prefix, style, shift in [("", "-", 1.2)] + [(p, "--", -1.2) for p in twin]:
                at = {prefix + _grid_cell(v, fq): float(fq) for fq in GRID_F}      # cell -> its frequency (Hz)
                present = [c for c in at if c in cells.index]
                if not present:
                    continue
                row = cells.loc[present]
                ax.errorbar(np.array([at[c] for c in present]) + (shift / 2 if prefix else 0), row[f"{key}_mean"],
                            yerr=row[f"{key}_std"].fillna(0), fmt="o" + style, color=color, capsize=3,
                            mfc=color if not prefix else "white",
                            label=f"PPV {v} m/s" + (f", {prefix[:-1]} twin" if prefix else ""))
                runs = sel[sel.cell.isin(present)]
                ax.plot(runs.cell.map(at) + shift, runs[key], "s" if prefix else "o", mfc="none", ms=3.5, color=color,
                        alpha=0.7)
        for cell, marker in SIDE_CELLS.items():
            if cell in cells.index:
                ax.errorbar([40 + 3], [cells.at[cell, f"{key}_mean"]], yerr=[np.nan_to_num(cells.at[cell, f"{key}_std"])],
                            fmt=marker, color="C1", mfc="white", capsize=3, label=f"{cell} (PPV 2 m/s, 40 Hz)")
        if key == "far_field_fraction":
            ax.axhline(FAR_FIELD_FLAG, color="0.4", lw=0.8, ls=":", label="flag: the wave breaks the far field")
        positive = sel.loc[sel[key] > 0, key]
        if len(positive) and positive.max() > 30 * positive.min():     # PPVs decades apart: each PPV's line readable
            ax.set_yscale("log", nonpositive="clip")                  # a bar reaching below zero ends at the axis
            ax.set_ylim(bottom=float(positive.min()) / 3)
        label, unit = labels[key]
        ax.set(xlabel="frequency (Hz)", ylabel=f"{label} ({unit})" if unit else label, xticks=[float(f) for f in GRID_F])
    axes[0, 0].legend(fontsize=7)
    axes[-1, -1].legend(fontsize=7)
    fig.suptitle(f"The drift at Table 1's blocks: the seeded study (mean and standard deviation over seeds; hollow "
                 f"markers: each seed)\n{subtitle}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "fig_drift_study.png", dpi=130)
    plt.close(fig)
    return fig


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
    _write_table(base, out / "drift_convergence.csv")
    s = summary(base, ["diameters", "domain"])
    at15 = s[s.domain < 20]
    settled = {label: settled_from(at15, k) for k, _, label in METRICS}
    md = ["## The drift at the paper's rock mass: convergence", "",
          "drift.toml (PPV 2 m/s, 40 Hz, P) at Table 1's blocks, each resolution with its rock recalibrated to the same "
          "macro targets (workflows/materials/drift-paper*.toml), 15.5 m and 25 m squares, "
          f"{on_boundaries(base)}; mean ± standard deviation over the seeds.", ""] + markdown_table(s, ["diameters", "domain"]) + [
          "", "Resolution (diameters per edge) from which each metric moves by less than its seed scatter (15.5 m): "
          + "; ".join(f"{k}: {v if v is not None else 'not settled'}" for k, v in settled.items()) + ".", "",
          depth_bound_note(base)]
    (out / "drift_convergence.md").write_text("\n".join(md) + "\n")
    shown = ("dynamic_broken_share", "wall_broken_share", "ejected_mass", "ejection_velocity_mean",
             "ejection_velocity_max", "energy_demand_max")  # resolution-free (not bond counts; not the bounded depth)
    keys = [m for m in METRICS if m[0] in shown]
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    for ax, (k, unit, label) in zip(axes.ravel(), keys):
        for dom, g in s.groupby("domain"):
            g = g.sort_values("diameters")
            line = ax.errorbar(g.diameters, g[f"{k}_mean"], yerr=g[f"{k}_std"].fillna(0), marker="o", capsize=3,
                               label=f"{dom:g} m square, mean")
            runs = base[base.domain == dom]                 # each seed, beside its resolution's mean
            ax.plot(runs.diameters + 0.12, runs[k], "o", mfc="none", ms=4, color=line[0].get_color(),
                    label=f"{dom:g} m square, each seed")
        ax.set(xlabel="particle diameters per block edge", ylabel=f"{label} ({unit})" if unit else label)
    axes[0, 0].legend()
    fig.suptitle("The drift at Table 1's blocks against resolution and domain (mean and standard deviation over seeds)")
    fig.tight_layout()
    fig.savefig(out / "fig_drift_convergence.png", dpi=130)
    plt.close(fig)


def rock(table: pd.DataFrame, runs: Path, engine: str, out: Path) -> None:
    """drift.toml's cell at the study's resolution and domain, seed by seed (what `make paper` runs)."""
    sel = study_runs(table)
    sel = sel[sel.cell == "base"].sort_values("seed")
    _write_table(sel, out / "drift_rock.csv")
    s = summary(sel, ["cell"])
    per_seed = sel.assign(cell=[f"seed {k}" for k in sel.seed])
    per_seed = summary(per_seed, ["cell"])
    flagged = bool(flagged_cells(s))
    md = ["## The drift at the paper's rock mass", "",
          "drift.toml (PPV 2 m/s, 40 Hz, P wave, sxx = syy) at Table 1's 0.25 m blocks, 4 particle diameters per mean "
          "block edge (r = 0.03 m), its rock calibrated at that resolution (workflows/materials/drift-paper.toml), the "
          f"15.5 m square, on {engine.upper()}, {on_boundaries(sel)}; seeds 1-{int(sel.seed.max()) if len(sel) else 0} (packing s, Voronoi s + 1), "
          "the last row their mean ± standard deviation. The PPV x f grid, stress ratios and S wave over three seeds "
          "(`drift_study`) and the convergence over resolution and domain (`drift_convergence`) are workflow targets for "
          "a cluster (README, \"The drift at the paper's rock mass\"); their sections follow where they have been run. "
          "4 diameters is a time budget's choice, not a converged one: in the convergence runs the ejected mass has "
          "not settled there (at 6 diameters, over five seeds on the dead load, it is less than half of 4's; README, "
          "\"Convergence with the plugin's contacts\").", ""]
    md += markdown_table(pd.concat([per_seed, s.assign(cell="mean ± std")]), ["cell"]) + ["", depth_bound_note(sel)]
    first = runs / engine / "drift-paper-rock" / sel.tag.iloc[0]
    case = json.loads((first / "params.json").read_text())["case"]
    net = json.loads((first / "metrics.json").read_text())["network"]
    incident = net["density"] * net["cp"] * case["input"]["ppv"]            # Eq. 6: v = C eps, sigma = rho C v (Pa)
    sv, sh = case["insitu"]["syy"] + incident, case["insitu"]["sxx"] + net["lateral"] * incident
    rock_mass = _rock(case)
    ucs = rock_mass["ucs"]
    demand, _ = wall_overstress(case["insitu"]["sxx"], case["insitu"]["syy"], net["density"] * net["cp"], net["lateral"],
                                ucs, case["input"]["ppv"], case["input"]["frequency"])           # 3 sv - sh at the peak
    origins = _origin_lines(sel, ["base"] if flagged else [])
    md += ["", ("**The damage reaches the square's sides.** " if flagged else "") +
           f"{s.far_field_fraction_mean.iloc[0]:.0%} of the bonds the wave breaks lie nearer the boundary than the "
           "opening. The wave is Eq. 10's one-signed pulse: it only compresses, adding rho Cp PPV = "
           f"{incident / 1e6:.1f} MPa (Eq. 6, sigma = rho C v) vertically and nu/(1 - nu) of it laterally to the in-situ "
           f"{case['insitu']['syy'] / 1e6:g} MPa. Quasi-statically (ka = 2 pi f a / Cp < 0.3) the springline hoop stress "
           f"of a circle would be 3 sv - sh = {demand / 1e6:.0f} MPa against the rock's UCS of {ucs / 1e6:.1f} MPa "
           f"(workflows/materials/{case['material']['micro']}.toml): the walls fail "
           "while the pulse rises, and the failure runs out sideways as a band from the springlines to the side "
           "boundaries (the figure's map), breaking most of the bonds in it; the rest of the rock mass, under "
           f"{sv / 1e6:.0f} MPa by {sh / 1e6:.0f} MPa, loses a smaller share of its bonds. What the far-field share "
           "counts is that band where it reaches the square's sides: the domain, not the drift, bounds it.", "",
           ""] + (origins + [""] if origins else []) + beside_the_field(
               sel, runs / engine / "drift-paper-rock", case["input"]["ppv"], rock_mass["tensile_strength"], ucs, demand) + [
           "", "![the drift at the paper's rock mass](fig_drift_rock.png)"]
    (out / "drift_rock.md").write_text("\n".join(md) + "\n")
    rock_figure(sel, runs / engine / "drift-paper-rock", out)


def _bonds_by_place(run: Path):
    """Midpoints (m) of every bond at the excavated state, whether the wave broke it, and whether it stood when the
    wave arrived (neither excavated, state -1, nor broken in the static stages)."""
    xy = pd.read_csv(run / "static.csv")[["x_excavated", "y_excavated"]].to_numpy()
    bonds = pd.read_csv(run / "bonds.csv")
    ij = bonds[["i", "j"]].to_numpy(int)
    wave = ((bonds.state > 0) & (bonds.stage == 2)).to_numpy()
    return 0.5 * (xy[ij[:, 0]] + xy[ij[:, 1]]), wave, wave | (bonds.state == 0).to_numpy()


def wall_damage(run: Path, skin: float = WALL_SKIN) -> tuple[float, float]:
    """The share of the bonds within `skin` (m) of the opening's outline, standing when the wave arrived, that it
    broke; and the failure depth's bound in this sample (m): the failure depth rule (metrics.json's
    failure_depth_rule) applied to every standing bond, the farthest from the outline nearer the opening than the
    boundary. A failure depth at its bound measures the domain, not the damage."""
    mid, wave, standing = _bonds_by_place(run)
    params = json.loads((run / "params.json").read_text())
    line = np.asarray(params["outline"]).reshape(-1, 2)
    sample = params["case"]["sample"]
    depth = wall_distance(line, mid)
    at_wall = standing & (depth < skin)
    bound = depth[standing & (depth < boundary_distance(mid, (sample["width"], sample["height"])))]
    return (float(wave[at_wall].mean()) if at_wall.any() else np.nan), (float(bound.max()) if len(bound) else np.nan)


def depth_bound_note(table: pd.DataFrame, within: float = 0.1) -> str:
    """How many runs' failure depth lies within `within` (m) of its bound (wall_damage)."""
    at = (table.failure_depth_bound - table.dynamic_failure_depth) < within
    bounds = ", ".join(f"{b:.2f} m in the {d:g} m square" for d, b in table.groupby("domain").failure_depth_bound.min().items())
    return (f"The failure depth's bound (its rule applied to every standing bond: the farthest rock nearer the opening "
            f"than the boundary; at least {bounds}): {int(at.sum())} of {len(table)} runs lie within {within:g} m of "
            "it" + (", and there the failure depth measures the domain, not the damage (the wall's share above says "
                    "how hard the rock at the surface was hit)." if at.any() else "."))


def broken_near(run: Path, radius: float) -> float:
    """Share of the bonds within `radius` (m) of the run's free-field gauge that the wave broke."""
    mid, wave, _ = _bonds_by_place(run)
    point = json.loads((run / "params.json").read_text())["free_field_point"]
    near = np.hypot(*(mid - np.asarray(point)).T) < radius
    return float(wave[near].mean())


def beside_the_field(sel: pd.DataFrame, folder: Path, ppv: float, tension: float, ucs: float, demand: float) -> list[str]:
    """The runs' ejection velocities, wall PPV and ejected mass beside the field observations of
    references/field.toml (mean ± standard deviation over the seeds); the rock mass's tensile strength and UCS and
    the quasi-static springline demand (Pa) for the closing sentence."""
    f = references.field()
    wall, free = sel.ppv_wall_max.to_numpy(float), sel.ppv_free_field.to_numpy(float)
    gauge = np.array([broken_near(folder / t, 1.0) for t in sel.tag])
    sig, sim = f["ejection_velocity"]["significant_events"], f["ejection_velocity"]["simulated_rockburst"]
    crit, site = f["wall_ppv"]["support_criterion"], f["wall_ppv"]["site_response"]
    brun = f["ejected_mass"]["brunswick_2000"]
    rows = [["ejection velocity, mass mean (m/s)", seeds_mean_sd(sel.ejection_velocity_mean),
             f"{sim['low']:g}-{sim['high']:g} measured in a simulated rockburst of a tunnel wall ({sim['confidence']}: {sim['citation']})"],
            ["ejection velocity, fastest fragment (m/s)", seeds_mean_sd(sel.ejection_velocity_max),
             f"{sig['low']:g}-{sig['high']:g} typical of significant ejection events, estimated ({sig['confidence']}: {sig['citation']})"],
            ["PPV at the wall, max (m/s)", seeds_mean_sd(wall),
             f"{crit['value']:g}: the support criterion from 58 monitored excavations, exceeded at times ({crit['confidence']}: {crit['citation']})"],
            [f"wall PPV / input PPV ({ppv:g} m/s)", seeds_mean_sd(wall / ppv),
             f"{site['value']:g} ± {site['scatter']:g}: skin PPV / the seismic network's PPV at the site ({site['confidence']}: {site['citation']})"],
            [f"free-field PPV / input PPV ({ppv:g} m/s)", seeds_mean_sd(free / ppv),
             "1 in intact rock (the model's elastic tests); the gauge, level with the opening a quarter of the width in "
             f"from the side, lies where the wave broke {seeds_mean_sd(100 * gauge)} % of the bonds within 1 m of it"
             + (": it reads failing rock" if np.mean(gauge) > FAR_FIELD_FLAG else "")],
            ["ejected mass (t/m)", seeds_mean_sd(sel.ejected_mass),
             f"{brun['mass'] / 1e3 / brun['length']:.0f} if the {brun['length']:g} m of a {brun['mass'] / 1e6:g} kt burst run along the "
             f"drift, an extreme case ({brun['confidence']}: {brun['citation']})"]]
    lines = ["**Beside the field** (references/field.toml; A = the work's own abstract, C = a later paper's paraphrase):", "",
             "| quantity | rockdyn, mean ± std over the seeds | field |", "|---|---|---|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    ratio = float(np.mean(wall / ppv))
    return lines + ["", f"Where this rock mass sits: the wave of {ppv:g} m/s that enters the model gives {np.mean(wall):.0f} m/s at the "
                    f"wall, {ratio:.1f} times the input, "
                    f"{'inside' if abs(ratio - site['value']) <= site['scatter'] else 'outside'} the field's site response of "
                    f"{site['value']:g} ± {site['scatter']:g}; but that wall PPV is {np.mean(wall) / crit['value']:.0f} times the {crit['value']:g} m/s that "
                    "supports are designed for and that the field's instruments recorded at most. By the model's own ratio, "
                    f"a {crit['value']:g} m/s wall corresponds to an input of about {crit['value'] / ratio:.2f} m/s: the PPVs of "
                    "Sec. 5.4 (1-3 m/s), read as the incident wave, lie beyond what the field records at a wall. The rock mass "
                    f"is weak against such a wave: a tensile strength of {tension / 1e6:.2f} MPa (Table 3's joints), a UCS of "
                    f"{ucs / 1e6:.1f} MPa against a {demand / 1e6:.0f} MPa quasi-static springline demand; the drift's answers "
                    "at these PPVs are those of a wall crushed to depth (the failure depth above), the field's severe end."]


def rock_figure(sel: pd.DataFrame, folder: Path, out: Path) -> None:
    """The first seed's map of the share of bonds the wave broke; energy demand around the perimeter and the
    ejection velocity distribution of every seed."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    for k, (tag, seed) in enumerate(zip(sel.tag, sel.seed)):
        d = folder / tag
        if k == 0:
            side = json.loads((d / "params.json").read_text())["case"]["sample"]["width"]
            mid, wave, _ = _bonds_by_place(d)
            span = [[0, side], [0, side]]
            every = np.histogram2d(*mid.T, bins=31, range=span)[0]
            broken = np.histogram2d(*mid[wave].T, bins=31, range=span)[0]
            im = axes[0].imshow((broken / np.maximum(every, 1)).T, origin="lower", extent=[0, side, 0, side],
                                vmin=0, vmax=1, cmap="magma_r")
            fig.colorbar(im, ax=axes[0], label="share of the bonds broken by the wave")
            axes[0].set(xlabel="x (m)", ylabel="y (m)", title=f"where the wave breaks bonds (seed {seed})")
        st = pd.read_csv(d / "stretches.csv")
        axes[1].plot(0.5 * (st.s_start + st.s_end), st.energy_demand, "o-", ms=3, label=f"seed {seed}")
        ej = pd.read_csv(d / "ejection.csv")
        axes[2].hist(ej.speed, bins=np.linspace(0, 16, 33), weights=ej.mass / 1000.0, histtype="step", label=f"seed {seed}")
    axes[1].set(xlabel="arc length from the right springline, anticlockwise (m)", ylabel="energy demand (kJ/m2)",
                title="support energy demand around the perimeter")
    axes[2].set(xlabel="ejection velocity (m/s)", ylabel="ejected mass (t/m)", title="ejection velocity distribution")
    for ax in axes[1:]:
        ax.legend(fontsize=7)
    fig.suptitle("drift.toml at Table 1's blocks (LAMMPS), seed by seed")
    fig.tight_layout()
    fig.savefig(out / "fig_drift_rock.png", dpi=130)
    plt.close(fig)


SIDE_KEYS = (("shear", "G, end over before"), ("constrained", "M, end over before"), ("shear_min", "softest side's G"),
             ("broken_share", "strips' bonds broken"))


def side_rock_of(run: Path) -> dict:
    """A run's side_rock (rockdyn.analysis.drift.side_rock): from its metrics.json, or, for a run made before the
    metric (2026-12-25), computed from its params.json and bonds.csv as the analysis does."""
    m = json.loads((run / "metrics.json").read_text())
    if m.get("side_rock"):
        return m["side_rock"]
    from rockdyn.analysis.drift import intact_at_wave_and_end, side_rock

    model = Model.from_json(json.loads((run / "params.json").read_text())["model"])
    return side_rock(model, *intact_at_wave_and_end(pd.read_csv(run / "bonds.csv")))


def exterior(table: pd.DataFrame, runs: Path, engine: str, out: Path, diameters: int) -> None:
    """drift_exterior.md / .csv: per study cell, the rock beside the square's sides at the end of the run (side_rock,
    mean ± standard deviation over seeds): how much of its stiffness it kept, which the far-field springs assume the
    exterior keeps whole (dynamic.exterior_stiffness = 1)."""
    sel = study_runs(table, diameters).copy()
    rows = [side_rock_of(runs / engine / "drift-paper-rock" / tag) for tag in sel.tag]
    for key, _ in SIDE_KEYS:
        sel[f"side_{key}"] = [r[key] for r in rows]
    sel[["tag", "cell", "seed", "boundary", "exterior"] + [f"side_{k}" for k, _ in SIDE_KEYS]].to_csv(
        out / "drift_exterior.csv", index=False)
    heads = ["cell", "boundary", "exterior springs (of 2 G / r)"] + [label for _, label in SIDE_KEYS] + ["seeds"]
    md = ["## The rock beside the square's sides at the end of the run", "",
          f"Table 1's 0.25 m blocks, {diameters} particle diameters per block edge, 15.5 m square, on LAMMPS: the strips "
          "an eighth of the side deep beside the four sides (the corners left out), their bonded network's secant "
          "moduli at the end of the run over those before the wave (rockdyn.analysis.drift.side_rock), mean over the "
          "sides; mean ± standard deviation over seeds. The far-field springs stand for an exterior that keeps 1.", "",
          "| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for (cell, boundary, share), g in sel.groupby(["cell", "boundary", "exterior"]):
        md.append("| " + " | ".join([cell, boundary, f"{share:g}" if boundary == "spring" else "none"]
                                     + [seeds_mean_sd(g[f"side_{k}"].tolist()) for k, _ in SIDE_KEYS]
                                     + [str(len(g))]) + " |")
    (out / "drift_exterior.md").write_text("\n".join(md) + "\n")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("rock", "study", "convergence", "exterior"))
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    ap.add_argument("--engine", default="lammps")
    ap.add_argument("--diameters", type=int, default=4,
                    help="study, exterior: the resolution, particle diameters per block edge")
    ap.add_argument("--tags", nargs="*", help="only these runs (the workflow's rule lists its own); default: all found")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(exist_ok=True)
    table = load(Path(args.runs), args.engine)
    if args.tags is not None and not table.empty:
        table = table[table.tag.isin(args.tags)]
    if table.empty:
        raise SystemExit(f"drift_study: no runs in {Path(args.runs) / args.engine / 'drift-paper-rock'}")
    if args.what == "rock":
        rock(table, Path(args.runs), args.engine, out)
    elif args.what == "study":
        study(table, out, args.diameters)
    elif args.what == "exterior":
        exterior(table, Path(args.runs), args.engine, out, args.diameters)
    else:
        convergence(table, out)


if __name__ == "__main__":
    main()
