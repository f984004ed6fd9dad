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


def test_spall_length_is_half_a_wavelength(runs):
    # Sec. 5.5: "the width of the ejected area corresponded with exactly one-half of the wavelength";
    # here with a joint tensile strength of 1 MPa (at 0 the 24 MPa compression pulse already opens the
    # joints of a bonded-particle packing, see the report), lambda = Cp / f with the measured Cp.
    m = runs["spall"][1]
    half = 0.5 * m["wave_speed"] / m["frequency"]
    assert m["ejected_fragments"] >= 1
    assert m["ejected_length"] == pytest.approx(half, rel=0.10)
    assert m["peak_ejection_velocity"] > m["ppv"]


def test_dynamic_frames_read_back(runs):
    run_dir = runs["spall"][0]
    assert (run_dir / "frames.pvd").exists()
    mesh = meshio.read(run_dir / "frames" / "f001.vtu")
    assert mesh.point_data["fragment_id"].max() >= 1              # the end has broken off
    assert {c.type for c in mesh.cells} == {"vertex", "line"}
    assert (run_dir / "fragments.csv").exists()
