"""A YADE run ends after its last whole step, and the same case and seed give the same numbers (issue 22, sec. 5).

The race (measured before the fix): a PyRunner ending the run with O.pause() clears YADE's looping flag at once
(ThreadRunner::stop), so O.run(..., True) returned while the loop thread still ran the rest of the step; the
script's closing record() then ran beside the loop's own and a drift run failed in save_table with columns of
unequal length. rdyade.stop_after_step sets stopAtIter instead, which YADE tests after the whole step
(SimulationFlow::singleAction). The harness below holds the loop's recorder, on the step that ends the run,
between its two appends until the script has taken its closing record (2 s at most): with O.pause() the script
wakes inside the step and is caught every time; with stop_after_step it wakes after the step. An earlier harness
relied on a slow recorder and the GIL's switching instead: it caught the race in 23 of 30 runs here and in none of
30 on a CI machine, so it could not show the stop harness's pass meant anything.
"""
import json
import subprocess

import pytest

from rockdyn import load_case, run_case

pytestmark = pytest.mark.yade

HARNESS = """
import json, os, sys, threading, time
from yade import O, utils
from yade.wrapper import ForceResetter, NewtonIntegrator, PyRunner
sys.path.insert(0, os.getcwd())
import rdyade
mode, repeats, stop_at = sys.argv[-3], int(sys.argv[-2]), int(sys.argv[-1])


def record():
    # The loop's recorder, on the step that ends the run, holds between its two appends until the script has
    # taken its closing record (or WAIT s have passed): a script that wakes inside the step is caught every time.
    looping = threading.current_thread() is not threading.main_thread()
    hist["a"].append(O.iter)
    if looping and O.iter == stop_at:
        inside.set()
        closed.wait(WAIT)
    hist["b"].append(O.iter)


def control():                      # on a recording step (both every step), as drift2d's control() ends the run
    if O.iter >= stop_at:
        O.pause() if mode == "pause" else rdyade.stop_after_step()


WAIT = 2.0
uneven = 0
for k in range(repeats):
    O.reset()
    for i in range(20):
        O.bodies.append(utils.sphere((i, 0, 0), 0.4))
    hist = {"a": [], "b": []}
    inside, closed = threading.Event(), threading.Event()
    O.engines = [ForceResetter(), NewtonIntegrator(), PyRunner(iterPeriod=1, command="control()"),
                 PyRunner(iterPeriod=1, command="record()")]
    O.dt = 1e-3
    O.run(-1, True)
    inside.wait(WAIT)               # the loop has reached its last record (at once, if the step is over)
    record()                        # the script's closing record, as drift2d.py and static2d.py do
    closed.set()
    while O.iter <= stop_at:        # let a loop still inside its step finish it before the next O.reset()
        time.sleep(0.01)
    time.sleep(0.1)
    uneven += hist["a"] != hist["b"] or hist["a"] != list(range(1, stop_at + 2))
json.dump({"uneven": uneven}, open("result.json", "w"))
"""


def _harness(tmp_path, mode, repeats=3, limit=120):
    """Runs that ended unevenly out of `repeats`, ending the loop with `mode` ("pause" or "stop")."""
    from rockdyn._paths import data_dir
    from rockdyn.engines import yade

    d = tmp_path / mode
    d.mkdir()
    for helper in ("rdyade.py", "launch.py"):
        (d / helper).write_text((data_dir("yade_scripts") / helper).read_text())
    (d / "end.py").write_text(HARNESS)
    subprocess.run(yade.command(1, "end.py", mode, str(repeats), "5"), cwd=d, check=True, capture_output=True,
                   timeout=limit)
    return json.loads((d / "result.json").read_text())["uneven"]


def test_stop_after_step_ends_the_run_after_the_whole_step(tmp_path):
    assert _harness(tmp_path, "stop") == 0


def test_the_harness_catches_the_race_of_a_pause_inside_the_loop(tmp_path):
    # The same harness with O.pause(): it must catch the race every time, or the test above proves nothing
    assert _harness(tmp_path, "pause") == 3


def test_no_script_ends_a_run_with_pause_inside_the_loop():
    from rockdyn._paths import data_dir

    offenders = [p.name for p in data_dir("yade_scripts").glob("*.py") if "O.pause()" in p.read_text()]
    assert offenders == []


# A small fracturing drift (sxx = 2 syy, PPV 3 m/s): bonds break in the static stages and in the wave.
FRACTURING = ["opening.shape=circle", "opening.radius=0.6", "sample.width=4.0", "sample.height=4.0",
              "sample.mean_radius=0.05", "sample.edge_length=0.4", "insitu.sxx=20e6", "insitu.syy=10e6",
              "input.frequency=250.0", "input.ppv=3.0", "run.frames=0", "name=repeat"]
REPEATED = ("static_broken_bonds", "dynamic_broken_bonds", "dynamic_failure_depth", "ejected_mass",
            "ejected_fragments", "ejection_velocity_max", "energy_demand_max")


def test_a_fracturing_drift_run_twice_gives_the_same_numbers(tmp_path):
    # One YADE thread (run.threads = "auto" gives one): the force sums are in a fixed order, so a run repeats
    # bit for bit; with two threads they are not, and fracture amplifies the last digits (the k2 cell).
    case = load_case("drift", FRACTURING)
    first, second = (run_case(case, tmp_path / k) for k in ("a", "b"))
    assert first["dynamic_broken_bonds"] > 0
    assert {k: first[k] for k in REPEATED} == {k: second[k] for k in REPEATED}
    assert (tmp_path / "a" / "bonds.csv").read_text() == (tmp_path / "b" / "bonds.csv").read_text()
