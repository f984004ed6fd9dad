"""`rockdyn calibrate`: fit bond micro-parameters to a rock's macro properties with a few YADE runs.

Bonded-particle micro-parameters are not macro properties, so they are found, not typed in. Each target
has its own knob, the micro-parameter(s) that control it (sensitivities measured: README "Calibration"):
  modulus_2d (the plane-strain slope E')  <- stiffness: bond_modulus, joint_kn and joint_ks scaled together
                                             (linear elasticity: E' is proportional to it, nu is not changed);
  poisson                                <- shear_ratio (ks/kn of the bonds; nu falls as it rises);
  tensile_strength (direct tension peak)  <- joint_tensile_strength (tension fails through the joints);
  ucs (unconfined compression peak)       <- cohesion: intact_cohesion and joint_cohesion scaled together
                                             (compression fails the bonds in shear).
E', nu and the tensile strength are read off one direct-tension run (quasi-static, elastic until its peak,
the paper's Sec. 4.1 measure), the UCS off one compression run. Every iterate is the mean over a few
samples (Voronoi seeds, `fit.seeds`), so the targets are met by the mean and the seed scatter is recorded.
The fit is Newton steps in log space, y = ln(macro), x = ln(knob), with a Jacobian that starts from the
measured sensitivities (PRIOR_JACOBIAN) and is corrected by Broyden updates from the runs themselves; steps
are limited to a factor STEP_LIMIT and knobs to BOUNDS. It stops when every target is within its tolerance,
when a target cannot be reached (its knob at a bound and still pushed beyond it, or the macro value no
longer responding to it: the nearest reachable point is reported, the target named), or at the run budget.
The result is a TOML material file: micro-parameters, targets, tolerances, achieved means, seed scatter,
residuals, the fit's method, convergence, runs and wall time, and every iterate.
"""
from __future__ import annotations

import datetime
import math
import time
from pathlib import Path

import numpy as np

from . import materials
from ._paths import data_dir
from .cases import load_case
from .config import Field, read_toml, toml_value, validate_table
from .errors import ConfigError, RunFailed
from .runner import run_case

TARGETS = ("modulus_2d", "poisson", "tensile_strength", "ucs")
TOLERANCE = {"modulus_2d": 0.02, "poisson": 0.03, "tensile_strength": 0.05, "ucs": 0.05}   # relative, defaults

# knob -> the micro-parameters it scales together; target -> its knob
KNOBS = {"stiffness": ("bond_modulus", "joint_kn", "joint_ks"), "shear_ratio": ("shear_ratio",),
         "joint_tensile_strength": ("joint_tensile_strength",), "cohesion": ("intact_cohesion", "joint_cohesion")}
KNOB_OF = {"modulus_2d": "stiffness", "poisson": "shear_ratio", "tensile_strength": "joint_tensile_strength",
           "ucs": "cohesion"}
# allowed knob values: the ratio to the start (stiffness, strengths) or the value itself (shear_ratio, ks/kn)
BOUNDS = {"stiffness": (1e-3, 1e3), "shear_ratio": (0.01, 1.0), "joint_tensile_strength": (1e-3, 1e3),
          "cohesion": (1e-3, 1e3)}
STEP_LIMIT = math.log(4.0)      # a Newton step changes a knob by at most a factor 4
RESPONSE_FLOOR = 0.05           # |d ln(macro) / d ln(knob)| below this: the target no longer responds to its knob

# d ln(macro) / d ln(knob), measured by finite differences (+25 %) at the calibrated point on the paper's sample
# (direct-tension and ucs at default fidelity, Voronoi seed 2): README "Calibration". Rows TARGETS, columns the
# knobs of KNOB_OF in the same order. Only the starting estimate: the fit corrects it from its own runs.
PRIOR_JACOBIAN = {
    "modulus_2d": {"stiffness": 0.997, "shear_ratio": 0.126, "joint_tensile_strength": 0.009, "cohesion": 0.0},
    "poisson": {"stiffness": -0.007, "shear_ratio": -0.256, "joint_tensile_strength": 0.024, "cohesion": 0.0},
    "tensile_strength": {"stiffness": 0.037, "shear_ratio": 0.042, "joint_tensile_strength": 1.02, "cohesion": 0.0},
    "ucs": {"stiffness": -0.006, "shear_ratio": 0.17, "joint_tensile_strength": -0.005, "cohesion": 0.97},
}

