"""Sweeps of the ejecting block (paper Sec. 5.4): the grid of joint strengths behind Figs 18-20, and the
threshold by bisection (Fig 17), each run in its own folder, all in one process (one job per f, PPV)."""
from __future__ import annotations

import json
import math
from pathlib import Path

from .cases import load_case
from .runner import run_case


def ejection_threshold(case_name, frequency: float, ppv: float, out, engine: str = "yade",
                       rel_tol: float = 0.005, start: float | None = None, sets: list[str] = ()) -> dict:
    """Smallest joint tensile strength (Pa) that holds the block, to `rel_tol`, by bisection.

    `start` is a first guess of the threshold: the bracket starts at start +- 5 % and widens (the upper
    end doubled until the block holds) if the runs say so; it only saves runs: the answer comes from the
    runs. `sets`: further overrides of the case (e.g. joint.position for another block length). Each run
    is kept in out/runNN; threshold.json also records the block and the rigid-block closed form.
    """
    from .cases.wave1d import lattice
    from .checker.analytic import ejection

    out = Path(out)
    frequency, ppv = float(frequency), float(ppv)
    log = []

    def ejected(sigma):
        m = run_case(load_case(case_name, list(sets) + _eject_sets(frequency, ppv, sigma)), out / f"run{len(log):02d}",
                     engine=engine)
        log.append({"tensile_strength": float(sigma), "ejected": bool(m["ejected"]), "ejection_velocity": m["ejection_velocity"]})
        return m["ejected"]

    def bracket():
        if start:                  # a guess near the answer: try start +- 5 % first
            if not ejected(0.95 * start):
                return 0.0, 0.95 * start
            lo, hi = 0.95 * start, 1.05 * start
        else:
            lo, hi = 0.0, 1e6
        while ejected(hi):         # widen until the block holds
            lo, hi = hi, 2 * hi
            if hi > 1e12:
                raise RuntimeError("no joint strength up to 1e12 Pa holds the block")
        return lo, hi

    lo, hi = bracket()
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ejected(mid) else (lo, mid)
    lat = lattice(load_case(case_name, list(sets) + _eject_sets(frequency, ppv, lo)))
    joint = lat["joint"]
    result = {"engine": engine, "frequency": frequency, "ppv": ppv, "threshold": 0.5 * (lo + hi),
              "bracket": [lo, hi], "rel_tol": rel_tol, "sets": list(sets), "block_length": joint["block_length"],
              "wavelength": lat["input"]["speed"] / frequency, "incident_stress": lat["input"]["impedance"] * ppv,
              "block_mass": joint["block_mass"], "joint_area": joint["area"],
              "rigid_block_threshold": ejection(frequency, ppv, 0.0, joint["block_mass"], joint["area"])["threshold"],
              "runs": log}
    (out / "threshold.json").write_text(json.dumps(result, indent=1))
    return result


def ejection_grid(case_name, frequency: str, ppv: str, fractions: list[str], out, engine: str = "yade",
                  sets: list[str] = ()) -> list[dict]:
    """Runs at joint tensile strengths = each fraction of the rigid-block threshold 2 pi f PPV m / A ("inf":
    unbreakable). The closed form only says where to sample; ejection is read off each run. `sets`: further
    overrides of the case (e.g. joint.position for another block). Run k goes to
    out/f{frequency}-ppv{ppv}-s{fraction}; returns their metrics."""
    f, v = float(frequency), float(ppv)
    star = rigid_block_threshold(case_name, f, v, sets)
    results = []
    for frac in fractions:
        sigma = math.inf if frac == "inf" else float(frac) * star
        results.append(run_case(load_case(case_name, list(sets) + _eject_sets(f, v, sigma)),
                                Path(out) / f"f{frequency}-ppv{ppv}-s{frac}", engine=engine))
    return results


def rigid_block_threshold(case_name, frequency: float, ppv: float, sets: list[str] = ()) -> float:
    """The rigid-block closed form 2 pi f PPV m / A (Pa) for the block of the case (with `sets` applied)."""
    from .cases.wave1d import lattice
    from .checker.analytic import ejection

    joint = lattice(load_case(case_name, list(sets) + [f"input.frequency={float(frequency)!r}", f"input.ppv={float(ppv)!r}"]))["joint"]
    return ejection(float(frequency), float(ppv), 0.0, joint["block_mass"], joint["area"])["threshold"]


def _eject_sets(frequency: float, ppv: float, sigma: float) -> list[str]:
    """--set overrides of one ejection run; it lasts the pulse (1/f) and the flight after it."""
    strength = "inf" if math.isinf(sigma) else repr(float(sigma))
    return [f"input.frequency={float(frequency)!r}", f"input.ppv={float(ppv)!r}", f"joint.tensile_strength={strength}",
            f"run.duration={0.01 + 1.3 / frequency!r}"]
