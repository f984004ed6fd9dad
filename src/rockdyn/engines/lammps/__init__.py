"""The LAMMPS engine (BPM package): a profile (find LAMMPS from PyPI's `lammps` wheel and mpich's `mpiexec`,
read its version, run an input headless in a run folder, serial or on MPI ranks), a template per case
kind (model -> data.lmp + in.lmp, rerunnable by hand with the line in command.txt) and a reader (LAMMPS's
dumps and prints -> the same histories.csv, bonds.csv, final.csv and done.json a YADE run writes, so the
kind's own `metrics` reads them unchanged).

A kind is modelled when a module of this package maps it (KINDS). Each such module has
`write(model, params, run_dir)` (the inputs) and `read(model, params, run_dir)` (the outputs); the bond
law they share is in `template`. A run is complete only when LAMMPS exited 0 and the reader wrote
done.json (last); anything else raises RunFailed naming the run folder, the exit code and the log's tail.

A serial run is the `lmp` program alone (an MPICH singleton, its transport held to shared memory: no socket). With ranks > 1
it runs on this machine under mpich's forking launcher (`mpiexec.gforker -n RANKS`: no listening process
manager) with the ranks talking through shared memory (UCX_TLS=self,sm): nothing listens on the network.
$ROCKDYN_MPIEXEC names another launcher (a cluster's own, across nodes) and leaves its transports alone.
"""
from __future__ import annotations

import functools
import importlib
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from ... import rundir
from ...errors import ConfigError, LammpsNotFound, RunFailed
from ...metricdoc import Metric
from .. import STEPPED, _process, check_run_time, register
from . import plugin

NAME = "lammps"
METRICS = {"lammps_version": Metric("", "the LAMMPS version that ran the case (`lmp -h`)"), **STEPPED,
           "ranks": Metric("", "MPI ranks of the run (--ranks; 1: serial)")}
KINDS = ("wave1d", "static", "bar2d", "drift", "support")          # case kinds with a template module here
# particle-steps per second of a bonded 2D model on one rank of this kind of machine (DESIGN.md: 1.44 M at 20k);
# used only to refuse, before anything is written, a run that could not finish within three times its timeout
THROUGHPUT = 1.4e6
INSTALL_HINT = "install it with: pip install 'rockdyn[lammps]'  (PyPI's lammps and mpich wheels), or set ROCKDYN_LMP"


def run(case, out: Path, threads: int | None = None, echo: bool | None = None, replace: bool = False,
        ranks: int | None = None) -> dict:
    """Run a validated case in LAMMPS in folder `out` on `ranks` MPI ranks (default 1: serial): build the
    kind's run spec, write data.lmp and in.lmp, run, read the histories, write and return metrics.json's
    content. `threads` is accepted for the common interface (LAMMPS runs one thread per rank)."""
    from ...cases import builder

    params = builder(case.kind).spec(case)     # may raise ConfigError / AdequacyError: nothing written yet
    return run_spec(case, params, out, echo=echo, replace=replace, ranks=ranks)


def run_spec(case, params: dict, out: Path, echo: bool | None = None, replace: bool = False,
             ranks: int | None = None) -> dict:
    """`run` from a run spec already built by the case's kind (whose model a caller may have changed, as the
    benchmarks shorten a run): check, write the folder, run, read the histories and metrics."""
    from .reader import loop_time

    ranks = check_ranks(ranks)
    model = params["model"]
    template = _template(case.kind)
    template.check(model, params)          # a law BPM cannot carry is refused here, naming the field
    check_run_time(model, case.params["run"]["timeout"], THROUGHPUT * ranks, "LAMMPS")
    lmp_version()                          # may raise LammpsNotFound: nothing written yet
    plugin.path()                          # rockdyn's bond law built for this LAMMPS, else LammpsNotFound
    out = rundir.prepare(Path(out), case.name, case.kind, NAME, replace)
    rundir.write_spec(out, params)
    try:
        template.write(model, params, out)
        wall = execute(out, ranks=ranks, timeout=case.params["run"]["timeout"], echo=echo)
        done = template.read(model, params, out)
        done.update(lammps_version=lmp_version(), wall_time=wall, ranks=ranks)
        done.setdefault("loop_wall_time", loop_time(out / "log.lammps"))   # a staged kind sets its own
        rundir.write_json(out / "done.json", done)
        return finish(out, case.name, case.kind, params, done)
    except BaseException as exc:           # also Ctrl-C: the folder says why it has no metrics.json
        rundir.mark_failed(out, case.name, exc, log="log.lammps")
        raise


def finish(out: Path, name: str, kind: str, params: dict, done: dict) -> dict:
    """metrics.json of the finished LAMMPS run of case `name` in folder `out` (`done`: its done.json): the kind's
    metrics and the run's own keys; written whole, and returned."""
    from ...cases import builder

    metrics = builder(kind).metrics(out, params)
    metrics.update(case=name, kind=kind, engine=NAME, lammps_version=done["lammps_version"], steps=done["steps"],
                   simulated_time=done["simulated_time"], wall_time=done["wall_time"], ranks=done["ranks"],
                   loop_wall_time=done["loop_wall_time"], **_process.stage_metrics(out))
    rundir.write_metrics(out, metrics)
    return metrics


def check_ranks(ranks) -> int:
    """--ranks as a positive integer (None: 1)."""
    if ranks is None:
        return 1
    try:
        n = int(ranks)
    except (TypeError, ValueError):
        n = 0
    if n < 1 or str(ranks).strip() != str(n):
        raise ConfigError("--ranks", f"a whole number of MPI ranks >= 1, got {ranks!r}")
    return n


