"""The paper's 1D wave suite in the real YADE and on the independent checker (Sec. 5.1-5.2)."""
import math

import pytest

from rockdyn.checker import analytic
from rockdyn.references import paper

from reference_values import elastic, table5

pytestmark = pytest.mark.yade


@pytest.mark.parametrize("engine", ["yade", "checker"])
def test_table5_strains_within_half_percent(engine, yade_metrics, checker_metrics):
    m = (yade_metrics if engine == "yade" else checker_metrics)["table5"]
    a = table5()
    assert m["incident_strain"] == pytest.approx(a["incident"], rel=5e-3)
    assert m["reflected_strain"] == pytest.approx(a["reflected"], rel=5e-3)
    assert m["transmitted_strain"] == pytest.approx(a["transmitted"], rel=5e-3)


@pytest.mark.parametrize("name", ["joint-p", "joint-p45", "joint-s"])
def test_paper_joint_transmits_the_wave(name, yade_metrics):
    # Sec. 5.2: "the compression wave passes through the joint virtually unaltered"
    m = yade_metrics[name]
    assert m["transmission_stress"] >= 0.99
    assert m["transmission_velocity"] >= 0.99
    assert not m["joint_broken"]


def test_soft_joint_matches_displacement_discontinuity(yade_metrics):
    # Pyrak-Nolte et al. (1990): |T| = 1/sqrt(1 + (omega Z / 2 kn)^2), spectral ratio, 2 % tolerance
    m = yade_metrics["joint-soft"]
    rock = elastic("rock")
    for f, ratio in zip(m["spectral_frequencies"], m["spectral_transmission"]):
        expected = analytic.joint_transmission(2 * math.pi * f, rock["zp"], 20e9)
        assert ratio == pytest.approx(expected, rel=0.02), f"at {f} Hz"


def test_shear_failure_caps_transmitted_stress(yade_metrics):
    # Sec. 5.2, Fig 13: a 36 MPa shear wave across c = 16 MPa, phi = 0 transmits "almost exactly 16 MPa"
    ref = paper()["joint_tests"]
    m = yade_metrics["joint-shear-failure"]
    assert m["incident_stress"] == pytest.approx(ref["shear_wave_peak_stress"], rel=0.01)
    assert m["transmitted_stress_filtered"] == pytest.approx(ref["shear_failure_transmitted"], rel=0.05)
    assert m["transmitted_stress"] == pytest.approx(ref["shear_failure_transmitted"], rel=0.05)
    assert m["joint_peak_shear_stress"] == pytest.approx(ref["shear_failure_cohesion"], rel=1e-6)


@pytest.mark.parametrize("name", ["joint-tension", "joint-tension-reflection"])
def test_tensile_failure_splits_the_bar_at_the_joint(name, yade_metrics):
    m = yade_metrics[name]
    strength = paper()["joints"]["voronoi"]["tensile_strength"]
    assert m["split_at_joint"]
    assert m["broken_bonds"] == [m["joint_bond"]]          # only the joint bond broke
    lo, hi = m["joint_bond_span"]
    assert lo < 30.05 < hi                                   # and it is the one holding the joint
    assert m["failure_stress_normal"] == pytest.approx(strength, rel=0.02)


def test_reflection_failure_happens_after_the_free_end_reflection(yade_metrics):
    # the compression passes the joint intact; tension only after reflection at the free end (60 m)
    m = yade_metrics["joint-tension-reflection"]
    cp = elastic("rock")["cp"]
    assert m["joint_peak_compression"] == pytest.approx(1.0e6, rel=0.01)
    assert m["failure_time"] > (60.0 + 29.95) / cp


METRICS = ["incident_strain", "reflected_strain", "transmitted_strain", "incident_stress", "reflected_stress",
           "transmitted_stress", "incident_velocity", "reflected_velocity", "transmitted_velocity"]


@pytest.mark.parametrize("name", ["table5", "joint-p", "joint-p45", "joint-s", "joint-soft",
                                  "joint-shear-failure", "joint-tension", "joint-tension-reflection"])
def test_checker_and_yade_agree_within_one_percent(name, yade_metrics, checker_metrics):
    # Differences are measured against the incident amplitude of the same quantity, so a
    # near-zero reflection is compared on the scale of the wave that made it.
    y, c = yade_metrics[name], checker_metrics[name]
    for key in METRICS:
        scale = abs(y["incident_" + key.split("_")[1]])
        assert abs(y[key] - c[key]) <= 0.01 * scale, f"{key}: yade {y[key]:.6g}, checker {c[key]:.6g}"
    if "failure_stress_normal" in y:
        assert c["failure_stress_normal"] == pytest.approx(y["failure_stress_normal"], rel=0.01)
        assert c["split_at_joint"] == y["split_at_joint"]


def test_adequacy_recorded(yade_metrics):
    for m in yade_metrics.values():
        assert m["adequacy"]["adequate"] and not m["adequacy"]["override"]
        assert m["adequacy"]["spacing"] <= m["adequacy"]["spacing_needed"]


SOFT = ["joint.kn=2e9", "joint.ks=0.925e9", "input.frequency=250"]     # ten times softer than joint-soft, a lower f


def test_a_record_that_cuts_the_joint_tail_is_refused():
    # issue 11: spectral_transmission came out 40 % low when run.duration cut off a soft joint's tail
    from rockdyn import ConfigError, load_case

    with pytest.raises(ConfigError, match=r"run.duration: must hold the transmitted pulse and the joint's tail: at least 0.0213 s"):
        load_case("joint-soft", SOFT)


def test_soft_joint_spectrum_with_the_whole_tail(tmp_path):
    # with the record the refusal asks for, the checker's |T| at f/4 is Pyrak-Nolte's 1/sqrt(1 + (omega Z/2k)^2)
    # (references/analytic.md); 2 %: the window's own leakage at the lowest analysed frequency
    from rockdyn import check_case, load_case
    from rockdyn.checker.analytic import joint_transmission
    from rockdyn.materials import elastic

    m = check_case(load_case("joint-soft", SOFT + ["run.duration=0.0225"]), tmp_path / "c")
    z = elastic("rock", "rock")["zp"]
    f0 = m["spectral_frequencies"][0]
    assert m["spectral_transmission"][0] == pytest.approx(joint_transmission(2 * math.pi * f0, z, 2e9), rel=0.02)
