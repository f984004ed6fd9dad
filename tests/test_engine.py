"""The YADE profile: failures are loud, named and never look complete."""
import json
import re
import shutil
import subprocess

import pytest

from rockdyn import RunFailed, YadeNotFound, load_case, run_case
from rockdyn.engines import _process, yade as engine
from rockdyn._paths import data_dir

pytestmark = pytest.mark.yade


def _rundir(tmp_path, body):
    d = tmp_path / "run"
    d.mkdir()
    for helper in ("rdyade.py", "launch.py"):
        shutil.copyfile(data_dir("yade_scripts") / helper, d / helper)
    (d / "run.py").write_text("import os, sys\nsys.path.insert(0, os.getcwd())\nimport rdyade\n" + body)
    return d


def test_successful_run_writes_done_json_last(tmp_path):
    d = _rundir(tmp_path, "O.dt = 1e-3\nO.run(10, True)\nrdyade.finish()\n")
    done = engine.execute(d, timeout=120)
    assert done["steps"] == 10 and done["yade_version"] == engine.yade_version()
    assert (d / "yade.log").exists() and (d / "command.txt").exists()
    # command.txt is the one line that reruns it by hand
    (d / "done.json").unlink()
    rerun = subprocess.run(["bash", "-c", (d / "command.txt").read_text()], capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr[-2000:]
    assert json.loads((d / "done.json").read_text())["steps"] == 10


def test_crash_names_run_dir_exit_code_and_log_tail(tmp_path):
    d = _rundir(tmp_path, "raise RuntimeError('bond table corrupt')\n")
    with pytest.raises(RunFailed) as err:
        engine.execute(d, timeout=120)
    msg = str(err.value)
    assert str(d) in msg and "exit code 1" in msg and "bond table corrupt" in msg
    assert not (d / "done.json").exists()


def test_blow_up_stops_the_run(tmp_path):
    d = _rundir(tmp_path, "rdyade.check_finite([float('nan')], 'gauge velocity')\nrdyade.finish()\n")
    with pytest.raises(RunFailed, match="numerical blow-up"):
        engine.execute(d, timeout=120)
    assert not (d / "done.json").exists()


def test_energy_growing_without_input_stops_the_run(tmp_path):
    # rdyade.EnergyGuard as the wave scripts use it: input over at 1 ms, then the energy runs away
    body = ("from yade import utils\nfrom yade.wrapper import NewtonIntegrator\n"
            "O.bodies.append(utils.sphere((0, 0, 0), 0.1))\nO.engines = [NewtonIntegrator()]\n"
            "guard = rdyade.EnergyGuard(1e-3)\nO.dt = 1e-4\n"
            "for k in range(40):\n    O.step()\n    guard(1.0 if O.time <= 1e-3 else 1.5 ** k)\nrdyade.finish()\n")
    d = _rundir(tmp_path, body)
    with pytest.raises(RunFailed, match="kinetic energy .* times its peak while the input lasted"):
        engine.execute(d, timeout=120)
    assert not (d / "done.json").exists()


def test_a_jobs_log_gets_a_progress_line_per_tenth_of_each_stage(tmp_path, capfd):
    # rdyade.Progress at every step of 1000, a stage line after step 500 (as drift2d.py's stages print them): stderr
    # not a terminal (a Snakemake or Slurm job's log) gets the stage line and the first progress line of each tenth,
    # counted again from the stage; echo=False writes nothing (the run folder's yade.log has every line)
    body = ("progress = rdyade.Progress(1000, period=0)\nO.dt = 1e-3\n"
            "for k in range(1000):\n    O.step()\n    progress()\n"
            "    if k == 499:\n        print('rockdyn-stage relax steps=500', flush=True)\nrdyade.finish()\n")
    d = _rundir(tmp_path, body)
    capfd.readouterr()
    engine.execute(d, timeout=120)
    err = capfd.readouterr().err
    lines = err.splitlines()
    assert "\r" not in err and len(lines) == 13, err
    assert re.fullmatch(r"\[[0-9]+ s\] stage relax steps=500", lines[6])
    tenths = [int(float(re.search(r"done=([0-9.]+)%", line).group(1)) // 10) for line in lines[:6] + lines[7:]]
    assert tenths == [0, 1, 2, 3, 4, 5, 5, 6, 7, 8, 9, 10]
    assert (d / "yade.log").read_text().count("rockdyn-progress") == 1000
    engine.execute(d, timeout=120, echo=False)
    assert capfd.readouterr().err == ""


def test_the_time_left_is_the_stages_pace_times_its_share_left(capsys):
    # An engine line without an eta (LAMMPS's) gets one from the stage's first progress line on: at 10 % after 5 s
    # and 30 % after 15 s, 10 s per 20 % leaves 35 s for the last 70 %; a stage line starts the count again; a
    # line with its own eta (YADE's) is left as it is
    shown = {}
    for elapsed, line in [(5, "rockdyn-progress iter=10 done=10.0%"), (15, "rockdyn-progress iter=30 done=30.0%"),
                          (16, "rockdyn-stage dynamic start"), (20, "rockdyn-progress iter=40 done=0.0%"),
                          (30, "rockdyn-progress iter=50 done=20.0%"), (31, "rockdyn-progress done=40.0% eta=7 s")]:
        _process._echo(line + "\n", "lines", shown, elapsed)
    assert capsys.readouterr().err.splitlines() == [
        "[5 s] progress iter=10 done=10.0%", "[15 s] progress iter=30 done=30.0% eta=35 s",
        "[16 s] stage dynamic start", "[20 s] progress iter=40 done=0.0%",
        "[30 s] progress iter=50 done=20.0% eta=40 s", "[31 s] progress done=40.0% eta=7 s"]


def test_timeout_kills_the_process_group(tmp_path):
    d = _rundir(tmp_path, "import time\ntime.sleep(60)\nrdyade.finish()\n")
    with pytest.raises(RunFailed, match="timed out"):
        engine.execute(d, timeout=3)
    assert not (d / "done.json").exists()


def _clear_profile_caches():
    for cached in (engine.find_yade, engine.yade_python, engine.yade_version):
        cached.cache_clear()


def test_missing_yade_is_a_clear_error(monkeypatch, tmp_path):
    _clear_profile_caches()
    monkeypatch.setenv("ROCKDYN_YADE", str(tmp_path / "no-such-yade"))
    try:
        with pytest.raises(YadeNotFound, match="apt-get install -y yade"):
            run_case(load_case("table5"), tmp_path / "out")
        assert not (tmp_path / "out").exists()
    finally:
        _clear_profile_caches()


def test_run_directory_is_self_describing(yade_metrics, runs_dir):
    d = runs_dir / "table5"
    for name in ("params.json", "run.py", "rdyade.py", "yade.log", "histories.csv", "done.json", "metrics.json"):
        assert (d / name).exists(), name
    params = json.loads((d / "params.json").read_text())
    assert params["case"]["name"] == "table5" and params["lattice"]["bonds"]


def test_same_case_same_metrics(tmp_path, yade_metrics):
    again = run_case(load_case("joint-shear-failure"), tmp_path / "again")
    first = yade_metrics["joint-shear-failure"]
    for key in ("transmitted_stress", "reflected_stress", "spectral_transmission", "steps"):
        assert again[key] == first[key]


def test_auto_threads_resolved_by_the_model_size(tmp_path, monkeypatch):
    case = load_case("joint-p", ["run.threads='auto'"])
    m = run_case(case, tmp_path / "small")
    assert m["threads"] == 1 and " -j 1 " in (tmp_path / "small" / "command.txt").read_text()
    monkeypatch.setattr(engine, "AUTO_THREADS_ABOVE", m["particles"] - 1)   # the same chain is now a large model
    m = run_case(case, tmp_path / "large")
    assert m["threads"] == 2 and " -j 2 " in (tmp_path / "large" / "command.txt").read_text()