_TARGET = {"modulus_2d": ("Pa", "plane-strain slope E' of direct tension"), "young": ("Pa", "Young's modulus E, "
           "plane strain: E' = E / (1 - nu^2), with poisson"), "poisson": ("", "Poisson's ratio (plane strain)"),
           "tensile_strength": ("Pa", "direct-tension peak"), "ucs": ("Pa", "unconfined compression peak")}
TARGET_RANGE = {"modulus_2d": (1e8, 1e12), "young": (1e8, 1e12), "poisson": (0.0, 0.5), "tensile_strength": (1e3, 1e9),
                "ucs": (1e4, 1e10)}

SCHEMA = {
    "targets": Field("record", {}, doc="macro targets: a number, the name of a material file (the value it achieved), "
                                      "or {value, tolerance}; missing ones: the paper's (modulus_2d, poisson, "
                                      "tensile_strength); ucs is fitted only when given"),
    "cases": Field("table", {}, table={
        "tension": Field("str", "direct-tension", doc="direct-tension case (E', nu, tensile strength)"),
        "compression": Field("str", "ucs", doc="unconfined compression case (UCS)"),
    }),
    "fit": Field("table", {}, table={
        "seeds": Field("record", [2, 3, 4], doc="Voronoi seeds (sample.voronoi_seed): every iterate is their mean"),
        "start": Field("str", "calibrated", doc="starting micro-parameters: 'table', a material file name or path"),
        "max_iterations": Field("int", 6, lo=1, hi=50, doc="the budget: iterates (each one run per seed and test)"),
        "measure_ucs": Field("bool", True, doc="measure the UCS at the result even when it is not a target"),
    }),
    "overrides": Field("record", [], doc="--set options for both cases (e.g. sample.mean_radius=0.03)"),
}


def paper_targets() -> dict:
    """The paper's macro values: Sec. 4.1 slope and tensile strength, Table 6 Poisson's ratio (no UCS is printed)."""
    from .references import paper

    return {"modulus_2d": paper()["static"]["tension_modulus"], "poisson": paper()["table6"]["poisson"],
            "tensile_strength": paper()["static"]["tensile_strength"]}


