"""The YADE engine: a profile (find YADE, its Python and version; run a script headless in a run folder),
a template (the run folder's inputs: params.json, run.py and the helpers beside it) and `run`, which
takes a validated case through both and reads its metrics (after ASE's profile + template calculators).

A run is complete only when the YADE script wrote ``done.json`` (last); anything else raises
RunFailed naming the run directory, the exit code and the last lines of ``yade.log``.

YADE runs as a Python module (``launch.py`` beside the script), never as ``yade -x``: the launcher run
as a program opens a remote Python prompt and an XML-RPC server on every address; imported, it opens
no socket. YADE dies with rockdyn: SIGTERM, SIGINT and SIGHUP kill its process group and mark the run
failed; if rockdyn itself is killed (SIGKILL), the kernel kills YADE (PR_SET_PDEATHSIG).
"""
from __future__ import annotations

import functools
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

from .. import rundir
from .._paths import data_dir
from ..errors import RunFailed, YadeNotFound
from ..metricdoc import Metric
from ..model import Model
from . import STEPPED, _process, check_run_time, register

NAME = "yade"
METRICS = {"yade_version": Metric("", "the YADE version that ran the case (`yade --version`)"), **STEPPED,
           "threads": Metric("", "YADE's OpenMP threads (run.threads or --threads, 'auto' resolved)")}

# particle-steps per second of a bonded 2D assembly in YADE on one thread of this kind of machine (DESIGN.md:
# ~2.2 M at 2k-10k particles, 1.3-1.6 M at 50k); benchmarks/ measures it. Used only to refuse a run that could
# not finish within three times its timeout, before anything is written.
THROUGHPUT = 2.2e6
# run.threads = "auto": YADE gets 2 threads for a model of more than AUTO_THREADS_ABOVE particles, 1 otherwise (the
# workflow gives such jobs 2 cores, from the same count estimated from the case's fields). From `make bench`
# (benchmarks/run.py -> results/bench.csv, 2026-12-16, idle 2-core machine, one repeat): loop particle-steps/s of a
# direct-tension model, 2 threads over 1: x1.06 at 2k particles, x1.23 at 10k, x1.39 at 50k, x1.89 at 200k. Below
# ~5k a second thread gains less than 10 %, and on 2 cores two 1-thread jobs side by side do more work.
AUTO_THREADS_ABOVE = 5_000
INSTALL_HINT = "install it with: sudo apt-get update && sudo apt-get install -y yade  (Debian 12), or set ROCKDYN_YADE"


def run(case, out: Path, threads: int | None = None, echo: bool | None = None, replace: bool = False) -> dict:
    """Run a validated case in YADE in folder `out`: build its run spec, write the folder, run, read the
    metrics; write and return metrics.json's content. Everything that can refuse the run does so
    before the folder is touched; a failed or interrupted run leaves failed.json and no metrics.json."""
    from ..cases import builder

    params = builder(case.kind).spec(case)   # may raise ConfigError / AdequacyError: nothing written yet
    return run_spec(case, params, out, threads=threads, echo=echo, replace=replace)


def run_spec(case, params: dict, out: Path, threads: int | str | None = None, echo: bool | None = None,
             replace: bool = False) -> dict:
    """`run` from a run spec already built by the case's kind (`kind.spec(case)`, whose model a caller may have
    changed, as the benchmarks shorten a run): write the folder, run, read the metrics."""
    from ..cases import builder

    kind = builder(case.kind)
    yade_python()                         # may raise YadeNotFound: nothing written yet
    model = params.get("model") if isinstance(params.get("model"), Model) else None
    threads = resolve_threads(threads or case.params["run"]["threads"],
                              case_particles(case) if model is None else len(model.particles.radius))
    if model is not None:
        check_run_time(model, case.params["run"]["timeout"], THROUGHPUT, "YADE")
    out = rundir.prepare(Path(out), case.name, case.kind, NAME, replace)
    write_inputs(out, kind.SCRIPT, params)
    try:
        done = execute(out, threads=threads, timeout=case.params["run"]["timeout"], echo=echo)
        return finish(out, case.name, case.kind, params, done)
    except BaseException as exc:          # also Ctrl-C: the folder says why it has no metrics.json
        rundir.mark_failed(out, case.name, exc)
        raise


def finish(out: Path, name: str, kind: str, params: dict, done: dict) -> dict:
    """metrics.json of the finished YADE run of case `name` in folder `out` (`done`: its done.json, whose threads
    are the run's OMP_NUM_THREADS): the kind's metrics and the run's own keys; written whole, and returned."""
    from ..cases import builder

    metrics = builder(kind).metrics(out, params)
    metrics.update(case=name, kind=kind, engine=NAME, yade_version=done["yade_version"], steps=done["steps"],
                   simulated_time=done["simulated_time"], wall_time=done["wall_time"], threads=done["threads"],
                   **{k: done[k] for k in ("loop_wall_time", "record_wall_time") if k in done},
                   **_process.stage_metrics(out))
    rundir.write_metrics(out, metrics)
    return metrics


def auto_threads(particles: float | None) -> int:
    """The YADE threads "auto" means for a model of `particles` particles (None: unknown, 1)."""
    return 2 if particles is not None and particles > AUTO_THREADS_ABOVE else 1


def resolve_threads(threads: int | str, particles: float | None) -> int:
    """run.threads (or --threads) as a number of threads: an int as it is, "auto" by the model's size (auto_threads)."""
    return auto_threads(particles) if threads == "auto" else int(threads)


