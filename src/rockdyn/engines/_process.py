"""Running an engine's program as a child that never outlives rockdyn (shared by the YADE and LAMMPS engines).

`run_logged` starts the command in its own process group in the run folder, copies its output to a log
(and its progress to this process's stderr: `echo_mode`), and kills the whole group at the
timeout (raised as TimeoutError), on SIGTERM, SIGINT or SIGHUP of this process (raised as
`Interrupted`), and (PR_SET_PDEATHSIG) when this process dies, whatever kills it.
"""
from __future__ import annotations

import contextlib
import ctypes
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from ..errors import Interrupted, RunFailed


STAGE_TIMES = "stage_times.json"
# progress lines a job's log gets (stderr not a terminal): one each time a stage's share done passes a tenth
LOG_STEP = 10.0    # %


def echo_mode(echo: bool | None) -> str | None:
    """How an engine's progress reaches rockdyn's stderr: "terminal" (echo True, or None on a terminal) one line
    rewritten in place; "lines" (None otherwise: a Snakemake or Slurm job's log) each stage line and a progress line
    per LOG_STEP % done, with the wall time; None (echo False) nothing. A progress line without an ``eta=`` gets
    the stage's (`_with_eta`). The run folder's log has every line."""
    if echo is None:
        return "terminal" if sys.stderr.isatty() else "lines"
    return "terminal" if echo else None


def run_logged(cmd: list[str], cwd: Path, env: dict, log_path: Path, timeout: float, echo: bool | None,
               engine: str) -> int:
    """Run `cmd` in `cwd` with environment `env`, its output into `log_path`; return its exit code. At
    `timeout` (s) the process group is killed and RunFailed (`failure`) raised. The wall time (s from the
    start) at which each ``rockdyn-stage NAME ...`` line arrived goes to STAGE_TIMES in `cwd`, with the end's.
    `echo`: see `echo_mode`."""
    start = time.time()
    stages = {}
    with open(log_path, "w") as log, _signals_interrupt():
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=env, start_new_session=True, text=True,
                                preexec_fn=_die_with_parent(os.getpid()))
        try:
            _pump(proc, log, echo_mode(echo), start + timeout, stages, start)
            if stages:
                stages["end"] = time.time() - start
                (Path(cwd) / STAGE_TIMES).write_text(json.dumps(stages) + "\n")
        except TimeoutError:
            _kill(proc)
            raise RunFailed(failure(engine, log_path, f"timed out after {timeout:g} s (process group killed)"))
        except BaseException:
            _kill(proc)
            raise
    return proc.returncode


def stage_metrics(run_dir: Path) -> dict:
    """{"stage_wall_time": wall time (s) of each stage} of a staged run, {} for a run without stages: a stage
    ends when its ``rockdyn-stage NAME`` line arrived (the first stage includes the engine's start, reading its
    input), the last stage ("dynamic") at the process's end (writing the outputs included)."""
    path = Path(run_dir) / STAGE_TIMES
    if not path.exists():
        return {}
    marks = json.loads(path.read_text())
    out, before = {}, 0.0
    for name, t in sorted(((k, v) for k, v in marks.items() if k not in ("end", "dynamic")), key=lambda kv: kv[1]):
        out[name], before = t - before, t
    out["dynamic"] = marks["end"] - before
    return {"stage_wall_time": out}


def failure(engine: str, log_path: Path, why: str) -> str:
    """RunFailed's message: which engine's run failed where, why, and the last lines of its log."""
    log_path = Path(log_path)
    tail = log_path.read_text(errors="replace").splitlines()[-15:] if log_path.exists() else ["(no log)"]
    return (f"{engine} run in {log_path.parent} failed: {why}\n--- last lines of {log_path} ---\n" + "\n".join(tail))


@contextlib.contextmanager
def _signals_interrupt():
    """While the engine runs, SIGTERM/SIGINT/SIGHUP raise Interrupted (so the caller kills the engine and says why)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    caught = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)

    def handler(signum, frame):
        for s in caught:                  # a second signal must not break the clean-up
            signal.signal(s, signal.SIG_IGN)
        raise Interrupted(signum)

    old = {s: signal.signal(s, handler) for s in caught}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _die_with_parent(parent: int):
    """preexec_fn of the engine process: the kernel sends it SIGKILL when `parent` dies, whatever kills it."""
    libc = ctypes.CDLL(None, use_errno=True)

    def set_death_signal():
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)       # PR_SET_PDEATHSIG = 1
        if os.getppid() != parent:                    # the parent died before prctl took effect
            os._exit(1)
    return set_death_signal


def _kill(proc) -> None:
    """SIGKILL the engine process group and reap it; ignore a group already gone."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _pump(proc, log, echo, deadline, stages, start):
    import selectors
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
    shown = {}
    while True:
        if time.time() > deadline:
            raise TimeoutError
        if not sel.select(timeout=1.0):
            if proc.poll() is not None:
                break
            continue
        line = proc.stdout.readline()
        if not line:
            if proc.poll() is not None:
                break
            continue
        log.write(line)
        log.flush()
        if line.startswith("rockdyn-stage "):
            words = line.split()
            stages.setdefault(words[1] if len(words) > 1 else "?", time.time() - start)
        if echo:
            _echo(line, echo, shown, time.time() - start)
    proc.wait()
    if echo == "terminal":
        sys.stderr.write("\n")


def _echo(line: str, echo: str, shown: dict, elapsed: float) -> None:
    """Write an engine's output `line` to stderr as `echo` says (`echo_mode`); `shown` keeps the last tenth written
    and where the stage's first progress line stood (`_with_eta`)."""
    stage, progress = line.startswith("rockdyn-stage "), line.startswith("rockdyn-progress")
    m = progress and re.search(r"done=([-0-9.eE+]+)%", line)     # the engine's other lines are not searched
    done = float(m.group(1)) if m else None
    if stage:
        shown.update(step=-1.0, start=None)         # a new stage counts its share done from zero
    elif done is not None:
        line = _with_eta(line, done, elapsed, shown)
    if echo == "terminal":
        if progress:
            sys.stderr.write("\r" + line.strip()[len("rockdyn-progress "):] + "   ")
            sys.stderr.flush()
        return
    if done is not None:
        step = done // LOG_STEP
        if step == shown.get("step", -1.0):
            return
        shown["step"] = step
    elif not stage:
        return
    sys.stderr.write(f"[{elapsed:.0f} s] {line.strip()[len('rockdyn-'):]}\n")
    sys.stderr.flush()


def _with_eta(line: str, done: float, elapsed: float, shown: dict) -> str:
    """A progress line that carries no ``eta=`` gets one (s of wall time to the stage's end): the wall time per
    percent done since the stage's first progress line, times the percent left."""
    if "eta=" in line:
        return line
    if shown.get("start") is None:
        shown["start"] = (elapsed, done)
        return line
    t0, d0 = shown["start"]
    if done <= d0:
        return line
    return f"{line.rstrip()} eta={(elapsed - t0) / (done - d0) * max(0.0, 100.0 - done):.0f} s\n"


