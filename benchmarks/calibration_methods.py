"""Calibration methods compared by measurement (issue 21): rockdyn's Newton-Broyden fit against
scipy.optimize.least_squares (trust-region, finite-difference Jacobian), the same targets, start, sample and seeds.

  python benchmarks/calibration_methods.py [--work runs/bench-calibration] [--seeds 2 3]
Prints, per method: YADE runs, wall time, and the residual of each target at its result. The problem: the paper's
targets (E', nu, tensile strength) from the paper's tables mapped directly ('table'), on the small test sample.
"""
import argparse
import math
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from rockdyn import materials
from rockdyn.calibration import KNOB_OF, Evaluator, fit, knobs_of, micro_of, read_spec

SMALL = ["sample.width=0.5", "sample.height=1.0", "sample.mean_radius=0.025", "sample.porosity=0.19"]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--work", default="runs/bench-calibration")
    ap.add_argument("--seeds", nargs="+", type=int, default=[2, 3])
    args = ap.parse_args()
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    spec_file = work / "targets.toml"
    spec_file.write_text("overrides = [" + ", ".join(f'"{o}"' for o in SMALL) + "]\n"
                         f"[fit]\nseeds = {args.seeds}\nstart = 'table'\nmax_iterations = 8\nmeasure_ucs = false\n")
    spec = read_spec(spec_file)
    names = [k for k in ("modulus_2d", "poisson", "tensile_strength") if k in spec["targets"]]
    knobs = [KNOB_OF[k] for k in names]
    rows = []

    t0 = time.monotonic()
    res = fit(spec, work / "newton")
    best = res["best"]
    rows.append(("Newton-Broyden (rockdyn)", len(res["log"]), time.monotonic() - t0,
                 {k: best["mean"][k] / spec["targets"][k] - 1 for k in names}, res["verdict"]))

    start = materials.micro("table", {})
    evaluate = Evaluator(spec, work / "least-squares", need_ucs=False)
    t0 = time.monotonic()
    seen = {}

    class Done(Exception):
        """The first evaluation within every tolerance: the same stopping rule as rockdyn's fit."""

    def residual(x):
        micro = micro_of(dict(zip(knobs, np.exp(x))), start)
        r = evaluate(micro, f"e{len(seen)}")
        seen[len(seen)] = r
        # scaled by the tolerances: within them when every |component| <= 1
        f = np.array([math.log(r["mean"][k] / spec["targets"][k]) / spec["tolerances"][k] for k in names])
        if np.max(np.abs(f)) <= 1:
            raise Done
        return f

    x0 = np.log([knobs_of(start, start)[k] for k in knobs])
    try:
        sol = least_squares(residual, x0, diff_step=0.05, max_nfev=40,
                            bounds=(np.log([1e-3, 0.01, 1e-3]), np.log([1e3, 1.0, 1e3])))
        verdict = f"stopped without reaching the tolerances, status {sol.status}"
    except Done:
        verdict = "converged"
    last = seen[len(seen) - 1]
    err = {k: last["mean"][k] / spec["targets"][k] - 1 for k in names}
    rows.append(("scipy least_squares (trf, 2-point Jacobian)", len(evaluate.log), time.monotonic() - t0, err,
                 f"{verdict}, {len(seen)} evaluations"))
    for name, runs, wall, err, verdict in rows:
        print(f"{name}: {runs} YADE runs, {wall:.0f} s; residuals " +
              ", ".join(f"{k} {100 * v:+.2f} %" for k, v in err.items()) + f"; {verdict}")


if __name__ == "__main__":
    main()