def case_particles(case) -> float | None:
    """A validated case's particle count estimated from its fields (its kind's `particles(params)`), without
    building the model; None for a kind that cannot tell."""
    from ..cases import builder

    estimate = getattr(builder(case.kind), "particles", None)
    return None if estimate is None else estimate(case.params)


def case_threads(case) -> int:
    """The threads "auto" gives a case from its estimated particle count (case_particles): the workflow's cores
    per job, chosen before any sample is built."""
    return auto_threads(case_particles(case))


# ------------------------------------------------------------------ template
def write_inputs(run_dir: Path, script: str, params: dict) -> Path:
    """Write the YADE inputs into a run directory made by rundir.prepare: the run spec (rundir.write_spec:
    params.json, sample.npz), run.py (a copy of yade_scripts/<script>), rdyade.py and launch.py."""
    run_dir = Path(run_dir)
    src = data_dir("yade_scripts")
    shutil.copyfile(src / script, run_dir / "run.py")
    for helper in ("rdyade.py", "launch.py"):
        shutil.copyfile(src / helper, run_dir / helper)
    rundir.write_spec(run_dir, params)
    return run_dir


# ------------------------------------------------------------------ profile
@functools.cache
def find_yade() -> str:
    """Path of the yade executable ($ROCKDYN_YADE, else `yade` on PATH)."""
    exe = os.environ.get("ROCKDYN_YADE") or shutil.which("yade")
    if not exe or not Path(exe).exists():
        raise YadeNotFound(f"yade not found; {INSTALL_HINT}")
    return exe


@functools.cache
def yade_python() -> str:
    """The Python interpreter YADE's launcher is written for (its #! line), e.g. /usr/bin/python3.11."""
    with open(find_yade(), "rb") as fh:
        first = fh.readline().decode(errors="replace").strip()
    if not first.startswith("#!"):
        raise YadeNotFound(f"{find_yade()} is not YADE's Python launcher (no #! line); {INSTALL_HINT}")
    python = first[2:].split()[0]
    if not Path(python).exists():
        raise YadeNotFound(f"YADE's Python {python} (from {find_yade()}) does not exist; {INSTALL_HINT}")
    return python


def command(threads: int, script: str = "run.py", *args: str) -> list[str]:
    """The command that runs `script` in a run directory (holding launch.py): YADE imported, no server."""
    return [yade_python(), "launch.py", find_yade(), "-j", str(int(threads)), script, *args]


@functools.cache
def yade_version() -> str:
    """The version YADE prints, e.g. '2023.02a'."""
    out = subprocess.run([find_yade(), "--version"], capture_output=True, text=True, timeout=120)
    m = re.search(r"Yade version:\s*(\S+)", out.stdout + out.stderr)
    if not m:
        raise YadeNotFound(f"could not read the YADE version from `{find_yade()} --version`: {out.stdout[-200:]}")
    return m.group(1)


def execute(run_dir: Path, threads: int = 1, timeout: float = 1800.0, echo: bool | None = None) -> dict:
    """Run run.py in ``run_dir`` with YADE (see `command`); return done.json's content.

    The whole process group is killed at ``timeout`` seconds, on SIGTERM, SIGINT or SIGHUP of this
    process (raised here as `Interrupted`), and by the kernel if this process dies. Progress lines go
    to yade.log always and to stderr as ``echo`` says (`_process.echo_mode`: default, a line rewritten on a
    terminal, else a line per tenth of a stage done).
    """
    run_dir = Path(run_dir)
    cmd = command(threads)
    (run_dir / "command.txt").write_text(f"cd {run_dir} && OMP_NUM_THREADS={int(threads)} {' '.join(cmd)}\n")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), PYTHONDONTWRITEBYTECODE="1")
    try:
        code = _process.run_logged(cmd, run_dir, env, run_dir / "yade.log", timeout, echo, "YADE")
    finally:
        _remove_yade_tmp(run_dir)
    done = run_dir / "done.json"
    if code != 0 or not done.exists():
        why = f"exit code {code}" + ("" if done.exists() else ", no done.json")
        raise RunFailed(_process.failure("YADE", run_dir / "yade.log", why))
    return json.loads(done.read_text())


YADE_TMP_NOTE = ".yade-tmp"     # launch.py's TMP_NOTE (launch.py runs on YADE's Python and imports nothing of rockdyn)


def _remove_yade_tmp(run_dir: Path) -> None:
    """Remove YADE's /tmp/yade-XXXXXX directory that launch.py named in the run directory (.yade-tmp): launch.py
    removes it when YADE exits, not when the run is killed (timeout, interruption)."""
    note = run_dir / YADE_TMP_NOTE
    if note.exists():
        tmp = Path(note.read_text().strip())
        if tmp.name.startswith("yade-") and tmp.is_dir():
            shutil.rmtree(tmp, ignore_errors=True)
        note.unlink()


def sources(kind) -> list[str]:
    """What shapes a YADE run of a kind module: its SOURCES, its YADE script and rdyade.py."""
    return list(kind.SOURCES) + [f"yade_scripts/{kind.SCRIPT}", "yade_scripts/rdyade.py"]


def models(kind) -> bool:
    """YADE runs every kind that has a YADE script (SCRIPT) and a run spec for it (spec)."""
    return hasattr(kind, "SCRIPT") and hasattr(kind, "spec")


register(NAME, models, run, sources, finish)
