"""The drift, stage by stage, on both engines: results/bench_drift.csv (`make bench-drift`).

  python benchmarks/drift.py [--fidelity default|paper] [--engines yade_j1,lammps_r2] [--set KEY=VALUE ...]
                             [--tag NAME] [--update]

Runs workflows/cases/drift.toml (with the fidelity's overrides of workflows/fidelity/<fidelity>.toml and any --set)
once per engine, one after the other, and writes one row per engine run:
  particles, bonds, steps_insitu, steps_relax, steps_dynamic    the model and the steps each stage took,
  wall_insitu_s, wall_relax_s, wall_dynamic_s, wall_total_s     wall time of each stage (metrics stage_wall_time:
                       a stage ends when the engine announced it; the first includes the engine's start, the
                       last writing the outputs) and of the whole run (metrics wall_time, the sample's build not
                       included; build_s is that),
  psps_insitu, psps_relax, psps_dynamic    particles x steps / wall of each stage (particle-steps per second),
  static_broken_bonds, dynamic_broken_bonds, ejected_mass, energy_demand_max    what the run found, to see that a
                       faster run still models the same thing,
  cores, load_average_at_start, started, tag.
--update keeps the rows of earlier invocations with other tags. Take the figures from an idle machine.
"""
import argparse
import os
import time
from pathlib import Path

import pandas as pd

from rockdyn import load_case
from rockdyn.calibration import fidelity_sets
from rockdyn.cases import drift
from rockdyn.engines import lammps, yade

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "runs" / "bench-drift"
OUT = ROOT / "results" / "bench_drift.csv"
ENGINES = {"yade_j1": ("yade", 1), "yade_j2": ("yade", 2), "lammps_r1": ("lammps", 1), "lammps_r2": ("lammps", 2)}
STAGES = ("insitu", "relax", "dynamic")


def run_one(name: str, sets: list[str], tag: str) -> dict:
    engine, cores = ENGINES[name]
    case = load_case(ROOT / "workflows" / "cases" / "drift.toml", sets)
    started = time.time()
    spec = drift.spec(case)
    build = time.time() - started
    model = spec["model"]
    out = WORK / f"{tag}-{name}"
    load = os.getloadavg()[0]
    m = (yade.run_spec(case, spec, out, threads=cores, echo=True, replace=True) if engine == "yade" else
         lammps.run_spec(case, spec, out, ranks=cores, echo=True, replace=True))
    steps = dict(m["static_steps"])
    row = {"tag": tag, "engine": name, "cores": cores, "particles": len(model.particles.radius),
           "bonds": len(model.bonds.pairs), "build_s": build}
    for s in STAGES:
        n = steps.get(f"{s}_steps", m["steps"] - sum(steps.values()) if s == "dynamic" else 0)
        wall = m["stage_wall_time"].get(s, 0.0)
        row[f"steps_{s}"], row[f"wall_{s}_s"] = n, wall
        row[f"psps_{s}"] = row["particles"] * n / wall if wall > 0 else None
    row.update(wall_total_s=m["wall_time"], **{k: m.get(k) for k in ("static_broken_bonds", "dynamic_broken_bonds",
                                                                        "ejected_mass", "energy_demand_max")},
               load_average_at_start=load, started=time.strftime("%Y-%m-%d %H:%M", time.localtime(started)))
    return row


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fidelity", default="default", choices=("default", "paper"))
    ap.add_argument("--engines", default="yade_j1,lammps_r2", help=f"comma-separated, of {', '.join(ENGINES)}")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--tag", default=None, help="the rows' tag (default: the fidelity)")
    ap.add_argument("--update", action="store_true", help="keep the rows of earlier invocations with other tags")
    args = ap.parse_args(argv)
    names = args.engines.split(",")
    unknown = [n for n in names if n not in ENGINES]
    if unknown:
        ap.error(f"--engines: {', '.join(unknown)} not one of {', '.join(ENGINES)}")
    tag = args.tag or args.fidelity
    sets = fidelity_sets(args.fidelity, "drift") + args.sets     # the fidelity's [drift] overrides, then --set
    rows = []
    for name in names:
        print(f"bench-drift: {name} ({tag})", flush=True)
        rows.append(run_one(name, sets, tag))
        print(pd.DataFrame(rows[-1:]).T.to_string(header=False), flush=True)
    table = pd.DataFrame(rows)
    if args.update and OUT.exists():
        old = pd.read_csv(OUT)
        table = pd.concat([old[old.tag != tag], table], ignore_index=True)
    OUT.parent.mkdir(exist_ok=True)
    table.to_csv(OUT, index=False)
    print(f"bench-drift: {OUT}")


if __name__ == "__main__":
    main()
