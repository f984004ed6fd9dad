"""The checker engine: the independent numpy solvers of rockdyn.checker behind the engine interface.

It hands the validated case to rockdyn.checker (which reads the case and nothing of the YADE path)
and writes what it returns into the run folder: run.json, histories.csv, metrics.json.
"""
from __future__ import annotations

import time
from pathlib import Path

from .. import checker, rundir
from . import register

NAME = "checker"
METRICS = {}            # RUN_METRICS only


def run(case, out: Path, threads: int | None = None, echo: bool | None = None, replace: bool = False) -> dict:
    """Run a validated case on the checker in folder `out`; write and return metrics.json's content
    (`threads` and `echo` are accepted for the common interface and unused)."""
    start = time.time()
    result = checker.run(case)            # may raise ConfigError before anything is written
    out = rundir.prepare(Path(out), case.name, case.kind, NAME, replace)
    result.histories.to_csv(out / "histories.csv", index=False)
    metrics = dict(result.metrics, case=case.name, kind=case.kind, engine=NAME, wall_time=time.time() - start)
    rundir.write_metrics(out, metrics)
    return metrics


def sources(kind) -> list[str]:
    """What shapes a checker run: the checker's own code and its reader of the paper's values, whatever the kind."""
    return [f"src/rockdyn/{m}.py" for m in ("checker/__init__", "checker/lattice", "checker/spall", "checker/analytic",
                                            "references")]


def models(kind) -> bool:
    """The 1D lattice (wave1d) and a bar2d case's 1D spall analogue (rockdyn.checker.MODELLED)."""
    return kind.KIND in checker.MODELLED


register(NAME, models, run, sources)
