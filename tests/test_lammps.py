"""The second engine: the paper's 1D suite on the real LAMMPS (BPM package), against the analytic values and
against the real YADE on the same case files (issue 14).

Both engines run the same bond law (YADE's CohFrictPhys; on LAMMPS rockdyn's plugin, bond_style
rockdyn/cohfrict: issue 20). Tolerances: the two codes integrate the same equations with the same step, so the
1D metrics must agree to 0.1 % of the incident amplitude (measured: 1e-6 or better); the inclined and shear
joints are also compared at 10 m/s, where the chain is as linear. The static tests of a Voronoi sample are
brittle: the failure path of one sample can fork on round-off (see test_ucs_agrees_with_yade_over_seeds).
"""
import math
import os
import re
import subprocess
import sys
import time

import numpy as np
import pytest

from rockdyn import ConfigError, load_case, run_case
from rockdyn.checker import analytic
from rockdyn.engines import metric_table
from rockdyn.metricdoc import differences
from rockdyn.references import paper

from reference_values import elastic, table5

pytestmark = [pytest.mark.yade, pytest.mark.lammps]

EXACT = ["table5", "joint-p", "joint-soft", "joint-tension", "joint-tension-reflection"]
SHEAR = ["joint-p45", "joint-s"]
STRONG = ["input.ppv=10"]          # a 10 m/s wave (see the module docstring)
METRICS = ["incident_strain", "reflected_strain", "transmitted_strain", "incident_stress", "reflected_stress",
           "transmitted_stress", "incident_velocity", "reflected_velocity", "transmitted_velocity"]


@pytest.fixture(scope="session")
def lammps_metrics(runs_dir):
    """metrics.json of the 1D paper cases, on LAMMPS (2-4 s each)."""
    return {name: run_case(load_case(name), runs_dir / f"{name}-lammps", engine="lammps") for name in EXACT + SHEAR}


@pytest.fixture(scope="session")
def strong(runs_dir):
    """The elastic P45 and S joints at 10 m/s on both engines: {name: (yade, lammps)}."""
    return {name: tuple(run_case(load_case(name, STRONG), runs_dir / f"{name}-strong-{e}", engine=e)
                        for e in ("yade", "lammps")) for name in SHEAR}


def assert_same(y, lm, tol):
    """Every wave metric within `tol` of the incident amplitude of the same quantity."""
    for key in METRICS:
        scale = abs(y["incident_" + key.split("_")[1]])
        assert abs(y[key] - lm[key]) <= tol * scale, f"{key}: yade {y[key]:.8g}, lammps {lm[key]:.8g}"


def test_table5_strains_within_a_tenth_of_a_percent_of_the_analytic(lammps_metrics):
    m, a = lammps_metrics["table5"], table5()
    for key in ("incident", "reflected", "transmitted"):
        assert m[f"{key}_strain"] == pytest.approx(a[key], rel=1e-3), key


def test_a_jobs_log_gets_lammps_progress_with_the_time_left(tmp_path, capfd):
    # LAMMPS prints no ETA; rockdyn adds one from the wall time per percent since the stage's first progress line.
    # stderr is not a terminal here (a Snakemake or Slurm job's log): a progress line per tenth, each after the
    # first with eta=N s; the last, past 90 % done, has less than a fifth of the run's wall time left (the formula
    # itself: tests/test_engine.py::test_the_time_left_is_the_stages_pace_times_its_share_left)
    capfd.readouterr()
    start = time.time()
    run_case(load_case("joint-soft"), tmp_path / "run", engine="lammps")
    wall = time.time() - start
    lines = [line for line in capfd.readouterr().err.splitlines() if " progress " in line]
    assert len(lines) >= 10 and "eta=" not in lines[0], lines
    eta = [re.search(r" done=([0-9.]+)% eta=([0-9]+) s$", line) for line in lines[1:]]
    assert all(eta), lines
    assert float(eta[-1].group(1)) > 90 and int(eta[-1].group(2)) <= 0.2 * wall + 1, (wall, lines)