def _template(kind: str):
    return importlib.import_module(f"{__name__}.{kind}")


# ------------------------------------------------------------------ profile
def _beside_python(name: str) -> str | None:
    """A program installed in this Python's environment (a venv's bin/), else on PATH."""
    here = Path(sys.executable).parent / name
    return str(here) if here.exists() else shutil.which(name)


@functools.cache
def find_lmp() -> str:
    """Path of the `lmp` program ($ROCKDYN_LMP, else the lammps wheel's entry point beside this Python, else
    PATH). The wheel's entry point finds mpich's libmpi.so.12 itself: no variable to set."""
    exe = os.environ.get("ROCKDYN_LMP") or _beside_python("lmp")
    if not exe or not Path(exe).exists():
        raise LammpsNotFound(f"LAMMPS (lmp) not found; {INSTALL_HINT}")
    return exe


@functools.cache
def find_mpiexec() -> str:
    """$ROCKDYN_MPIEXEC, else mpich's forking launcher (the MPI the lammps wheel's libmpi.so.12 belongs to)."""
    exe = os.environ.get("ROCKDYN_MPIEXEC") or _beside_python("mpiexec.gforker")
    if not exe:
        raise LammpsNotFound(f"mpiexec not found for a multi-rank LAMMPS run; {INSTALL_HINT}")
    return exe


@functools.cache
def lmp_version() -> str:
    """The version LAMMPS prints, e.g. '22 Jul 2025 - Update 4'."""
    try:
        out = subprocess.run([find_lmp(), "-h"], capture_output=True, text=True, timeout=120,
                             stdin=subprocess.DEVNULL)
    except OSError as exc:
        raise LammpsNotFound(f"{find_lmp()} does not run ({exc}); {INSTALL_HINT}")
    m = re.search(r"Simulator - (.+)", out.stdout)
    if out.returncode != 0 or not m:
        raise LammpsNotFound(f"could not read the LAMMPS version from `{find_lmp()} -h` (exit {out.returncode}): "
                             f"{(out.stdout + out.stderr)[-300:]}; {INSTALL_HINT}")
    return m.group(1).strip()


def command(ranks: int = 1) -> list[str]:
    """The command that runs in.lmp in a run folder: `lmp` alone, or under mpiexec on `ranks` ranks."""
    lmp = [find_lmp(), "-in", "in.lmp", "-log", "none", "-nocite"]
    if ranks == 1:
        return lmp
    return [find_mpiexec(), "-n", str(int(ranks))] + lmp


def _environment(ranks: int) -> dict:
    """One OpenMP thread per rank; serial, or on this machine's own launcher: MPI over shared memory only (UCX,
    the MPI transport, otherwise listens on every interface even in a serial run). Ranks > 1: MPICH's progress
    throttle (a rank that waits yields its core after a while, MPIR_CVAR_CH4_PROGRESS_THROTTLE, unless the
    environment sets it): on a busy machine a spinning rank would keep its partner off the core (joint-soft on 2
    ranks beside two busy processes: 25.2 s, 19.9 s throttled; idle: 6.7 s and 6.3 s)."""
    env = dict(OMP_NUM_THREADS="1")
    if ranks == 1 or not os.environ.get("ROCKDYN_MPIEXEC"):
        env.update(UCX_TLS="self,sm", UCX_NET_DEVICES="lo")
    if ranks > 1:
        env["MPIR_CVAR_CH4_PROGRESS_THROTTLE"] = os.environ.get("MPIR_CVAR_CH4_PROGRESS_THROTTLE", "1")
    return env


def execute(run_dir: Path, ranks: int = 1, timeout: float = 1800.0, echo: bool | None = None) -> float:
    """Run in.lmp in ``run_dir`` (see `command`); its screen output goes to log.lammps (progress to stderr as
    ``echo`` says: `_process.echo_mode`). Returns the wall time (s). The process group
    is killed at ``timeout`` seconds, on SIGTERM/SIGINT/SIGHUP (Interrupted) and when rockdyn dies."""
    run_dir = Path(run_dir)
    extra = _environment(ranks)
    env = dict(os.environ, **extra)
    cmd = command(ranks)
    settings = " ".join(f"{k}={v}" for k, v in extra.items())
    (run_dir / "command.txt").write_text(f"cd {run_dir} && {settings} {' '.join(cmd)}\n")
    start = time.time()
    code = _process.run_logged(cmd, run_dir, env, run_dir / "log.lammps", timeout, echo, "LAMMPS")
    if code != 0:
        raise RunFailed(_process.failure("LAMMPS", run_dir / "log.lammps", f"exit code {code}"))
    return time.time() - start


def sources(kind) -> list[str]:
    """What shapes a LAMMPS run of a kind module: its SOURCES, its template module (and its part beside it,
    <kind>_support.py), the shared template and reader, and the plugin's source."""
    here = "src/rockdyn/engines/lammps"
    parts = [f"{here}/{kind.KIND}.py"] + ([f"{here}/{kind.KIND}_support.py"]
                                          if (Path(__file__).parent / f"{kind.KIND}_support.py").exists() else [])
    return list(kind.SOURCES) + parts + [f"{here}/template.py", f"{here}/reader.py", f"{here}/__init__.py",
                                         f"{here}/plugin/rockdyn_bond.cpp"]


def models(kind) -> bool:
    """The kinds a template module here maps (KINDS)."""
    return kind.KIND in KINDS and hasattr(kind, "spec")


register(NAME, models, run, sources, finish)
