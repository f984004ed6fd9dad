"""YADE against LAMMPS on the same model: results/bench_engines.csv and results/bench_engines.png (`make bench-engines`).

  python benchmarks/engines.py [--sizes 10000,50000,200000] [--repeat 1] [--steps S]

For each particle count N, the direct-tension model of benchmarks/run.py (build, shorten, steps_for: a bonded
Voronoi sample, mean radius 0.02 m, height = 2 x width) is built once, shortened to one step count and run by
  yade_j1, yade_j2       rockdyn's YADE engine (static2d.py) on 1 and 2 OpenMP threads,
  lammps_r1, lammps_r2   rockdyn's LAMMPS engine (BPM) serial and on 2 MPI ranks,
one after the other, the order reversed between repeats; the best of the repeats is kept:
  loop_s_E            wall time of the stepping alone (YADE: O.run; LAMMPS: its own "Loop time"),
  psps_E              particle-steps per second (N x steps / loop wall),
  psps_per_core_E     psps_E / cores (threads or ranks),
  ratio_lammps_yade_1core, ratio_lammps_yade_2cores   LAMMPS / YADE particle-steps per second at equal cores,
  stress_end_E        the axial stress (Pa) at the end of the shortened run (t_end: the last time recorded by all four),
  stress_diff_1core, stress_diff_2cores   |LAMMPS - YADE| / |YADE| of that stress: both engines model the same thing,
  load_average_at_start, started   of the invocation that measured the row (--update keeps rows of earlier ones),
  failed_attempts_E   runs that failed and were run once more (a second failure stops the benchmark),
  cpu_share_E         CPU time of the best run's processes / (their wall time x cores): well below 1, the run
                      waited for the CPU (a busy machine; the whole process, setup included, so a little below 1 idle).
The issue's goal is 2 M particle-steps/s per core (the dashed line of the plot). The machine's core count and
load average (at the start, and at the start of each N) are written beside the numbers: take them from an idle
machine.
"""
import argparse
import importlib.util
import math
import os
import platform
import resource
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rockdyn.engines import lammps, yade
from rockdyn.errors import RunFailed

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "runs" / "bench-engines"
SIZES = (10000, 50000, 200000)
GOAL = 2e6                       # particle-steps per second per core (the goal)
CORES = (1, 2)
ENGINES = [(f"yade_j{c}", "yade", c) for c in CORES] + [(f"lammps_r{c}", "lammps", c) for c in CORES]

_spec = importlib.util.spec_from_file_location("bench_run", Path(__file__).with_name("run.py"))
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)          # build, shorten, steps_for of `make bench`


