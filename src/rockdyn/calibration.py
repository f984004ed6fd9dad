"""`rockdyn calibrate`: fit bond micro-parameters to the rock's macro properties with a few YADE runs.

Bonded-particle micro-parameters are not macro properties, so they are found, not typed in:
  1. Poisson's ratio is set by the bond shear ratio ks/kn (monotone): secant steps on ks/kn;
  2. the slope E' scales with the bond modulus (the joint springs in series make it slightly
     sub-linear): fixed-point steps E_b <- E_b * target / measured;
  3. the direct tensile strength fails through the joints and scales with the joint bond tensile
     strength: the same fixed-point steps.
All three are read off one direct tension run per iteration: it is quasi-static and elastic until
its peak (in compression the weak joints open in tension early and the fast loading rate of the
compression tests leaves a dynamic start), and it is the paper's own measure (Sec. 4.1).
The Mohr-Coulomb envelope (c, phi) is reported by the triaxial sweep, not fitted: with brittle
bonds a bonded-particle model reaches phi of the bond friction only approximately.
The result is a TOML material file with the achieved values and residual errors.
"""
from __future__ import annotations

import datetime
import math
from pathlib import Path

from . import materials
from ._paths import data_dir
from .cases import load_case
from .config import ConfigError, read_toml, toml_value
from .runner import run_case

TOLERANCE = {"modulus_2d": 0.02, "poisson": 0.03, "tensile_strength": 0.05}


def paper_targets() -> dict:
    """The paper's macro values: Sec. 4.1 slope and tensile strength, Table 6 Poisson's ratio."""
    from .references import paper

    return {"modulus_2d": paper()["static"]["tension_modulus"], "poisson": paper()["table6"]["poisson"],
            "tensile_strength": paper()["static"]["tensile_strength"]}


def calibrate(targets_file, out=None, work="runs/calibration", max_iter: int = 4) -> dict:
    """Run the calibration described in `targets_file`; write and return the material file's content."""
    spec = read_toml(Path(targets_file), "targets")
    defaults = paper_targets()
    targets = dict(defaults, **spec.get("targets", {}))
    unknown = set(targets) - set(defaults)
    if unknown:
        raise ConfigError(f"targets.{sorted(unknown)[0]}", f"unknown target; allowed: {', '.join(defaults)}")
    for k, v in targets.items():
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < v < math.inf):
            raise ConfigError(f"targets.{k}", f"must be a finite number > 0, got {v!r}")
    cases = spec.get("cases", {})
    tension_case = cases.get("tension", "direct-tension")
    overrides = spec.get("overrides", [])
    micro = materials.micro(spec.get("start", "table"), {})
    work = Path(work)
    log = []

    def run(kind, micro_now, tag):
        case = tension_case
        sets = list(overrides) + ["material.micro='table'"] + [f"material.override.{k}={toml_value(v)}" for k, v in micro_now.items()]
        m = run_case(load_case(case, sets), work / f"{len(log):02d}-{kind}-{tag}")
        log.append({"run": len(log), "kind": kind, **{k: m[k] for k in ("modulus_2d", "poisson", "peak_stress")}})
        return m

    # Each direct tension run (quasi-static, elastic until the peak: the paper's Sec. 4.1 measure)
    # gives all three: nu -> secant step on ks/kn, E' -> bond modulus, strength -> joint tensile strength.
    prev = None
    for it in range(max_iter):
        t = run("tension", micro, f"it{it}")
        err = {"poisson": t["poisson"] / targets["poisson"] - 1, "modulus_2d": t["modulus_2d"] / targets["modulus_2d"] - 1,
               "tensile_strength": t["peak_stress"] / targets["tensile_strength"] - 1}
        if all(abs(err[k]) <= TOLERANCE[k] for k in err):
            break
        a = micro["shear_ratio"]
        if prev is None or prev[1] == t["poisson"]:
            new_a = a * (1 + 2.0 * err["poisson"])          # nu falls as ks/kn rises
        else:
            a0, nu0 = prev
            new_a = a + (targets["poisson"] - t["poisson"]) * (a - a0) / (t["poisson"] - nu0)
        prev = (a, t["poisson"])
        micro["shear_ratio"] = float(min(1.0, max(0.01, new_a)))
        micro["bond_modulus"] *= targets["modulus_2d"] / t["modulus_2d"]
        micro["joint_tensile_strength"] *= targets["tensile_strength"] / t["peak_stress"]
    achieved = {"modulus_2d": t["modulus_2d"], "poisson": t["poisson"], "tensile_strength": t["peak_stress"]}
    errors = {k: achieved[k] / targets[k] - 1 for k in targets}
    path = Path(out) if out else data_dir("materials") / "calibrated.toml"
    lines = [f"# Calibrated bond micro-parameters, written by `rockdyn calibrate {targets_file}`",
             f"# on {datetime.date.today().isoformat()} from {len(log)} YADE runs of {tension_case}.",
             "# Not matched by fitting: the Mohr-Coulomb envelope (see the triaxial sweep in the report).", "", "[micro]"]
    lines += [f"{k} = {toml_value(v)}" for k, v in micro.items()]
    lines += ["", "[targets]"] + [f"{k} = {toml_value(v)}" for k, v in targets.items()]
    lines += ["", "[achieved]"] + [f"{k} = {toml_value(v)}" for k, v in achieved.items()]
    lines += ["", "[errors]   # achieved / target - 1"] + [f"{k} = {toml_value(round(v, 5))}" for k, v in errors.items()]
    lines.append("")
    for entry in log:
        lines += ["[[runs]]"] + [f"{k} = {toml_value(v)}" for k, v in entry.items()]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return {"path": str(path), "micro": micro, "targets": targets, "achieved": achieved, "errors": errors, "runs": log}
