"""rockdyn benchmarks: results/bench.csv and results/bench_scaling.png (`make bench`).

  python benchmarks/run.py [--sizes 2000,10000,50000,200000] [--million] [--repeat 3] [--extras] [--paper]

For each particle count N (a direct-tension sample of mean radius 0.02 m, height = 2 x width), the model is
built once (the kind's run spec: the sample and its bonds, the bond table, masses and time step), timed by phase:
  packing_s   the disc packing (samples.packing.pack),
  bonding_s   the Voronoi cells and the bonds (tessellation, cell of each particle, neighbour bonds, joint faces),
  model_s     the rest of the run spec (bond micro-parameters, masses, critical time step, groups);
then shortened to a fixed step count (no stop criterion is reached) and run, 1 and 2 YADE threads, by rockdyn
(its static2d.py script through the engine: recorders, bond scans, progress) and by the bare YADE script of the
same model (benchmarks/bare_static.py: same spheres, bonds and engines, nothing else), one after the other,
alternating the order of the thread counts between repeats; the best of the repeats is kept:
  rockdyn_loop_s_jT, bare_loop_s_jT   wall time of the stepping (O.run) alone, T threads,
  psps_rockdyn_jT, psps_bare_jT       particle-steps per second (N x steps / loop wall),
  overhead_jT                         rockdyn loop wall / bare loop wall (same model, same steps; two processes,
                                      so the machine's noise is in it),
  record_overhead_jT                  1 / (1 - rockdyn's recorder time / its loop wall), both timed in the one
                                      process: what rockdyn's recorders (bond scan, stresses) add to the stepping,
  speedup_rockdyn, speedup_bare       2-thread / 1-thread particle-steps per second.
--million adds N = 1M for the sample alone (packing and bonding, no YADE run). --extras adds the older rows:
the checker's ejection sweep (90 runs) and table5 on YADE against the checker. --paper times the paper workflow.
The load average of the machine is written beside the numbers: take them from an idle machine.
"""
import argparse
import math
import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rockdyn import check_case, load_case, run_case
from rockdyn.cases import static
from rockdyn.engines import yade as engine

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "runs" / "bench"
SIZES = (2000, 10000, 50000, 200000)
THREADS = (1, 2)


def sample_for(n):
    """--set options of a direct-tension sample of about n particles at mean radius 0.02 m (porosity 0.18),
    height = 2 x width."""
    w = math.sqrt(n * math.pi * 0.02 ** 2 * 1.03 / (0.82 * 2))
    return [f"sample.width={w:.3f}", f"sample.height={2 * w:.3f}"]


def steps_for(n):
    """Steps of a timed run: 3000 up to 16k particles, then about 5e7 particle-steps, at least 500."""
    return int(min(3000, max(500, 5e7 / n)))


def build(n):
    """The case and its run spec, built once; the wall times of its phases (s)."""
    case = load_case("direct-tension", sample_for(n) + ["test.stop_drop=0", "run.timeout=7200"])
    t0 = time.perf_counter()
    spec = static.spec(case)
    total = time.perf_counter() - t0
    s = spec["sample_stats"]
    return case, spec, {"packing_s": s["time_packing"], "bonding_s": s["time_bonding"],
                        "model_s": total - s["time_packing"] - s["time_bonding"]}


def shorten(case, spec, steps):
    """Make the model's run `steps` steps long, recorded every 100 steps as the paper's static runs are; the
    strain at its end stays below test.max_strain (raised if not), so that no stop criterion ends it early."""
    model = spec["model"]
    strain = steps * model.run.dt * case.params["test"]["strain_rate"]
    if strain >= model.extra["max_strain"]:
        model.extra["max_strain"] = 2 * strain
    model.run.steps = steps
    for rec in model.recorders:
        rec.every = 100


def rockdyn_run(case, spec, threads, out):
    """rockdyn's YADE run of the built model (the engine's path after the spec); (loop wall s, metrics)."""
    m = engine.run_spec(case, spec, out, threads=threads, echo=False)
    return m["loop_wall_time"], m


def bare_run(run_dir, steps, threads):
    """The bare script on the params.json of a rockdyn run folder: its loop wall (s)."""
    shutil.copyfile(ROOT / "benchmarks" / "bare_static.py", run_dir / "bare_static.py")
    res = subprocess.run(engine.command(threads, "bare_static.py", str(steps)), cwd=run_dir,   # launched as rockdyn's runs
                         env=dict(os.environ, OMP_NUM_THREADS=str(threads)), capture_output=True, text=True, timeout=7200)
    line = [l for l in res.stdout.splitlines() if l.startswith("BARE")]
    if not line:
        raise RuntimeError(res.stdout[-2000:] + res.stderr[-2000:])
    return float(line[0].split("wall=")[1])


