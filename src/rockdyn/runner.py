"""Run a case end to end: validate, write the run directory, run YADE, post-process.

Everything that can be refused is refused before the output folder is touched.
"""
from __future__ import annotations

import json
import os
import time
from pathlib import Path

from . import engine, rundir
from .cases import builder
from .config import Case


def run_case(case: Case, out: str | Path, threads: int | None = None, echo: bool | None = None,
             replace: bool = False) -> dict:
    """Run `case` in YADE in folder `out`; write and return metrics.json's content.

    `out` is emptied first if it holds an earlier run of this case; another case's run is refused
    unless `replace` (rundir.prepare)."""
    b = builder(case.kind)
    params = b.spec(case)                 # may raise ConfigError / AdequacyError: nothing written yet
    engine.yade_python()                  # may raise YadeNotFound: nothing written yet
    run = case.params["run"]
    threads = threads or run["threads"]
    out = rundir.prepare(Path(out), case.name, case.kind, "yade", replace)
    engine.prepare(out, b.SCRIPT, params)
    if "_sample" in params:                # the Voronoi-clustered sample, for plots and frames
        params["_sample"].save(out / "sample.npz")
    try:
        done = engine.run(out, threads=threads, timeout=run["timeout"], echo=echo)
        metrics = b.metrics(out, params)
    except BaseException as exc:      # also Ctrl-C: the folder says why it has no metrics.json
        mark_failed(out, case.name, exc)
        raise
    metrics.update(case=case.name, kind=case.kind, engine="yade", yade_version=done["yade_version"],
                   steps=done["steps"], simulated_time=done["simulated_time"], wall_time=done["wall_time"],
                   threads=threads)
    write_metrics(out, metrics)
    return metrics


def check_case(case: Case, out: str | Path, replace: bool = False) -> dict:
    """Run `case` on the independent numpy checker in folder `out`; write and return metrics.json
    (`out` and `replace` as for run_case)."""
    from . import checker

    start = time.time()
    result = checker.run(case)            # may raise ConfigError before anything is written
    out = rundir.prepare(Path(out), case.name, case.kind, "checker", replace)
    result.histories.to_csv(out / "histories.csv", index=False)
    metrics = dict(result.metrics, case=case.name, kind=case.kind, engine="checker",
                   wall_time=time.time() - start)
    write_metrics(out, metrics)
    return metrics


def mark_failed(out: Path, case: str, exc: BaseException) -> None:
    """failed.json: why the run in `out` has no result (read by the report; removed by the next run)."""
    why = str(exc) or type(exc).__name__
    info = {"case": case, "error": type(exc).__name__, "reason": why.splitlines()[0], "message": why,
            "log": "yade.log", "time": time.strftime("%Y-%m-%dT%H:%M:%S")}
    tmp = Path(out) / "failed.json.part"
    tmp.write_text(json.dumps(info, indent=2))
    os.replace(tmp, Path(out) / "failed.json")


def write_metrics(out: Path, metrics: dict) -> None:
    """metrics.json, written whole or not at all."""
    tmp = Path(out) / "metrics.json.part"
    tmp.write_text(json.dumps(metrics, indent=2, allow_nan=True))
    os.replace(tmp, Path(out) / "metrics.json")