@pytest.mark.parametrize("name", EXACT)
def test_lammps_and_yade_agree_where_the_law_maps_exactly(name, lammps_metrics, yade_metrics):
    y, lm = yade_metrics[name], lammps_metrics[name]
    assert lm["engine"] == "lammps" and lm["lammps_version"]
    assert_same(y, lm, 1e-3)
    if "failure_stress_normal" in y:
        assert lm["split_at_joint"] == y["split_at_joint"]
        assert lm["broken_bonds"] == y["broken_bonds"]
        assert lm["failure_stress_normal"] == pytest.approx(y["failure_stress_normal"], rel=1e-3)
        assert lm["failure_time"] == pytest.approx(y["failure_time"], rel=1e-3)


@pytest.mark.parametrize("name", SHEAR)
def test_inclined_and_shear_joints_agree_at_ten_metres_per_second(name, strong):
    y, lm = strong[name]
    assert_same(y, lm, 1e-3)


@pytest.mark.parametrize("name", ["joint-p", "joint-p45", "joint-s"])
def test_paper_joint_transmits_the_wave_on_lammps(name, lammps_metrics):
    # Sec. 5.2: "the compression wave passes through the joint virtually unaltered" (YADE's test, on LAMMPS)
    m = lammps_metrics[name]
    assert m["transmission_stress"] >= 0.99 and m["transmission_velocity"] >= 0.99
    assert not m["joint_broken"]


def test_soft_joint_matches_displacement_discontinuity_on_lammps(lammps_metrics):
    m = lammps_metrics["joint-soft"]
    rock = elastic("rock")
    for f, ratio in zip(m["spectral_frequencies"], m["spectral_transmission"]):
        assert ratio == pytest.approx(analytic.joint_transmission(2 * math.pi * f, rock["zp"], 20e9), rel=0.02), f"at {f} Hz"


@pytest.mark.parametrize("name", ["joint-tension", "joint-tension-reflection"])
def test_tensile_failure_on_lammps_within_yades_tolerance(name, lammps_metrics):
    m = lammps_metrics[name]
    assert m["split_at_joint"] and m["broken_bonds"] == [m["joint_bond"]]
    assert m["failure_stress_normal"] == pytest.approx(paper()["joints"]["voronoi"]["tensile_strength"], rel=0.02)


def test_a_plastic_joint_caps_the_transmitted_stress_as_on_yade(yade_metrics, tmp_path):
    # Fig 13: the perfectly plastic joint (c = 16 MPa, phi = 0) slides at its strength on both engines
    y = yade_metrics["joint-shear-failure"]
    lm = run_case(load_case("joint-shear-failure"), tmp_path / "run", engine="lammps")
    assert lm["joint_peak_shear_stress"] == pytest.approx(paper()["joint_tests"]["shear_failure_cohesion"], rel=1e-6)
    for key in ("transmitted_stress", "reflected_stress", "transmitted_velocity"):
        assert lm[key] == pytest.approx(y[key], rel=1e-3), key


def test_two_ranks_give_the_serial_result(lammps_metrics, runs_dir):
    two = run_case(load_case("joint-soft"), runs_dir / "joint-soft-lammps-2ranks", engine="lammps", ranks=2)
    one = lammps_metrics["joint-soft"]
    assert two["ranks"] == 2
    for key in METRICS:
        assert two[key] == pytest.approx(one[key], rel=1e-9, abs=1e-15), key


def test_ejection_threshold_and_velocity_within_half_a_percent_of_yade(tmp_path):
    from rockdyn.sweeps import ejection_threshold

    from test_eject import closed, overrides

    star = closed(60, 3, 0)["threshold"]
    found = {e: ejection_threshold("eject", 60, 3, tmp_path / e, engine=e, rel_tol=1e-3, start=star)["threshold"]
             for e in ("yade", "lammps")}
    assert found["lammps"] == pytest.approx(found["yade"], rel=5e-3)
    case = load_case("eject", overrides(60, 3, 0.5 * star))
    v = {e: run_case(case, tmp_path / f"half-{e}", engine=e)["ejection_velocity"] for e in ("yade", "lammps")}
    assert np.isfinite(v["yade"]) and v["lammps"] == pytest.approx(v["yade"], rel=5e-3)


