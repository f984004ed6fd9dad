"""`rockdyn calibrate` (issue 21): targets refused before any run, and real-YADE fits on a small sample (0.5 x 1 m)."""
import pytest

from rockdyn import load_case, materialfile, run_case
from rockdyn.calibration import calibrate, paper_targets, read_spec
from rockdyn.errors import ConfigError

# tests/test_static.py's small sample (200 particles, two 0.25 m blocks across)
SMALL = ["sample.width=0.5", "sample.height=1.0", "sample.mean_radius=0.025", "sample.porosity=0.19"]


def _small() -> str:
    """The top-level overrides line of a calibration file for the small sample."""
    return "overrides = [" + ", ".join(f'"{o}"' for o in SMALL) + "]\n"


def _file(tmp_path, text):
    path = tmp_path / "targets.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("text, field", [
    ("[targets]\nucs = -5e6\n", "targets.ucs"),
    ("[targets]\nucs = 1e5\n", "targets.ucs"),                        # below the paper's tensile strength
    ("[targets]\npoisson = 0.6\n", "targets.poisson"),
    ("[targets]\nyoung = 50e9\n", "targets.young"),                    # E needs nu (plane strain E')
    ("[targets]\nyoung = 50e9\nmodulus_2d = 50e9\npoisson = 0.2\n", "targets.young"),
    ("[targets]\ncohesion_typo = 1e6\n", "targets.cohesion_typo"),
    ("[targets]\nucs = {value = 1e8, tolerance = 0.0}\n", "targets.ucs.tolerance"),
    ("[targets]\nucs = {tolerance = 0.1}\n", "targets.ucs"),
    ("[targets]\ntensile_strength = 'high'\n", "targets.tensile_strength"),
    ("[fit]\nseeds = [2, 2]\n", "fit.seeds"),
    ("[fit]\nmax_iterations = 0\n", "fit.max_iterations"),
    ("[cases]\ntension = 'no-such-case'\n", "case"),
    ("overrides = ['sample.mean_radius=-1']\n", "sample.mean_radius"),
])
def test_bad_targets_are_refused_naming_the_field(tmp_path, text, field):
    with pytest.raises(ConfigError) as err:
        read_spec(_file(tmp_path, text))
    assert err.value.field == field


def test_targets_default_to_the_paper_and_young_becomes_plane_strain(tmp_path):
    spec = read_spec(_file(tmp_path, "[targets]\nyoung = 48e9\npoisson = 0.2\nucs = {value = 1.2e8, tolerance = 0.04}\n"),
                     overrides=["sample.mean_radius=0.03"], fidelity="paper")
    assert spec["targets"]["modulus_2d"] == pytest.approx(48e9 / (1 - 0.2 ** 2))
    assert spec["targets"]["tensile_strength"] == paper_targets()["tensile_strength"]
    assert spec["tolerances"]["ucs"] == 0.04
    assert spec["sets"][-1] == "sample.mean_radius=0.03"              # --set wins over the fidelity
    assert "sample.mean_radius=0.0125" in spec["sets"]


@pytest.mark.yade
def test_calibration_to_the_paper_reproduces_the_committed_file(tmp_path):
    # from the paper's tables mapped directly (E' 28 GPa, T 0.46 MPa: far off), to the paper's targets, the mean
    # over two seeds; the result meets the targets as the committed calibrated.toml does, within the tolerances
    path = _file(tmp_path, _small() + "[fit]\nseeds = [2, 3]\nstart = 'table'\nmax_iterations = 5\nmeasure_ucs = false\n")
    res = calibrate(path, out=tmp_path / "paper.toml", work=tmp_path / "runs")
    assert res["verdict"] == "converged", res["reason"]
    committed = materialfile.read("calibrated")["achieved"]
    for k, tol in res["tolerances"].items():
        assert abs(res["errors"][k]) <= tol
        assert res["achieved"][k] == pytest.approx(committed[k], rel=2 * tol)    # both within tol of the target
    assert len(res["runs"]) <= 2 * 5
    written = materialfile.read(str(tmp_path / "paper.toml"))
    assert written["micro"] == pytest.approx(res["micro"])
    # a case names the file, and the same seed gives the same run as the fit's (reproducible)
    again = run_case(load_case("direct-tension", SMALL + ["sample.voronoi_seed=2", f"material.micro='{tmp_path}/paper.toml'"]),
                     tmp_path / "again")
    last = [r for r in res["runs"] if r["seed"] == 2][-1]
    assert again["peak_stress"] == pytest.approx(last["tensile_strength"], rel=1e-9)


@pytest.mark.yade
def test_an_unreachable_poisson_ratio_is_reported_by_name(tmp_path):
    # nu 0.45 needs ks/kn below its bound (0.01): the fit stops there and names the target, never loops on
    path = _file(tmp_path, _small() + "[targets]\npoisson = 0.45\n[fit]\nseeds = [2]\nmax_iterations = 8\nmeasure_ucs = false\n")
    res = calibrate(path, out=tmp_path / "nu.toml", work=tmp_path / "runs")
    assert res["verdict"] == "unreachable"
    assert "poisson" in res["reason"] and "shear_ratio" in res["reason"]
    assert len(res["runs"]) < 8
    assert materialfile.read(str(tmp_path / "nu.toml"))["micro"]["shear_ratio"] == pytest.approx(0.01)


@pytest.mark.yade
def test_a_second_rock_is_reached_or_reported(tmp_path):
    # a stiff strong rock: E' 50 GPa, nu 0.22, tensile 8 MPa, UCS 120 MPa (UCS / T = 15, the paper's rock ~130)
    path = _file(tmp_path, _small() + "[targets]\nmodulus_2d = 50e9\npoisson = 0.22\ntensile_strength = 8e6\nucs = 120e6\n"
                           "[fit]\nseeds = [2, 3]\nmax_iterations = 8\n")
    res = calibrate(path, out=tmp_path / "rock2.toml", work=tmp_path / "runs")
    if res["verdict"] == "converged":
        assert all(abs(res["errors"][k]) <= tol for k, tol in res["tolerances"].items())
        assert res["micro"]["joint_tensile_strength"] > 10 * materialfile.read("calibrated")["micro"]["joint_tensile_strength"]
    else:
        assert any(k in res["reason"] for k in res["targets"])
    written = materialfile.read(str(tmp_path / "rock2.toml"))
    assert written["achieved"]["ucs"] == pytest.approx(res["achieved"]["ucs"])
