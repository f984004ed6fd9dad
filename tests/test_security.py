"""A live run opens no socket and writes no secret; YADE dies with rockdyn whatever signal stops it."""
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.yade

# a small direct-tension run that would last minutes (max_strain 0.2 at 1e-3 /s): it is stopped long before
LONG_RUN = ["direct-tension", "--set", "sample.width=0.5", "--set", "sample.height=1.0", "--set", "sample.mean_radius=0.025",
            "--set", "sample.porosity=0.19", "--set", "test.max_strain=0.2", "--set", "test.stop_drop=0.0"]


def _children(pid: int) -> list[int]:
    kids = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            kids += [int(k) for k in (task / "children").read_text().split()]
        except OSError:
            pass
    return kids


def _tree(pid: int) -> list[int]:
    """pid and all its descendants."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += _children(p)
    return out


def _socket_inodes(pid: int) -> set[str]:
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").glob("*"):
        try:
            link = os.readlink(fd)
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[8:-1])
    return inodes


def _listening(pids) -> list[str]:
    """Listening TCP sockets and bound UDP sockets owned by `pids`, as 'proto local-address' lines."""
    owned = set().union(*(_socket_inodes(p) for p in pids))
    found = []
    for proto in ("tcp", "tcp6", "udp", "udp6"):
        table = Path(f"/proc/net/{proto}")
        if not table.exists():
            continue
        for line in table.read_text().splitlines()[1:]:
            cols = line.split()
            listening = cols[3] == "0A" if proto.startswith("tcp") else True
            if listening and cols[9] in owned:
                found.append(f"{proto} {cols[1]}")
    return found


# a LAMMPS run long enough to watch: the 1D chain of joint-p for 2 s of simulated time (about a minute)
LAMMPS_RUN = ["joint-p", "--engine", "lammps", "--set", "run.duration=2.0"]


def _start(tmp_path, out, run=LONG_RUN, log="yade.log"):
    """rockdyn running `run` into `out`, once its engine steps (a progress line in its log); and the engine's
    processes under it."""
    proc = subprocess.Popen([sys.executable, "-m", "rockdyn.cli", "run", *run, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    log = out / log
    # alone the LAMMPS run steps within 20 s; beside the suite's other worker it once took over 120 s
    deadline = time.time() + 300
    try:
        while not (log.exists() and "rockdyn-progress" in log.read_text()):
            assert proc.poll() is None, proc.stderr.read()[-2000:]
            assert time.time() < deadline, "the engine did not start stepping within 300 s"
            time.sleep(0.2)
    except AssertionError:
        if proc.poll() is None:                  # rockdyn takes its engine down with it: leave no run behind
            proc.send_signal(signal.SIGTERM)
            proc.communicate(timeout=60)
        raise
    engine = [p for p in _tree(proc.pid) if p != proc.pid]
    assert engine, "no engine process under rockdyn"
    return proc, engine


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _wait_gone(pids, seconds=10.0) -> list[int]:
    deadline = time.time() + seconds
    while time.time() < deadline and any(_alive(p) for p in pids):
        time.sleep(0.1)
    return [p for p in pids if _alive(p)]


def test_socket_scan_sees_a_listener():
    # the scan below is not blind: a socket this test opens is found
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        assert _listening([os.getpid()])


def test_live_run_listens_nowhere_and_holds_no_secret(tmp_path):
    out = tmp_path / "run"
    proc, yade = _start(tmp_path, out)
    try:
        time.sleep(1.0)                      # YADE's launcher would have opened its servers at start-up
        assert _listening(_tree(proc.pid)) == []
        cmd = (out / "command.txt").read_text()
        assert "launch.py" in cmd and " -x " not in cmd
    finally:
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    for path in out.rglob("*"):
        if path.is_file():
            text = path.read_bytes().lower()
            for secret in (b"cookie", b"auth ", b"password", b"token"):
                assert secret not in text, f"{path} contains {secret!r}"
    for secret in ("cookie", "password", "token"):
        assert secret not in err.lower()


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_catchable_signal_stops_yade_and_marks_the_run_failed(tmp_path, sig):
    out = tmp_path / "run"
    proc, yade = _start(tmp_path, out)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, err
    assert _wait_gone(yade, seconds=2.0) == [], "YADE outlived rockdyn"
    failed = json.loads((out / "failed.json").read_text())
    assert failed["error"] == "Interrupted" and signal.Signals(sig).name in failed["reason"]
    assert signal.Signals(sig).name in err and "Traceback" not in err
    time.sleep(1.0)
    assert not (out / "done.json").exists() and not (out / "metrics.json").exists()


def test_sigkill_of_rockdyn_kills_yade(tmp_path):
    out = tmp_path / "run"
    proc, yade = _start(tmp_path, out)
    proc.kill()
    proc.communicate(timeout=60)
    # at once: not only at its next progress line (every 5 s), when the closed pipe would stop it too
    assert _wait_gone(yade, seconds=2.0) == [], "YADE outlived a SIGKILL of rockdyn"
    time.sleep(1.0)
    assert not (out / "done.json").exists() and not (out / "metrics.json").exists()


@pytest.mark.lammps
@pytest.mark.parametrize("ranks", ["1", "2"])
def test_live_lammps_run_listens_nowhere_and_dies_with_rockdyn(tmp_path, ranks):
    # serial: lmp alone (its MPI transport held to shared memory); 2 ranks: mpich's forking launcher and its ranks
    out = tmp_path / "run"
    proc, lammps = _start(tmp_path, out, LAMMPS_RUN + ["--ranks", ranks], "log.lammps")
    try:
        time.sleep(1.0)
        tree = _tree(proc.pid)
        assert len(tree) >= (2 if ranks == "1" else 4)     # rockdyn, lmp (and mpiexec.gforker, a second rank)
        assert _listening(tree) == []
    finally:
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert _wait_gone(lammps, seconds=5.0) == [], "LAMMPS outlived rockdyn"
    failed = json.loads((out / "failed.json").read_text())
    assert failed["error"] == "Interrupted" and failed["log"] == "log.lammps"
    assert not (out / "done.json").exists() and not (out / "metrics.json").exists()