def scaling_row(n, repeat, steps=None):
    case, spec, row = build(n)
    particles = len(spec["model"].particles.radius)
    steps = steps or steps_for(particles)
    shorten(case, spec, steps)
    best = {}
    for r in range(repeat):
        for threads in (THREADS if r % 2 == 0 else THREADS[::-1]):      # alternate the order between repeats
            out = WORK / f"n{n}-j{threads}"
            loop, m = rockdyn_run(case, spec, threads, out)
            if m["steps"] < steps:             # O.iter: the bonding step and the run's steps
                raise RuntimeError(f"the rockdyn run of {n} particles stopped after {m['steps']} of {steps} steps")
            bare = bare_run(out, steps, threads)
            for key, wall in ((f"rockdyn_loop_s_j{threads}", loop), (f"bare_loop_s_j{threads}", bare)):
                best[key] = min(best.get(key, math.inf), wall)
            share = m["record_wall_time"] / loop           # measured inside the one process: no machine noise
            best[f"record_share_j{threads}"] = min(best.get(f"record_share_j{threads}", math.inf), share)
            print(f"  N={particles} j{threads} repeat {r + 1}: rockdyn loop {loop:.3f} s, bare loop {bare:.3f} s", flush=True)
    row.update(benchmark="scaling", particles=particles, bonds=len(spec["model"].bonds.pairs), steps=steps, repeats=repeat)
    for threads in THREADS:
        row.update({f"rockdyn_loop_s_j{threads}": best[f"rockdyn_loop_s_j{threads}"], f"bare_loop_s_j{threads}": best[f"bare_loop_s_j{threads}"]})
    for threads in THREADS:
        for who in ("rockdyn", "bare"):
            row[f"psps_{who}_j{threads}"] = particles * steps / row[f"{who}_loop_s_j{threads}"]
    for threads in THREADS:
        row[f"overhead_j{threads}"] = row[f"rockdyn_loop_s_j{threads}"] / row[f"bare_loop_s_j{threads}"]
        # rockdyn's recorders (bond scan, stresses) as a factor on the stepping, timed in the same process
        row[f"record_overhead_j{threads}"] = 1 / (1 - best[f"record_share_j{threads}"])
    for who in ("rockdyn", "bare"):
        row[f"speedup_{who}"] = row[f"psps_{who}_j2"] / row[f"psps_{who}_j1"]
    return row


def sample_row(n):
    """The sample alone (no model, no YADE run): packing and bonding wall times."""
    case = load_case("direct-tension", sample_for(n))
    from rockdyn.samples import make_sample

    s = make_sample(case.params["sample"]).stats
    return {"benchmark": "sample only", "particles": s["particles"], "bonds": s["bonds"], "packing_s": s["time_packing"],
            "bonding_s": s["time_bonding"]}


def extra_rows():
    """The checker's ejection sweep (90 runs) and table5 on YADE / on the checker."""
    rows = []
    t0 = time.time()
    for f in (20.0, 40.0, 60.0):
        for ppv in (1.0, 2.0, 3.0):
            for frac in (0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.97, 1.03, 1.1, math.inf):
                star = 2 * math.pi * f * ppv * 607.5
                sigma = "inf" if math.isinf(frac) else repr(frac * star)
                check_case(load_case("eject", [f"input.frequency={f}", f"input.ppv={ppv}", f"joint.tensile_strength={sigma}",
                                               f"run.duration={0.01 + 1.3 / f}"]), WORK / "checker-sweep")
    rows.append({"benchmark": "checker ejection sweep (90 runs)", "wall_s": time.time() - t0})
    t0 = time.time()
    run_case(load_case("table5"), WORK / "table5-yade")
    ty = time.time() - t0
    t0 = time.time()
    check_case(load_case("table5"), WORK / "table5-checker")
    rows.append({"benchmark": "table5: YADE run / checker run", "wall_s": ty, "ratio": ty / (time.time() - t0)})
    return rows


def slope(n, t):
    """The log-log slope of t against n (least squares), NaN with fewer than two points."""
    ok = np.isfinite(t) & (t > 0)
    return float(np.polyfit(np.log(n[ok]), np.log(t[ok]), 1)[0]) if ok.sum() >= 2 else math.nan


