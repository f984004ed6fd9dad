"""The YADE profile: find the binary, read its version, run a script headless in a run directory.

Like an ASE calculator profile: it knows how to run the program and nothing about the model.
A run is complete only when the YADE script wrote ``done.json`` (last); anything else raises
RunFailed naming the run directory, the exit code and the last lines of ``yade.log``.
"""
from __future__ import annotations

import functools
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from ._paths import data_dir
from .errors import RunFailed, YadeNotFound

INSTALL_HINT = "install it with: sudo apt-get update && sudo apt-get install -y yade  (Debian 12), or set ROCKDYN_YADE"


@functools.cache
def find_yade() -> str:
    """Path of the yade executable ($ROCKDYN_YADE, else `yade` on PATH)."""
    exe = os.environ.get("ROCKDYN_YADE") or shutil.which("yade")
    if not exe or not Path(exe).exists():
        raise YadeNotFound(f"yade not found; {INSTALL_HINT}")
    return exe


@functools.cache
def yade_version() -> str:
    """The version YADE prints, e.g. '2023.02a'."""
    out = subprocess.run([find_yade(), "--version"], capture_output=True, text=True, timeout=120)
    m = re.search(r"Yade version:\s*(\S+)", out.stdout + out.stderr)
    if not m:
        raise YadeNotFound(f"could not read the YADE version from `{find_yade()} --version`: {out.stdout[-200:]}")
    return m.group(1)


def prepare(run_dir: Path, script: str, params: dict) -> Path:
    """Lay out a run directory: params.json, run.py (a copy of yade_scripts/<script>), rdyade.py.

    Stale results (done.json, histories) are removed first so nothing old looks complete.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    for stale in ("done.json", "metrics.json", "failed.json", "histories.csv", "final.csv", "bonds.csv", "yade.log"):
        (run_dir / stale).unlink(missing_ok=True)
    src = data_dir("yade_scripts")
    shutil.copyfile(src / script, run_dir / "run.py")
    shutil.copyfile(src / "rdyade.py", run_dir / "rdyade.py")
    (run_dir / "params.json").write_text(json.dumps({k: v for k, v in params.items() if not k.startswith("_")},
                                                    indent=1, allow_nan=True))
    return run_dir


def run(run_dir: Path, threads: int = 1, timeout: float = 1800.0, echo: bool | None = None) -> dict:
    """Run ``yade -n -x run.py`` in ``run_dir``; return done.json's content.

    The whole process group is killed at ``timeout`` seconds. Progress lines go to yade.log
    always and to the terminal when ``echo`` (default: stderr is a terminal).
    """
    run_dir = Path(run_dir)
    exe = find_yade()
    echo = sys.stderr.isatty() if echo is None else echo
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), PYTHONDONTWRITEBYTECODE="1")
    cmd = [exe, "-n", "-j", str(threads), "-x", "run.py"]
    (run_dir / "command.txt").write_text(" ".join(["cd", str(run_dir), "&&"] + cmd[:1] + cmd[1:]) + "\n")
    log_path = run_dir / "yade.log"
    start = time.time()
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, cwd=run_dir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=env, start_new_session=True, text=True)
        try:
            _pump(proc, log, echo, start + timeout)
        except TimeoutError:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            raise RunFailed(_failure(run_dir, f"timed out after {timeout:g} s (process group killed)"))
        except BaseException:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            raise
    code = proc.returncode
    done = run_dir / "done.json"
    if code != 0 or not done.exists():
        raise RunFailed(_failure(run_dir, f"exit code {code}" + ("" if done.exists() else ", no done.json")))
    return json.loads(done.read_text())


def _pump(proc, log, echo, deadline):
    import selectors
    sel = selectors.DefaultSelector()
    sel.register(proc.stdout, selectors.EVENT_READ)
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
        if echo and line.startswith("rockdyn-progress"):
            sys.stderr.write("\r" + line.strip()[len("rockdyn-progress "):] + "   ")
            sys.stderr.flush()
    proc.wait()
    if echo:
        sys.stderr.write("\n")


def _failure(run_dir: Path, why: str) -> str:
    log = run_dir / "yade.log"
    tail = log.read_text(errors="replace").splitlines()[-15:] if log.exists() else ["(no log)"]
    return f"YADE run in {run_dir} failed: {why}\n--- last lines of {log} ---\n" + "\n".join(tail)