# the small samples of test_static (0.5 x 1 m, r = 25 mm), both engines run to max_strain (no early stop)
SMALL = ["sample.width=0.5", "sample.height=1.0", "sample.mean_radius=0.025", "sample.porosity=0.19",
         "test.stop_drop=0.0"]


@pytest.fixture(scope="module")
def static_pairs(tmp_path_factory):
    """Direct tension and UCS of the same Voronoi sample (same particles and bonds) on both engines."""
    d = tmp_path_factory.mktemp("static-engines")
    cases = {"tension": load_case("direct-tension", SMALL), "ucs": load_case("ucs", SMALL + ["test.max_strain=4e-3"])}
    return {name: {e: run_case(case, d / f"{name}-{e}", engine=e) for e in ("yade", "lammps")} for name, case in cases.items()}


@pytest.mark.parametrize("test", ["tension", "ucs"])
def test_same_sample_same_slope(test, static_pairs):
    # the bonds' normal and shear springs map exactly: the elastic slope and Poisson ratio agree
    y, lm = static_pairs[test]["yade"], static_pairs[test]["lammps"]
    assert lm["particles"] == y["particles"] and lm["bonds"] == y["bonds"]
    assert lm["modulus_2d"] == pytest.approx(y["modulus_2d"], rel=0.01)
    assert lm["poisson_2d"] == pytest.approx(y["poisson_2d"], rel=0.02)


def test_direct_tension_strength_within_five_percent(static_pairs):
    # in tension the joints fail in tension (Fn > T) on both engines
    y, lm = static_pairs["tension"]["yade"], static_pairs["tension"]["lammps"]
    assert lm["peak_stress"] == pytest.approx(y["peak_stress"], rel=0.05)


# Five samples: a brittle sample's post-peak path can fork (seed 1's joints: 74 broken in tension on YADE, 91 on
# LAMMPS with the plugin's contacts, 74 with the granular pair style it had before; seeds 4-7 within 1 of YADE's)
SEEDS = (1, 2, 3, 4, 5)


@pytest.fixture(scope="module")
def ucs_seeds(tmp_path_factory):
    """The UCS of five small Voronoi samples (seeds 1-5), each on both engines."""
    d = tmp_path_factory.mktemp("ucs-seeds")
    out = {}
    for seed in SEEDS:
        case = load_case("ucs", SMALL + ["test.max_strain=4e-3", f"sample.voronoi_seed={seed}", f"sample.packing_seed={seed}"])
        out[seed] = {e: run_case(case, d / f"{seed}-{e}", engine=e) for e in ("yade", "lammps")}
    return out


def test_ucs_agrees_with_yade_over_seeds(ucs_seeds):
    # the same Mohr-Coulomb bond on both engines: the UCS of each sample within 15 % (a brittle sample's failure
    # path can fork: seed 5 measured +9.5 %, seeds 1-4 within 0.6 %), their mean within 5 %
    ratios = [ucs_seeds[s]["lammps"]["peak_stress"] / ucs_seeds[s]["yade"]["peak_stress"] for s in SEEDS]
    assert all(abs(r - 1) < 0.15 for r in ratios), ratios
    assert np.mean(ratios) == pytest.approx(1.0, abs=0.05), ratios


BREAKS = ["broken_tension_joint", "broken_tension_intra", "broken_shear_joint", "broken_shear_intra"]


@pytest.mark.parametrize("key", BREAKS)
def test_ucs_breaks_bonds_by_kind_and_mode_as_yade(key, ucs_seeds):
    # summed over the seeds: the joints open in tension and the intact rock fails in shear, within 10 % on both
    # engines; the rare kinds (a handful of bonds) within 1 % of all the bonds broken
    y = sum(ucs_seeds[s]["yade"][key] for s in SEEDS)
    lm = sum(ucs_seeds[s]["lammps"][key] for s in SEEDS)
    total = sum(ucs_seeds[s]["yade"][k] for s in SEEDS for k in BREAKS)
    if key in ("broken_tension_joint", "broken_shear_intra"):
        assert y > 0 and lm == pytest.approx(y, rel=0.10)
    else:
        assert abs(lm - y) <= 0.01 * total, (lm, y, total)


