"""Run a case end to end on an engine chosen by name: validate, write the run folder, run, read metrics.

Everything that can be refused is refused before the output folder is touched.
"""
from __future__ import annotations

from pathlib import Path

from . import engines, rundir
from .config import Case
from .errors import ConfigError


def run_case(case: Case, out: str | Path, threads: int | None = None, echo: bool | None = None,
             replace: bool = False, engine: str = "yade", ranks: int | None = None) -> dict:
    """Run `case` on `engine` ('yade', 'checker' or 'lammps') in folder `out`; write and return metrics.json's
    content. `ranks`: MPI ranks of a LAMMPS run (the other engines refuse more than 1).

    `out` is emptied first if it holds an earlier run of this case; another case's run is refused
    unless `replace` (rundir.prepare). A kind the engine does not model is a ConfigError."""
    runner = engines.get(engine, case.kind)
    if ranks is not None and engine != "lammps" and str(ranks) != "1":
        raise ConfigError("--ranks", f"MPI ranks are for --engine lammps; the {engine} engine runs on one machine "
                                     "(YADE: --threads)")
    options = {"ranks": ranks} if engine == "lammps" and ranks is not None else {}
    return runner.run(case, rundir.check_out(out), threads=threads, echo=echo, replace=replace, **options)


def check_case(case: Case, out: str | Path, replace: bool = False) -> dict:
    """Run `case` on the independent numpy checker in folder `out` (= run_case with engine='checker')."""
    return run_case(case, out, replace=replace, engine="checker")
