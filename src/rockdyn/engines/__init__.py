"""The engines behind one interface: ``run(case, out, threads=None, echo=None, replace=False) -> metrics``.

An engine module registers itself once, on import, with its name, which case kinds it models, its run
function, the files that shape its runs (like meshio's formats) and, for an engine whose runs are worth keeping,
`finish`: metrics.json from a finished run's outputs, which `analyse` calls again after a change of the analysis.
`get` finds one by name; asking for an unknown engine, or for a kind an engine does not model, is a ConfigError
naming what exists.
"""
from __future__ import annotations

import importlib
import json
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from ..errors import ConfigError
from ..metricdoc import Metric, on_engines

MODULES = ("yade", "checker", "lammps")         # the engine modules of this package, imported when first asked for

RUN_METRICS = {         # the keys every engine adds to a kind's metrics.json (an engine module's METRICS: its own)
    "case": Metric("", "the case's name"),
    "kind": Metric("", "the case's kind"),
    "engine": Metric("", "the engine that ran it: yade, lammps or checker"),
    "wall_time": Metric("s", "wall-clock time of the engine's run"),
}
STEPPED = {             # the keys of the time-stepping engines (YADE, LAMMPS)
    "steps": Metric("", "time steps of the run, all stages"),
    "simulated_time": Metric("s", "simulated time of the run, all stages"),
}


@dataclass(frozen=True)
class Engine:
    """A registered engine: its name, `models(kind)` (does it model a kind module?), its run function,
    `sources(kind)`: the files (relative to the source checkout) whose content shapes its runs of a kind
    module (the workflow reruns a case when one changes), and `finish(out, name, kind, params, done)`: the
    metrics of a finished run in folder `out` (done.json's content `done`), written to metrics.json (None: its
    runs are rerun instead, as the checker's)."""
    name: str
    models: Callable
    run: Callable
    sources: Callable
    finish: Callable | None = None

    def kinds(self) -> tuple:
        """The registered case kinds this engine models."""
        from .. import cases

        return tuple(k for k in cases.kinds() if self.models(cases.get(k)))


_REGISTRY: dict[str, Engine] = {}


def register(name: str, models: Callable, run: Callable, sources: Callable, finish: Callable | None = None) -> None:
    """Called once by each engine module."""
    _REGISTRY[name] = Engine(name, models, run, sources, finish)


def analyse(out) -> dict:
    """metrics.json of the finished run in folder `out` computed again from its outputs by this version's analysis
    (`rockdyn analyse`): an analysis changed or added after the run, or one that failed after the engine had
    finished, without repeating the engine's run. Refuses, naming --out and before anything is written, a folder
    whose engine run did not finish (no done.json); if the analysis fails, metrics.json and failed.json are left
    as they were."""
    from .. import rundir
    from ..model import Model

    out = Path(out)
    held = rundir.identity(out) if out.is_dir() else None
    if not held or not held.get("engine") or not held.get("kind"):
        raise ConfigError("--out", f"{out} holds no rockdyn run (no run.json)")
    engine = get(held["engine"], held["kind"])
    if engine.finish is None:
        raise ConfigError("--out", f"{out} is a {engine.name} run: run its case again (the {engine.name} engine keeps "
                                   "no outputs to analyse)")
    if not (out / "done.json").is_file() or not (out / "params.json").is_file():
        raise ConfigError("--out", f"the {engine.name} run in {out} did not finish (no done.json): run its case again")
    params = json.loads((out / "params.json").read_text())
    params["model"] = Model.from_json(params["model"])
    metrics = engine.finish(out, held["case"], held["kind"], params, json.loads((out / "done.json").read_text()))
    (out / "failed.json").unlink(missing_ok=True)          # an earlier analysis's failure: this one finished
    return metrics


def check_run_time(model, timeout: float, throughput: float, engine: str) -> None:
    """Refuse a run whose steps x particles could not be stepped within three times run.timeout (s) at the
    engine's `throughput` (particle-steps/s): an absurd duration (1e300 s) would otherwise run until it
    times out."""
    work = float(model.run.steps) * len(model.particles.radius)
    estimate = work / throughput
    if estimate > 3 * timeout:
        raise ConfigError("run.timeout", f"{timeout:g} s is far too short for this run: {model.run.steps:.3g} steps of "
                                         f"{model.run.dt:.3g} s for {len(model.particles.radius)} particles need about "
                                         f"{estimate:.3g} s of {engine} at {throughput:.2g} particle-steps/s; shorten the "
                                         "run (run.duration, or test.max_strain / test.strain_rate) or raise run.timeout")


def metric_table(kind: str) -> dict:
    """Every metrics.json key of case kind `kind` (key -> Metric): the kind's own (its module's METRICS), RUN_METRICS
    and the keys of each engine that models the kind (its module's METRICS), marked with the engines that write
    them where not all of those do."""
    from .. import cases

    module = cases.get(kind)
    names = [n for n in MODULES if get(n).models(module)]
    own = {n: importlib.import_module(f"{__name__}.{n}").METRICS for n in names}
    table = {**module.METRICS, **RUN_METRICS}
    for key in dict.fromkeys(k for n in names for k in own[n]):
        by = [n for n in names if key in own[n]]
        table[key] = own[by[0]][key] if len(by) == len(names) else replace(own[by[0]][key], when=on_engines(by))
    return table


def get(name: str, kind: str | None = None) -> Engine:
    """The engine called `name`; with `kind`, refuse a case kind it does not model."""
    if name not in MODULES:
        raise ConfigError("--engine", f"one of {', '.join(repr(m) for m in MODULES)}, got {name!r}")
    if name not in _REGISTRY:
        importlib.import_module(f"{__name__}.{name}")
    engine = _REGISTRY[name]
    if kind is not None:
        from .. import cases

        if not engine.models(cases.get(kind)):
            raise ConfigError("kind", f"the {name} engine models kinds {', '.join(repr(k) for k in engine.kinds())}, "
                                      f"not {kind!r}")
    return engine