def read_spec(targets_file, overrides=(), fidelity: str | None = None) -> dict:
    """The validated calibration file: targets {name: value} (E' in place of E), tolerances, cases, fit, and
    the --set options of both cases (file, then fidelity, then `overrides`). Every error is a ConfigError naming
    the field and its allowed range, raised before any run."""
    raw = read_toml(Path(targets_file), "targets")
    spec = validate_table(raw, SCHEMA)
    given = raw.get("targets", {})
    if not isinstance(given, dict):
        raise ConfigError("targets", "must be a table of target = value or {value, tolerance}")
    allowed = ("modulus_2d", "young", "poisson", "tensile_strength", "ucs")
    values, tolerances = {}, {}
    for k, v in given.items():
        if k not in allowed:
            raise ConfigError(f"targets.{k}", f"unknown target; allowed: {', '.join(allowed)}")
        if isinstance(v, dict):
            extra = sorted(set(v) - {"value", "tolerance"})
            if extra or "value" not in v:
                raise ConfigError(f"targets.{k}", "must be a number or {value = ..., tolerance = ...}" +
                                  (f"; unknown field {extra[0]}" if extra else "; value missing"))
            if "tolerance" in v:
                t = v["tolerance"]
                if not _number(t) or not 0 < t <= 0.5:
                    raise ConfigError(f"targets.{k}.tolerance", f"relative tolerance must be in (0, 0.5], got {t!r}")
                tolerances["modulus_2d" if k == "young" else k] = float(t)
            v = v["value"]
        lo, hi = TARGET_RANGE[k]
        name = f"targets.{k}" + (".value" if isinstance(given[k], dict) else "")
        if isinstance(v, str) and k != "young":          # the value a material file achieved (its [achieved])
            from . import materialfile

            achieved = materialfile.read(v, name)["achieved"] or {}
            if achieved.get(k) is None:
                raise ConfigError(name, f"material file {v!r} records no achieved {k} ([achieved])")
            v = achieved[k]
        if not _number(v) or not lo < v < hi:
            raise ConfigError(name, f"{_TARGET[k][1]} must be a number in ({lo:g}, {hi:g}){' ' + _TARGET[k][0] if _TARGET[k][0] else ''}, got {v!r}")
        values[k] = float(v)
    if "young" in values and "modulus_2d" in values:
        raise ConfigError("targets.young", "give young (with poisson) or modulus_2d (E' = E / (1 - nu^2)), not both")
    if "young" in values:
        if "poisson" not in values:
            raise ConfigError("targets.young", "needs targets.poisson too: plane strain E' = E / (1 - nu^2)")
        values["modulus_2d"] = values.pop("young") / (1 - values["poisson"] ** 2)
    targets = dict(paper_targets(), **values)
    if "ucs" in targets and not targets["ucs"] > targets["tensile_strength"]:
        raise ConfigError("targets.ucs", f"must exceed targets.tensile_strength = {targets['tensile_strength']:g} Pa, "
                                         f"got {targets['ucs']:g}")
    seeds = spec["fit"]["seeds"]
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) and not isinstance(s, bool) and 0 <= s < 2 ** 31 for s in seeds) \
            or len(set(seeds)) != len(seeds):
        raise ConfigError("fit.seeds", f"must be a list of distinct integers in [0, 2^31), at least one, got {seeds!r}")
    if not isinstance(spec["overrides"], list) or not all(isinstance(o, str) and "=" in o for o in spec["overrides"]):
        raise ConfigError("overrides", f"must be a list of 'key=value' strings, got {spec['overrides']!r}")
    sets = list(spec["overrides"])
    if fidelity not in (None, "default"):
        sets = fidelity_sets(fidelity, spec["cases"]["tension"], "sample.") + sets
    sets += list(overrides)
    spec["targets"] = targets
    spec["tolerances"] = {k: tolerances.get(k, TOLERANCE[k]) for k in targets}
    spec["sets"] = sets
    for role, case in spec["cases"].items():       # both cases must load with the options, before any run
        load_case(case, sets + [f"sample.voronoi_seed={seeds[0]}"])
    return spec


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def fidelity_sets(fidelity: str, case: str, prefix: str = "") -> list:
    """The overrides of workflows/fidelity/<fidelity>.toml for `case` as KEY=VALUE (--set) strings, those whose key
    starts with `prefix` ("sample.": the resolution alone)."""
    folder = data_dir("fidelity")
    file = folder / f"{fidelity}.toml"
    if not file.is_file():
        known = ", ".join(sorted(p.stem for p in folder.glob("*.toml")))
        raise ConfigError("--fidelity", f"one of {known} (workflows/fidelity/*.toml), got {fidelity!r}")
    table = read_toml(file, "--fidelity").get(Path(case).stem, {})
    return [f"{k}={toml_value(v)}" for k, v in table.items() if k.startswith(prefix)]


def knobs_of(micro: dict, start: dict) -> dict:
    """Knob values of `micro`: shear_ratio itself, the others as the ratio to `start` (their first member)."""
    return {k: micro[m[0]] if k == "shear_ratio" else micro[m[0]] / start[m[0]] for k, m in KNOBS.items()}


def micro_of(knobs: dict, start: dict) -> dict:
    """Micro-parameters with the knobs applied to `start` (a knob scales all its members)."""
    out = dict(start)
    for k, v in knobs.items():
        for m in KNOBS[k]:
            out[m] = float(v) if k == "shear_ratio" else float(start[m] * v)
    return out