def plot(df, path, machine):
    """Two panels: phase wall times against N (log-log, fitted slopes in the legend); particle-steps/s against N."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = df[df.benchmark == "scaling"].sort_values("particles")
    built = df[df.benchmark.isin(["scaling", "sample only"])].sort_values("particles")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    series = [(built, "packing_s", "packing", "o-"), (built, "bonding_s", "bonding (Voronoi cells + bonds)", "s-"),
              (built, "model_s", "rest of the model (bond table, masses, dt)", "^-")]
    if len(runs):
        runs = runs.assign(yade_1k=1000 * runs.rockdyn_loop_s_j1 / runs.steps)
        series.append((runs, "yade_1k", "YADE loop, 1 thread, per 1000 steps", "D-"))
    for data, col, label, style in series:
        d = data.dropna(subset=[col])
        if len(d):
            n, t = d.particles.to_numpy(float), d[col].to_numpy(float)
            k = slope(n, t)
            ax1.loglog(n, t, style, label=f"{label}: slope {k:.2f}" if math.isfinite(k) else label)
    ax1.set_xlabel("particles N")
    ax1.set_ylabel("wall time (s)")
    ax1.set_title("building and stepping the model")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=8)
    for threads, colour in zip(THREADS, ("C0", "C3")):
        for who, style in (("rockdyn", "o-"), ("bare", "s--")):
            col = f"psps_{who}_j{threads}"
            if col in runs:
                ax2.semilogx(runs.particles, runs[col] / 1e6, style, color=colour, label=f"{who}, {threads} thread{'s' * (threads > 1)}")
    ax2.axvline(engine.AUTO_THREADS_ABOVE, color="grey", ls=":", label=f"threads = 'auto': 2 above N = {engine.AUTO_THREADS_ABOVE}")
    ax2.set_xlabel("particles N")
    ax2.set_ylabel("particle-steps per second (millions)")
    ax2.set_ylim(bottom=0)
    ax2.set_title("YADE throughput: rockdyn against the bare script")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=8)
    fig.suptitle(machine, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def machine_text(load):
    cpu = next((l.split(":", 1)[1].strip() for l in Path("/proc/cpuinfo").read_text().splitlines() if l.startswith("model name")), "?")
    return (f"{platform.node()}: {cpu}, {os.cpu_count()} cores; YADE {engine.yade_version()}; "
            f"load average at start {load:.2f} (take the numbers from an idle machine)")


def threshold_note(runs):
    """Where 2 threads first beat 1 by 10 % in rockdyn's runs, against AUTO_THREADS_ABOVE."""
    runs = runs.sort_values("particles")
    gain = runs[runs.speedup_rockdyn >= 1.1]
    if not len(gain):
        return f"2 threads never beat 1 by 10 % here; AUTO_THREADS_ABOVE is {engine.AUTO_THREADS_ABOVE}"
    first = int(gain.particles.iloc[0])
    below = runs[runs.particles < first]
    where = f"from N = {first}" + (f" (not at N = {int(below.particles.iloc[-1])})" if len(below) else "")
    return (f"2 threads beat 1 by 10 % or more {where}: AUTO_THREADS_ABOVE (rockdyn/engines/yade.py, "
            f"now {engine.AUTO_THREADS_ABOVE}) belongs below that")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", help=f"particle counts of the YADE runs, comma separated (default {','.join(map(str, SIZES))})")
    ap.add_argument("--million", action="store_true", help="also N = 1M, packing and bonding only")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each (N, threads) pair, the best kept (default 1)")
    ap.add_argument("--steps", type=int, help="steps of every timed run (default 3000 up to 16k particles, then ~5e7 particle-steps)")
    ap.add_argument("--extras", action="store_true", help="also the checker's ejection sweep and table5 YADE/checker")
    ap.add_argument("--paper", action="store_true", help="also time the whole paper workflow")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench.csv"), help="CSV to write (default results/bench.csv)")
    ap.add_argument("--plot", default=str(ROOT / "results" / "bench_scaling.png"), help="figure (default results/bench_scaling.png)")
    args = ap.parse_args()
    sizes = [int(n) for n in args.sizes.split(",")] if args.sizes else list(SIZES)
    load = os.getloadavg()[0]
    rows = []
    for n in sizes:
        print(f"N ~ {n}", flush=True)
        rows.append(scaling_row(n, args.repeat, args.steps))
    if args.million:
        rows.append(sample_row(1_000_000))
    if args.extras:
        rows += extra_rows()
    if args.paper:
        t0 = time.time()
        subprocess.run([sys.executable, "-m", "snakemake", "-s", "workflows/Snakefile", "--cores", "all", "--forceall", "-q"],
                       cwd=ROOT, check=True)
        rows.append({"benchmark": "paper workflow (default fidelity, all cores)", "wall_s": time.time() - t0})
    df = pd.DataFrame(rows)
    df["load_average_at_start"] = load
    first = [c for c in ("benchmark", "particles", "bonds", "steps", "repeats") if c in df]
    df = df[first + [c for c in df if c not in first]]
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out, index=False, float_format="%.6g")
    plot(df, args.plot, machine_text(load))
    with pd.option_context("display.width", 250, "display.max_columns", 40, "display.float_format", "{:.4g}".format):
        print(df.drop(columns="load_average_at_start").to_string(index=False))
    built = df[df.benchmark.isin(["scaling", "sample only"])]
    for col in ("packing_s", "bonding_s"):
        d = built.dropna(subset=[col])
        print(f"log-log slope of {col} against N: {slope(d.particles.to_numpy(float), d[col].to_numpy(float)):.2f}")
    runs = df[df.benchmark == "scaling"]
    if len(runs):
        print(f"log-log slope of the YADE loop (1 thread) per step against N: "
              f"{slope(runs.particles.to_numpy(float), (runs.rockdyn_loop_s_j1 / runs.steps).to_numpy(float)):.2f}")
        print(threshold_note(runs))
    print(f"-> {args.out}, {args.plot}")


if __name__ == "__main__":
    main()
