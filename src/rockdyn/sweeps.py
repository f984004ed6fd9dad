"""Sweeps that need the answer of one run to choose the next: the ejection threshold by bisection."""
from __future__ import annotations

import json
import math
from pathlib import Path

from .config import load_case
from .runner import check_case, run_case


def ejection_threshold(case_name, frequency: float, ppv: float, out, engine: str = "yade",
                       rel_tol: float = 0.005, start: float | None = None) -> dict:
    """Smallest joint tensile strength (Pa) that holds the block, to `rel_tol`, by bisection.

    `start` is a first guess for the upper end of the bracket (doubled until the block holds);
    it only saves runs: the answer comes from the runs. Each run is kept in out/runNN.
    """
    out = Path(out)
    frequency, ppv = float(frequency), float(ppv)
    runner = run_case if engine == "yade" else check_case
    log = []

    def ejected(sigma):
        sets = [f"input.frequency={frequency!r}", f"input.ppv={ppv!r}", f"joint.tensile_strength={float(sigma)!r}",
                f"run.duration={0.01 + 1.3 / frequency!r}"]
        m = runner(load_case(case_name, sets), out / f"run{len(log):02d}")
        log.append({"tensile_strength": float(sigma), "ejected": bool(m["ejected"]), "ejection_velocity": m["ejection_velocity"]})
        return m["ejected"]

    lo, hi = 0.0, float(start or 1e6)
    while ejected(hi):
        lo, hi = hi, 2 * hi
        if hi > 1e12:
            raise RuntimeError("no joint strength up to 1e12 Pa holds the block")
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ejected(mid) else (lo, mid)
    result = {"engine": engine, "frequency": frequency, "ppv": ppv, "threshold": 0.5 * (lo + hi),
              "bracket": [lo, hi], "rel_tol": rel_tol, "runs": log}
    (out / "threshold.json").write_text(json.dumps(result, indent=1))
    return result