class Evaluator:
    """Runs the tests of one micro-parameter set on every seed; keeps the run log."""

    PEAK_AT_END = 0.95        # a peak at >= this fraction of test.max_strain is no peak: the test is run longer

    def _run(self, role: str, sets: list, name: str) -> dict:
        """One test; its max_strain at least 4 target strengths over the target E' (a stiff strong rock peaks later
        than the case's paper-rock default), tripled (twice at most) while the stress still rises at the end, and
        its history records as many per unit strain as the case's."""
        targets = self.spec["targets"]
        strength = targets.get("tensile_strength" if role == "tension" else "ucs")
        case = load_case(self.spec["cases"][role], sets)
        strain = base = case.params["test"]["max_strain"]
        if strength:
            strain = max(strain, 4 * strength / targets["modulus_2d"])
        for attempt in range(3):
            longer = [f"test.max_strain={min(strain, 0.2)!r}",      # the same record spacing in strain as the case's
                      f"run.records={min(100000, math.ceil(case.params['run']['records'] * min(strain, 0.2) / base))}"]
            m = run_case(load_case(self.spec["cases"][role], sets + longer), self.work / name, replace=True)
            if m["strain_at_peak"] < self.PEAK_AT_END * min(strain, 0.2):
                return m
            if attempt == 2 or strain >= 0.2:
                break
            strain *= 3
        raise RunFailed(f"calibration run {name} ({case.name}): the stress still rises at test.max_strain = "
                        f"{min(strain, 0.2):g}; no peak to calibrate to")

    def __init__(self, spec: dict, work: Path, need_ucs: bool):
        self.spec, self.work, self.need_ucs, self.log, self.wall = spec, Path(work), need_ucs, [], 0.0

    def __call__(self, micro: dict, tag: str, roles: tuple | None = None) -> dict:
        """Macro values per seed and their mean and standard deviation (ddof 1; 0 with one seed) from the tests
        `roles` (default: tension, and compression when the UCS is a target)."""
        roles = roles or (("tension", "compression") if self.need_ucs else ("tension",))
        per = {}
        for seed in self.spec["fit"]["seeds"]:
            sets = self.spec["sets"] + [f"sample.voronoi_seed={seed}", "run.threads=1", "material.micro='table'"]
            sets += [f"material.override.{k}={toml_value(v)}" for k, v in micro.items()]
            for role in roles:
                t0 = time.monotonic()
                m = self._run(role, sets, f"{len(self.log):03d}-{tag}-{role}-s{seed}")
                dt = time.monotonic() - t0
                self.wall += dt
                if role == "tension":
                    got = {"modulus_2d": m["modulus_2d"], "poisson": m["poisson"], "tensile_strength": m["peak_stress"]}
                else:
                    got = {"ucs": m["peak_stress"]}
                for k, v in got.items():
                    per.setdefault(k, []).append(float(v))
                self.log.append({"run": len(self.log), "iterate": tag, "case": role, "seed": seed,
                                 "wall_time": round(dt, 2), **got})
        mean = {k: float(np.mean(v)) for k, v in per.items()}
        std = {k: float(np.std(v, ddof=1)) if len(v) > 1 else 0.0 for k, v in per.items()}
        return {"mean": mean, "std": std, "per_seed": per}


def _knob_text(knob: str) -> str:
    members = KNOBS[knob]
    return knob if members == (knob,) else f"{knob} ({', '.join(members)})"


