"""2D dynamic bars of the Voronoi rock in the real YADE (small: 4 m x 0.3 m, periodic in y)."""
import meshio
import pytest

from rockdyn import load_case, run_case

pytestmark = pytest.mark.yade

SMALL = ["sample.width=4.0", "sample.height=0.3", "bar.gauges.near=1.0", "bar.gauges.far=3.0"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("bar2d")
    spall = SMALL[:2] + ["bar.gauges.near=1.0", "bar.gauges.far=2.0", "material.override.joint_tensile_strength=1e6"]
    return {"p": (d / "p", run_case(load_case("wavespeed-p", SMALL + ["run.duration=0.003", "run.frames=2"]), d / "p")),
            "spall": (d / "spall", run_case(load_case("spall", spall + ["run.frames=2"]), d / "spall"))}


def test_wave_speed_cross_correlation_agrees_with_first_arrival(runs):
    m = runs["p"][1]
    assert m["wave_speed"] == pytest.approx(m["wave_speed_first_arrival"], rel=0.03)
    assert m["adequacy"]["adequate"]


def test_wave_speed_within_5pc_of_the_static_speed_of_the_same_network(runs):
    # Sec. 5.3: Cp within 5 % of the static value. "Static" here is the bar's own network solved statically
    # (rockdyn.samples.network): another realisation of the Voronoi joints has other moduli (Table 6 notes).
    m = runs["p"][1]
    assert m["wave_speed"] == pytest.approx(m["network_static"]["cp"], rel=0.05)


def test_spall_detaches_fragments_at_the_free_end(runs):
    # Sec. 5.5 on a small bar with 1 MPa joints: the free end breaks off and flies away (lambda/2: next test).
    m = runs["spall"][1]
    assert m["ejected_fragments"] >= 1
    assert m["peak_ejection_velocity"] > m["ppv"]          # faster than the incident particle velocity
    assert m["free_end_peak_velocity"] > 1.5 * m["ppv"]    # the free surface roughly doubles the PPV


def test_spall_of_the_paper_case_meets_the_1d_theory(tmp_path):
    # Sec. 5.5, Fig 21 at the paper case's size (6 x 0.5 m, PPV 3 m/s, joints of no tensile strength, face
    # criterion); theory: references/analytic.md, "Spall". Issue 4: spall length within 10 % of lambda/2: the
    # ejection depth (where the fitted velocity profile A (1 + cos(pi d / D)) reaches zero) within 10 %, its
    # amplitude A within 10 % of the PPV. The threshold length (fragments faster than 5 % of the PPV) is made of
    # whole Voronoi cells: within one cell of lambda/2, the mean chord of hexagonal cells of the case's edge a,
    # pi sqrt(3)/4 a (0.34 m). The slab at the free end leaves with the theory's velocity averaged over its
    # particles within 5 %; fragments deeper than one wavelength, at rest in the theory, move by less than 5 % of
    # the PPV (rms).
    import math

    import pandas as pd

    case = load_case("spall", ["run.frames=0"])
    m = run_case(case, tmp_path / "spall")
    half, ppv = m["half_wavelength"], m["ppv"]
    assert m["ejection_depth"] == pytest.approx(half, rel=0.10)
    assert m["ejection_amplitude"] == pytest.approx(ppv, rel=0.10)
    chord = math.pi * math.sqrt(3) / 4 * case.params["sample"]["edge_length"]
    assert abs(m["ejected_length"] - half) <= chord
    first = pd.read_csv(tmp_path / "spall" / "fragments.csv").sort_values("depth").iloc[0]
    assert first.velocity == pytest.approx(first.theory_velocity, rel=0.05)
    assert m["deep_velocity_rms"] < 0.05 * ppv


def test_dynamic_frames_read_back(runs):
    run_dir = runs["spall"][0]
    assert (run_dir / "frames.pvd").exists()
    mesh = meshio.read(run_dir / "frames" / "f001.vtu")
    assert mesh.point_data["fragment_id"].max() >= 1              # the end has broken off
    assert {c.type for c in mesh.cells} == {"vertex", "line"}
    assert (run_dir / "fragments.csv").exists()


def test_checker_1d_spall_meets_the_theory(tmp_path):
    # rockdyn.checker.spall, joints of no tensile strength at the cell spacing s: every joint within lambda/2 opens
    # when the peak reaches the free end, and a slab between depths d1, d2 leaves with the mean of
    # PPV (1 + cos 2 pi d / lambda) over it (references/analytic.md, "Spall"); the ejected length can only be a
    # multiple of s, so it is held to lambda/2 within one s, the slab velocities to 5 %.
    import numpy as np
    import pandas as pd

    from rockdyn import check_case

    m = check_case(load_case("spall"), tmp_path / "spall")
    lam, ppv, s = 2 * m["half_wavelength"], m["ppv"], m["joint_spacing"]
    assert abs(m["ejected_length"] - lam / 2) <= s
    slabs = pd.DataFrame(m["slabs"])
    for row in slabs[slabs.ejected].itertuples():
        d = np.linspace(row.depth_min, row.depth_max, 201)
        theory = np.mean(np.where(d < lam / 2, ppv * (1 + np.cos(2 * np.pi * d / lam)), 0.0))
        assert row.velocity == pytest.approx(theory, rel=0.05, abs=0.05 * ppv)


def test_checker_chain_with_joint_springs_is_dispersive_and_still_spalls_lambda_half():
    # With the case's joint springs (Table 3 kn) in series every joint spacing, at the same modulus over a spacing,
    # the chain disperses the pulse: its trailing edge overshoots into tension (at the 3 m gauge of the spall case
    # -0.5 % of the peak, against -0.01 % without the springs). Its slabs still leave with the theory's velocities and
    # lambda/2 within one spacing: in 1D the tail alone does not lengthen the spall.
    from rockdyn.checker import spall

    case = load_case("spall", ["bar.gauges.near=3.0"])
    plain, jointed = spall.run(case).metrics, spall.run(case, joint_springs=True).metrics
    assert jointed["tail_near"] < -0.003 and plain["tail_near"] > -0.001
    assert abs(jointed["ejected_length"] - jointed["half_wavelength"]) <= jointed["joint_spacing"]
    assert jointed["peak_ejection_velocity"] == pytest.approx(plain["peak_ejection_velocity"], rel=0.01)
