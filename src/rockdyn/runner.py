"""Run a case end to end on an engine chosen by name: validate, write the run folder, run, read metrics.

Everything that can be refused is refused before the output folder is touched.
"""
from __future__ import annotations

from pathlib import Path

from . import engines, rundir
from .config import Case


def run_case(case: Case, out: str | Path, threads: int | None = None, echo: bool | None = None,
             replace: bool = False, engine: str = "yade") -> dict:
    """Run `case` on `engine` ('yade' or 'checker') in folder `out`; write and return metrics.json's content.

    `out` is emptied first if it holds an earlier run of this case; another case's run is refused
    unless `replace` (rundir.prepare). A kind the engine does not model is a ConfigError."""
    runner = engines.get(engine, case.kind)
    return runner.run(case, rundir.check_out(out), threads=threads, echo=echo, replace=replace)


def check_case(case: Case, out: str | Path, replace: bool = False) -> dict:
    """Run `case` on the independent numpy checker in folder `out` (= run_case with engine='checker')."""
    return run_case(case, out, replace=replace, engine="checker")