def fit(spec: dict, work: Path, measure: bool = False) -> dict:
    """Newton-Broyden iteration in log space (module docstring); returns the best iterate and the verdict.
    `measure`: evaluate fit.start only (verdict 'measured'), e.g. a material at another resolution."""
    targets, tol = spec["targets"], spec["tolerances"]
    names = [k for k in TARGETS if k in targets]
    knobs = [KNOB_OF[k] for k in names]
    start = materials.micro(spec["fit"]["start"], {}, "fit.start")
    evaluate = Evaluator(spec, work, need_ucs="ucs" in targets or (measure and spec["fit"]["measure_ucs"]))
    jac = np.array([[PRIOR_JACOBIAN[t][k] for k in knobs] for t in names])
    ylog_t = np.log([targets[k] for k in names])
    x = np.log([knobs_of(start, start)[k] for k in knobs])
    iterates, prev, verdict, reason = [], None, "budget", ""
    for it in range(spec["fit"]["max_iterations"]):
        knob_values = {k: float(v) for k, v in zip(knobs, np.exp(x))}
        micro = micro_of(knob_values, start)
        r = evaluate(micro, f"it{it}")
        y = np.log([r["mean"][k] for k in names])
        res = {k: r["mean"][k] / targets[k] - 1 for k in names}
        score = max(abs(res[k]) / tol[k] for k in names)
        iterates.append({"iterate": it, "micro": micro, "knobs": knob_values, **r, "residual": res, "score": score})
        if measure:
            verdict = "measured"
            break
        if score <= 1:
            verdict = "converged"
            break
        weak = []
        if prev is not None:                        # Broyden: make J reproduce the step just taken
            dx, dy = x - prev[0], y - prev[1]
            if np.dot(dx, dx) > 0:
                jac = jac + np.outer(dy - jac @ dx, dx) / np.dot(dx, dx)
            # no longer responding: its own secant and the updated Jacobian both say so, after a real step of its knob
            weak = [names[i] for i in range(len(names)) if abs(res[names[i]]) > tol[names[i]] and abs(dx[i]) > 0.05
                    and abs(dy[i] / dx[i]) < RESPONSE_FLOOR and abs(jac[i, i]) < RESPONSE_FLOOR]
        if weak:
            verdict = "unreachable"
            reason = "; ".join(f"{t}: its knob {_knob_text(KNOB_OF[t])} no longer moves it "
                               f"(d ln {t} / d ln {KNOB_OF[t]} = {jac[names.index(t), names.index(t)]:.3f})" for t in weak)
            break
        try:
            dx = np.linalg.solve(jac, ylog_t - y)
        except np.linalg.LinAlgError:
            dx = (ylog_t - y) / np.where(np.abs(np.diag(jac)) > 0, np.diag(jac), 1.0)
        dx *= min(1.0, STEP_LIMIT / max(np.max(np.abs(dx)), 1e-300))
        x_new = x + dx
        lo = np.log([BOUNDS[k][0] for k in knobs])
        hi = np.log([BOUNDS[k][1] for k in knobs])
        at_bound = [i for i in range(len(knobs)) if (x_new[i] < lo[i] and x[i] <= lo[i] + 1e-12)
                    or (x_new[i] > hi[i] and x[i] >= hi[i] - 1e-12)]
        pushed = [names[i] for i in at_bound if abs(res[names[i]]) > tol[names[i]]]
        if pushed:
            verdict = "unreachable"
            reason = "; ".join(f"{t}: its knob {_knob_text(knobs[names.index(t)])} is at its bound "
                               f"{math.exp(x[names.index(t)]):.4g} and the target needs it beyond" for t in pushed)
            break
        prev = (x, y)
        x = np.clip(x_new, lo, hi)
    best = min(iterates, key=lambda d: d["score"])
    if verdict == "budget":
        reason = f"not within tolerance after {len(iterates)} iterates (fit.max_iterations); the best iterate is written"
    if verdict not in ("converged", "measured"):
        far = [k for k in names if abs(best["residual"][k]) > tol[k]]
        reason += f"; outside tolerance at the nearest point: {', '.join(far)}"
        if {"ucs", "tensile_strength"} <= set(names) and far:
            reason += (f"; UCS / tensile strength there {best['mean']['ucs'] / best['mean']['tensile_strength']:.3g}, "
                       f"target {targets['ucs'] / targets['tensile_strength']:.3g}")
    final = best
    if spec["fit"]["measure_ucs"] and "ucs" not in best["mean"]:      # report the UCS the fitted rock has
        u = evaluate(best["micro"], f"it{best['iterate']}", roles=("compression",))
        final = dict(best, mean={**best["mean"], "ucs": u["mean"]["ucs"]}, std={**best["std"], "ucs": u["std"]["ucs"]},
                     per_seed={**best["per_seed"], "ucs": u["per_seed"]["ucs"]})
    return {"best": final, "iterates": iterates, "verdict": verdict, "reason": reason, "jacobian": jac.tolist(),
            "names": names, "knobs": knobs, "log": evaluate.log, "yade_wall_time": evaluate.wall}