def test_triaxial_confinement_is_refused_on_lammps(tmp_path):
    with pytest.raises(ConfigError, match="test.confinement"):
        run_case(load_case("triaxial", SMALL), tmp_path / "run", engine="lammps")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("name", ["wavespeed-p", "wavespeed-s"])
def test_table6_wave_speeds_within_two_percent_of_yade(name, runs_dir):
    # the same periodic Voronoi bar (same particles and bonds), Eq. 7 input and Lysmer ends on both engines
    bar = ["sample.width=4.0", "sample.height=0.3", "bar.gauges.near=1.0", "bar.gauges.far=3.0", "run.duration=0.003"]
    y, lm = (run_case(load_case(name, bar), runs_dir / f"{name}-{e}", engine=e) for e in ("yade", "lammps"))
    assert lm["particles"] == y["particles"] and lm["bonds"] == y["bonds"]
    assert lm["wave_speed"] == pytest.approx(y["wave_speed"], rel=0.02)
    assert lm["amplitude_far"] == pytest.approx(y["amplitude_far"], rel=0.02)


def test_face_joints_are_refused_on_lammps(tmp_path):
    with pytest.raises(ConfigError, match="bar.joint_criterion"):
        run_case(load_case("wavespeed-p", ["bar.joint_criterion=face"]), tmp_path / "run", engine="lammps")
    assert not (tmp_path / "run").exists()


# a small elastic drift: a = 0.6 m circle in a 4 m square under 10/10 MPa, then a 1 m/s, 500 Hz P wave from below
DRIFT = ["opening.shape=circle", "opening.radius=0.6", "sample.width=4.0", "sample.height=4.0", "sample.mean_radius=0.05",
         "sample.edge_length=0.4", "insitu.sxx=10e6", "insitu.syy=10e6", "input.frequency=500.0", "input.ppv=1.0",
         "bonds.breakable=false", "run.frames=2", "name=small-drift"]


@pytest.fixture(scope="module")
def drift_pair(tmp_path_factory):
    d = tmp_path_factory.mktemp("drift-engines")
    case = load_case("drift", DRIFT)
    return {e: run_case(case, d / e, engine=e) for e in ("yade", "lammps")}


def test_drift_stages_reach_equilibrium_on_lammps(drift_pair):
    m = drift_pair["lammps"]
    assert m["insitu_stress_error"] < 0.02                       # the stage's own criterion (2 %)
    assert all(v < 1e-3 for v in m["unbalanced_force"].values())
    assert m["static_broken_bonds"] == 0 and m["dynamic_broken_bonds"] == 0 and m["excavated"] > 0


@pytest.mark.parametrize("key, tol", [("convergence_horizontal", 0.02), ("convergence_vertical", 0.02),
                                      ("springline_hoop_static", 0.03), ("springline_hoop_dynamic_peak", 0.03),
                                      ("ppv_free_field", 0.01), ("ppv_wall_max", 0.02)])
def test_drift_on_lammps_agrees_with_yade(drift_pair, key, tol):
    # the same sample, stages and free-field boundary; what differs is stated in engines/lammps/drift.py (the
    # unbalanced-force measure, a continuous ramp, no relaxation of the wall torques): within a few percent
    y, lm = drift_pair["yade"][key], drift_pair["lammps"][key]
    assert lm == pytest.approx(y, rel=tol)


@pytest.fixture(scope="module")
def spring_pair(tmp_path_factory):
    d = tmp_path_factory.mktemp("drift-springs")
    case = load_case("drift", DRIFT + ["dynamic.boundary=spring"])
    return {e: run_case(case, d / e, engine=e) for e in ("yade", "lammps")}