def _children_cpu():
    """CPU seconds (user + system) of the finished child processes (YADE, lmp, mpiexec and its ranks)."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_one(engine, cores, case, spec, out):
    """One run of the built model: (loop wall s, steps run, its axial stress history (t, Pa), metrics)."""
    if engine == "yade":
        m = yade.run_spec(case, spec, out, threads=cores, echo=False, replace=True)
    else:
        m = lammps.run_spec(case, spec, out, echo=False, replace=True, ranks=cores)
    hist = pd.read_csv(out / "histories.csv")
    return m["loop_wall_time"], m["steps"], (hist.t.to_numpy(), hist.axial_stress.to_numpy()), m


def engines_row(n, repeat, steps=None):
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    case, spec, phases = bench.build(n)
    build_s = time.perf_counter() - t0
    particles = len(spec["model"].particles.radius)
    steps = steps or bench.steps_for(particles)
    bench.shorten(case, spec, steps)
    print(f"  built N={particles} ({len(spec['model'].bonds.pairs)} bonds) in {build_s:.1f} s; {steps} steps per run, "
          f"load average {load:.2f}", flush=True)
    row = dict(n=n, particles=particles, bonds=len(spec["model"].bonds.pairs), steps=steps, repeats=repeat, dt=spec["model"].run.dt,
               build_s=build_s, **phases, load_average_at_n=load)
    best, history = {}, {}
    for r in range(repeat):
        for key, engine, cores in (ENGINES if r % 2 == 0 else ENGINES[::-1]):
            out = WORK / f"n{n}-{key}"
            for attempt in (1, 2):         # a run killed from outside (a shared machine) is run once more
                t1, c1 = time.perf_counter(), _children_cpu()
                try:
                    loop, ran, history[key], m = run_one(engine, cores, case, spec, out)
                    break
                except RunFailed as exc:
                    if attempt == 2:
                        raise
                    row[f"failed_attempts_{key}"] = row.get(f"failed_attempts_{key}", 0) + 1
                    print(f"  N={particles} {key} repeat {r + 1} FAILED, run once more: {str(exc).splitlines()[0]}", flush=True)
            wall, cpu = time.perf_counter() - t1, _children_cpu() - c1
            if ran < steps:
                raise RuntimeError(f"the {key} run of {particles} particles stopped after {ran} of {steps} steps ({out})")
            if loop < best.get(key, math.inf):
                best[key] = loop
                row[f"cpu_share_{key}"] = cpu / (wall * cores)   # of the best run: below ~0.9, the machine was busy
            print(f"  N={particles} {key} repeat {r + 1}: loop {loop:.2f} s (process {wall:.1f} s, CPU share {cpu / (wall * cores):.2f}), "
                  f"{particles * steps / loop / 1e6:.3f} M particle-steps/s, "
                  f"axial stress at t={history[key][0][-1]:.5g} s: {history[key][1][-1]:.5g} Pa, "
                  f"load {os.getloadavg()[0]:.2f}", flush=True)
    # the end of the run: the last time all four histories hold (YADE records every 100 steps from its bonding
    # step and once more at the end; LAMMPS every 100 steps of its clock, which starts at 1: its last row is a step
    # before YADE's last), each history interpolated there (it falls on a recorded row of each)
    row["t_end"] = min(t[-1] for t, _ in history.values())
    for key, (t, stress) in history.items():
        row[f"stress_end_{key}"] = float(np.interp(row["t_end"], t, stress))
    for key, engine, cores in ENGINES:
        row[f"loop_s_{key}"] = best[key]
        row[f"psps_{key}"] = particles * steps / best[key]
        row[f"psps_per_core_{key}"] = row[f"psps_{key}"] / cores
    for cores, name in zip(CORES, ("1core", "2cores")):
        y, l = f"yade_j{cores}", f"lammps_r{cores}"
        row[f"ratio_lammps_yade_{name}"] = row[f"psps_{l}"] / row[f"psps_{y}"]
        row[f"stress_diff_{name}"] = abs(row[f"stress_end_{l}"] - row[f"stress_end_{y}"]) / abs(row[f"stress_end_{y}"])
        print(f"  N={particles} {cores} core{'s' * (cores > 1)}: LAMMPS/YADE x{row[f'ratio_lammps_yade_{name}']:.2f}; "
              f"axial stress at t={row['t_end']:.5g} s YADE {row[f'stress_end_{y}']:.5g} Pa, LAMMPS {row[f'stress_end_{l}']:.5g} Pa "
              f"(differ by {100 * row[f'stress_diff_{name}']:.2f} %)", flush=True)
    row["load_average_after_n"] = os.getloadavg()[0]
    return row


def machine_text(load):
    cpu = next((l.split(":", 1)[1].strip() for l in Path("/proc/cpuinfo").read_text().splitlines()
                if l.startswith("model name")), "?")
    return (f"{platform.node()}: {cpu}, {os.cpu_count()} cores; YADE {yade.yade_version()}, LAMMPS {lammps.lmp_version()}; "
            f"load average at start {load:.2f} (take the numbers from an idle machine)")


def plot(df, path, machine):
    """Particle-steps/s against N (log x), the four engine/parallelism series; per core on the right. The goal
    (2 M per core) dashed."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    df = df.sort_values("particles")
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    styles = {"yade_j1": ("C0", "o-", "YADE, 1 thread"), "yade_j2": ("C0", "s--", "YADE, 2 threads"),
              "lammps_r1": ("C3", "o-", "LAMMPS, 1 rank"), "lammps_r2": ("C3", "s--", "LAMMPS, 2 MPI ranks")}
    for ax, prefix, title in ((axes[0], "psps_", "particle-steps per second"),
                              (axes[1], "psps_per_core_", "particle-steps per second per core")):
        for key, (colour, style, label) in styles.items():
            ax.semilogx(df.particles, df[prefix + key] / 1e6, style, color=colour, label=label)
        ax.axhline(GOAL / 1e6, color="k", ls="--", lw=1, label="goal: 2 M particle-steps/s per core")
        if prefix == "psps_":
            ax.axhline(2 * GOAL / 1e6, color="grey", ls=":", lw=1, label="goal x 2 cores")
        ax.set_xlabel("particles N")
        ax.set_ylabel(f"{title} (millions)")
        ax.set_ylim(bottom=0)
        ax.set_title(f"direct tension, bonded Voronoi: {title}", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(machine, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default=",".join(map(str, SIZES)), help="particle counts, comma separated (default %(default)s)")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each (N, engine, cores), the best kept (default 1)")
    ap.add_argument("--steps", type=int, help="steps of every timed run (default benchmarks/run.py's steps_for)")
    ap.add_argument("--update", action="store_true",
                    help="keep the rows of --out of the other sizes (a long benchmark measured a size at a time)")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench_engines.csv"), help="CSV (default results/bench_engines.csv)")
    ap.add_argument("--plot", default=str(ROOT / "results" / "bench_engines.png"), help="figure (default results/bench_engines.png)")
    args = ap.parse_args()
    sizes = [int(n) for n in args.sizes.split(",")]
    load = os.getloadavg()[0]
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    machine = machine_text(load)
    print(machine, flush=True)
    kept = pd.DataFrame()
    if args.update and Path(args.out).exists():
        kept = pd.read_csv(args.out)
        kept = kept[~kept.n.isin(sizes)]
        print(f"kept from {args.out}: N ~ {', '.join(map(str, kept.n))}", flush=True)
    rows = []
    for n in sizes:
        print(f"N ~ {n}", flush=True)
        rows.append(engines_row(n, args.repeat, args.steps))
        df = pd.DataFrame(rows)            # written after every N: a long run leaves what it measured
        df["nproc"] = os.cpu_count()
        df["load_average_at_start"] = load
        df["started"] = started
        df["yade_version"] = yade.yade_version()
        df["lammps_version"] = lammps.lmp_version()
        df = pd.concat([kept, df], ignore_index=True).sort_values("n")
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        df.to_csv(args.out, index=False, float_format="%.6g")
        loads = sorted(set(df.load_average_at_start))
        plot(df, args.plot, machine if len(loads) == 1 else
             machine.replace(f"load average at start {load:.2f}", "load averages at start " + ", ".join(f"{x:.2f}" for x in loads)))
    cols = ["particles", "steps"] + [f"psps_{k}" for k, _, _ in ENGINES] + [f"psps_per_core_{k}" for k, _, _ in ENGINES] \
        + ["ratio_lammps_yade_1core", "ratio_lammps_yade_2cores", "stress_diff_1core", "stress_diff_2cores", "load_average_at_n"]
    with pd.option_context("display.width", 250, "display.max_columns", 40, "display.float_format", "{:.4g}".format):
        print(df[cols].to_string(index=False))
    bad = df[(df.stress_diff_1core > 0.05) | (df.stress_diff_2cores > 0.05)]
    if len(bad):
        print(f"WARNING: LAMMPS and YADE differ by more than 5 % on the axial stress at the end for N = "
              f"{', '.join(map(str, bad.particles))}")
    print(f"-> {args.out}, {args.plot}")


if __name__ == "__main__":
    main()