def calibrate(targets_file, out=None, work="runs/calibration", overrides=(), fidelity: str | None = None,
              measure: bool = False) -> dict:
    """Run the calibration described in `targets_file` (with --set `overrides` and a fidelity for both cases);
    write and return the material file's content. A target that cannot be reached is reported, not looped on."""
    t0 = time.monotonic()
    spec = read_spec(targets_file, overrides, fidelity)
    result = fit(spec, Path(work), measure)
    wall = time.monotonic() - t0
    best, targets, tol = result["best"], spec["targets"], spec["tolerances"]
    errors = {k: best["mean"][k] / targets[k] - 1 for k in targets}
    case = load_case(spec["cases"]["tension"], spec["sets"])
    sample = {k: case.params["sample"][k] for k in ("width", "height", "mean_radius", "edge_length", "radius_spread",
                                                    "porosity", "packing_seed")}
    path = Path(out) if out else data_dir("materials") / "calibrated.toml"
    cmd = " ".join(["rockdyn calibrate", str(targets_file)] + (["--measure"] if measure else [])
                   + ([f"--fidelity {fidelity}"] if fidelity else []) + [f"--set {o}" for o in overrides])
    what = (f"The macro properties of {spec['fit']['start']!r}'s micro-parameters measured at this resolution (no fit)"
            if measure else "Calibrated bond micro-parameters")
    lines = [f"# {what}, written by `{cmd}`",
             f"# on {datetime.date.today().isoformat()}: {len(result['log'])} YADE runs of {spec['cases']['tension']}"
             + (f" and {spec['cases']['compression']}" if "ucs" in best["mean"] else "")
             + f" over Voronoi seeds {spec['fit']['seeds']}, {wall:.0f} s.",
             f"# Fit: {result['verdict']}" + (f" ({result['reason']})" if result["reason"] else "") + ".",
             "# Not fitted: the Mohr-Coulomb envelope (see the triaxial sweep in the report).", "", "[micro]"]
    lines += [f"{k} = {toml_value(float(v))}" for k, v in best["micro"].items()]
    lines += ["", "[targets]"] + [f"{k} = {toml_value(v)}" for k, v in targets.items()]
    lines += ["", "[tolerances]   # relative"] + [f"{k} = {toml_value(v)}" for k, v in tol.items()]
    lines += ["", "[achieved]   # mean over the seeds"] + [f"{k} = {toml_value(v)}" for k, v in best["mean"].items()]
    lines += ["", "[scatter]   # standard deviation over the seeds (ddof 1)"] + \
             [f"{k} = {toml_value(v)}" for k, v in best["std"].items()]
    lines += ["", "[errors]   # achieved / target - 1"] + [f"{k} = {toml_value(round(v, 5))}" for k, v in errors.items()]
    lines += ["", "[sample]   # the resolution this material is calibrated for"] + \
             [f"{k} = {toml_value(v)}" for k, v in sample.items()]
    method = ("measured only: fit.start at this resolution, no fit" if measure else
              "Newton-Broyden in log space, prior Jacobian measured (README Calibration)")
    fit_info = {"method": method,
                "verdict": result["verdict"], "reason": result["reason"], "moved": result["knobs"],
                "seeds": spec["fit"]["seeds"], "runs": len(result["log"]), "iterates": len(result["iterates"]),
                "wall_time": round(wall, 1), "yade_wall_time": round(result["yade_wall_time"], 1),
                "date": datetime.date.today().isoformat(), "cases": list(spec["cases"].values()), "overrides": spec["sets"],
                "start": spec["fit"]["start"]}
    lines += ["", "[fit]"] + [f"{k} = {toml_value(v)}" for k, v in fit_info.items()]
    lines += [f"jacobian = {toml_value([[round(float(a), 4) for a in row] for row in result['jacobian']])}   "
              f"# d ln(rows {result['names']}) / d ln(columns moved), after the Broyden updates"]
    for d in result["iterates"]:
        lines += ["", "[[iterates]]", f"iterate = {d['iterate']}", f"score = {toml_value(round(d['score'], 4))}   "
                  "# max |residual| / tolerance"]
        lines += [f"knobs = {toml_value({k: float(v) for k, v in d['knobs'].items()})}",
                  f"mean = {toml_value(d['mean'])}", f"std = {toml_value(d['std'])}",
                  f"residual = {toml_value({k: round(v, 5) for k, v in d['residual'].items()})}"]
    lines.append("")
    for entry in result["log"]:
        lines += ["[[runs]]"] + [f"{k} = {toml_value(v)}" for k, v in entry.items()]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return {"path": str(path), "micro": best["micro"], "targets": targets, "tolerances": tol, "achieved": best["mean"],
            "scatter": best["std"], "errors": errors, "runs": result["log"], "verdict": result["verdict"],
            "reason": result["reason"], "wall_time": wall, "iterates": result["iterates"]}