@pytest.mark.parametrize("key, tol", [("springline_hoop_dynamic_peak", 0.03), ("ppv_free_field", 0.01), ("ppv_wall_max", 0.02)])
def test_far_field_springs_on_lammps_are_yades(drift_pair, spring_pair, key, tol):
    # the viscous-spring boundary (drift2d.py's boundary(), the plugin's fix rockdyn/freefield ... spring): the
    # wave's response at the opening as on YADE within the dead-load pair's tolerances, and on each engine the
    # springs change it (they act on the field the opening scatters) by less than those tolerances
    y, lm = spring_pair["yade"][key], spring_pair["lammps"][key]
    assert lm == pytest.approx(y, rel=tol)
    for e in ("yade", "lammps"):
        assert spring_pair[e][key] != drift_pair[e][key]
        assert spring_pair[e][key] == pytest.approx(drift_pair[e][key], rel=tol)


@pytest.mark.parametrize("engine", ["yade", "lammps"])
def test_drift_metrics_keys_are_declared_on_both_engines(drift_pair, engine):
    # as tests/test_drift.py's, for a circle struck by a wave: the adequacy record, and each engine's own keys
    undeclared, missing = differences(metric_table("drift"), drift_pair[engine], load_case("drift", DRIFT).params)
    assert not undeclared and not missing, f"undeclared: {sorted(undeclared)}; declared, not written: {sorted(missing)}"


def test_a_fracturing_drift_gives_the_same_numbers_whatever_its_frames(tmp_path):
    # each frame cuts the dynamic run into `run` pieces: the bonds' and contacts' shear forces still advance once a
    # step and the wave's clock counts steps, so 0 and 3 frames give the same run to the last digit (before, LAMMPS's
    # `time`, summed anew at each run, moved the wall's PPV in the 11th digit, and fracture amplifies such digits)
    small = ["sample.width=7", "sample.height=7", "sample.mean_radius=0.12", "sample.edge_length=1.0",
             "opening.shape=circle", "opening.radius=1.2", "name=frames"]
    a, b = (run_case(load_case("drift", small + [f"run.frames={k}"]), tmp_path / str(k), engine="lammps") for k in (0, 3))
    assert a["dynamic_broken_bonds"] > 0
    for key in ("dynamic_broken_bonds", "ppv_wall_max", "ejected_mass", "energy_balance", "springline_hoop_dynamic_peak"):
        assert a[key] == b[key], key


@pytest.mark.parametrize("args, field", [(["--engine", "lammps", "--ranks", "0"], "--ranks"),
                                         (["--engine", "lammps", "--ranks", "two"], "--ranks"),
                                         (["--ranks", "2"], "--ranks")])       # YADE runs on threads
def test_bad_ranks_are_refused_before_anything_is_written(tmp_path, args, field):
    out = tmp_path / "run"
    res = subprocess.run([sys.executable, "-m", "rockdyn.cli", "run", "joint-p", "--out", str(out), *args],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and f"rockdyn: error: {field}:" in res.stderr, res.stderr
    assert not out.exists()


def test_missing_lammps_is_named_with_the_install_line(tmp_path):
    out = tmp_path / "run"
    env = dict(os.environ, ROCKDYN_LMP=str(tmp_path / "no-lmp"))
    res = subprocess.run([sys.executable, "-m", "rockdyn.cli", "run", "joint-p", "--engine", "lammps", "--out", str(out)],
                         capture_output=True, text=True, timeout=120, env=env)
    assert res.returncode == 2 and "LAMMPS (lmp) not found" in res.stderr and "pip install" in res.stderr, res.stderr
    assert not out.exists()


def test_a_finished_lammps_run_is_analysed_again_from_its_outputs(lammps_metrics, runs_dir, tmp_path):
    # `rockdyn analyse`: metrics.json from the run's outputs by the same analysis, the same file to the byte; the
    # failure of an earlier analysis (failed.json) is cleared once one finishes
    import shutil

    from rockdyn.engines import analyse

    run = shutil.copytree(runs_dir / "table5-lammps", tmp_path / "run")
    before = (run / "metrics.json").read_text()
    (run / "metrics.json").unlink()
    (run / "failed.json").write_text('{"case": "table5", "error": "TypeError"}')
    m = analyse(run)
    assert (run / "metrics.json").read_text() == before and not (run / "failed.json").exists()
    assert m["engine"] == "lammps" and m["ranks"] == lammps_metrics["table5"]["ranks"]
