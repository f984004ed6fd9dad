"""rockdyn benchmarks, printed as ratios measured in one run (results/bench.csv).

  python benchmarks/run.py [--large] [--sizes 50000] [--paper]
1. throughput of the bonded Voronoi sample (particle-steps per second), N ~ 2k and 10k (50k with
   --large), 1 and 2 YADE threads: a direct-tension run with a fixed number of steps;
2. overhead: rockdyn's run of the same model (recorders, bond scans, progress) against a bare
   YADE script (benchmarks/bare_static.py), same steps, same machine, one after the other:
   overhead_ratio counts all of `rockdyn run` (sample generation, post-processing), yade_overhead_ratio
   only the YADE process (both include YADE's start-up and the bonding step);
3. the checker's ejection sweep (90 runs) wall time, and the YADE/checker time ratio of one case;
4. with --paper: wall time of the paper workflow (snakemake --forceall, all cores).
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

from rockdyn import check_case, load_case, run_case
from rockdyn.engines import yade as engine

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "runs" / "bench"


def sample_for(n):
    """A sample of about n particles at mean radius 0.02 m (porosity 0.18), height = 2 x width."""
    w = math.sqrt(n * math.pi * 0.02 ** 2 * 1.03 / (0.82 * 2))
    return [f"sample.width={w:.3f}", f"sample.height={2 * w:.3f}"]


def rockdyn_run(n, threads, steps):
    case = load_case("direct-tension", sample_for(n) + ["test.stop_drop=0"])
    from rockdyn.cases import static
    spec = static.spec(case)
    rate = case.params["test"]["strain_rate"]
    # a fixed step count: max_strain such that the run lasts `steps` steps
    # records every 100 steps, as the paper's static runs do (40k-80k steps, 400 records)
    case = load_case("direct-tension", sample_for(n) + ["test.stop_drop=0", f"test.max_strain={steps * spec['model'].run.dt * rate!r}",
                                                        f"run.records={max(10, steps // 100)}"])
    out = WORK / f"n{n}-j{threads}"
    t0 = time.time()
    m = run_case(case, out, threads=threads)
    return out, m, time.time() - t0


def bare_run(run_dir, steps, threads):
    shutil.copyfile(ROOT / "benchmarks" / "bare_static.py", run_dir / "bare_static.py")
    t0 = time.time()
    res = subprocess.run(engine.command(threads, "bare_static.py", str(steps)), cwd=run_dir,   # launched as rockdyn's runs
                         env=dict(os.environ, OMP_NUM_THREADS=str(threads)), capture_output=True, text=True, timeout=7200)
    total = time.time() - t0
    line = [l for l in res.stdout.splitlines() if l.startswith("BARE")]
    if not line:
        raise RuntimeError(res.stdout[-2000:] + res.stderr[-2000:])
    return float(line[0].split("wall=")[1]), total


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--large", action="store_true", help="also N ~ 50k")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench.csv"), help="CSV to write (default results/bench.csv)")
    ap.add_argument("--sizes", help="particle counts to run, comma separated (default 2000,10000; --large adds 50000)")
    ap.add_argument("--paper", action="store_true", help="also time the whole paper workflow")
    args = ap.parse_args()
    rows = []
    sizes = [int(n) for n in args.sizes.split(",")] if args.sizes else [2000, 10000] + ([50000] if args.large else [])
    for n in sizes:
        steps = 3000 if n <= 10000 else 1000
        for threads in (1, 2):
            out, m, total = rockdyn_run(n, threads, steps)
            steps_done = m["steps"]
            bare_loop, bare_total = bare_run(out, steps_done, threads)
            loop = m["wall_time"]
            rows.append({"benchmark": "throughput", "particles": m["particles"], "threads": threads, "steps": steps_done,
                         "rockdyn_wall": total, "rockdyn_yade_wall": loop, "bare_loop_wall": bare_loop, "bare_total_wall": bare_total,
                         "particle_steps_per_s_rockdyn": m["particles"] * steps_done / loop,
                         "particle_steps_per_s_bare": m["particles"] * steps_done / bare_loop,
                         "overhead_ratio": total / bare_total,                 # incl. sample generation and post-processing
                         "yade_overhead_ratio": loop / bare_total})            # the YADE run alone, same model
            print(rows[-1], flush=True)
    # checker sweep and one case on both engines
    t0 = time.time()
    for f in (20.0, 40.0, 60.0):
        for ppv in (1.0, 2.0, 3.0):
            for frac in (0, 0.2, 0.4, 0.6, 0.8, 0.9, 0.97, 1.03, 1.1, math.inf):
                star = 2 * math.pi * f * ppv * 607.5
                sigma = "inf" if math.isinf(frac) else repr(frac * star)
                check_case(load_case("eject", [f"input.frequency={f}", f"input.ppv={ppv}", f"joint.tensile_strength={sigma}",
                                               f"run.duration={0.01 + 1.3 / f}"]), WORK / "checker-sweep")
    rows.append({"benchmark": "checker ejection sweep (90 runs)", "rockdyn_wall": time.time() - t0})
    t0 = time.time()
    run_case(load_case("table5"), WORK / "table5-yade")
    ty = time.time() - t0
    t0 = time.time()
    check_case(load_case("table5"), WORK / "table5-checker")
    rows.append({"benchmark": "table5: YADE run / checker run", "rockdyn_wall": ty, "overhead_ratio": ty / (time.time() - t0)})
    if args.paper:
        t0 = time.time()
        subprocess.run([sys.executable, "-m", "snakemake", "-s", "workflows/Snakefile", "--cores", "all", "--forceall", "-q"],
                       cwd=ROOT, check=True)
        rows.append({"benchmark": "paper workflow (default fidelity, all cores)", "rockdyn_wall": time.time() - t0})
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_csv(args.out, index=False)
    print(pd.DataFrame(rows).to_string())


if __name__ == "__main__":
    main()