SENSITIVITY_PARAMETERS = {**KNOBS, "bond_modulus": ("bond_modulus",), "intact_cohesion": ("intact_cohesion",),
                          "joint_cohesion": ("joint_cohesion",),
                          "friction_angle": ("intact_friction_angle", "joint_friction_angle")}   # not a knob: measured only


def sensitivity(targets_file, out=None, work="runs/sensitivity", overrides=(), fidelity: str | None = None,
                step: float = 0.25) -> dict:
    """d ln(macro) / d ln(micro) by forward finite differences (each parameter times 1 + `step`) at the file's
    fit.start, the mean over its seeds: one direct-tension and one compression run per seed and point.
    Writes a markdown table to `out` (if given) and returns {parameter: {macro: value}}."""
    spec = read_spec(targets_file, overrides, fidelity)
    start = materials.micro(spec["fit"]["start"], {}, "fit.start")
    evaluate = Evaluator(spec, Path(work), need_ucs=True)
    t0 = time.monotonic()
    base = evaluate(start, "base")
    table = {}
    for name, members in SENSITIVITY_PARAMETERS.items():
        micro = dict(start)
        for m in members:
            micro[m] = start[m] * (1 + step)
        got = evaluate(micro, name)
        table[name] = {k: math.log(got["mean"][k] / base["mean"][k]) / math.log(1 + step) for k in base["mean"]}
    wall = time.monotonic() - t0
    cols = list(base["mean"])
    lines = [f"d ln(macro) / d ln(micro), forward differences (+{100 * step:g} %) at {spec['fit']['start']} over Voronoi "
             f"seeds {spec['fit']['seeds']} ({len(evaluate.log)} runs, {wall:.0f} s; --set {' '.join(spec['sets']) or 'none'})",
             "", "| micro-parameter (scaled together) | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for name, row in table.items():
        label = name if SENSITIVITY_PARAMETERS[name] == (name,) else f"{name} ({', '.join(SENSITIVITY_PARAMETERS[name])})"
        lines.append(f"| {label} | " + " | ".join(f"{row[c]:+.3f}" for c in cols) + " |")
    lines += ["", "at the base point: " + ", ".join(f"{c} = {base['mean'][c]:.4g} +- {base['std'][c]:.2g}" for c in cols)]
    text = "\n".join(lines) + "\n"
    if out:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_text(text)
    return {"table": table, "base": base, "text": text, "runs": len(evaluate.log), "wall_time": wall}
