"""Bad input is refused before anything runs, with the field and the allowed range named."""
import subprocess
import sys

import pytest

from rockdyn import ConfigError, load_case
from rockdyn.cases import builder
from rockdyn.cli import main


def refused(name, overrides):
    with pytest.raises(ConfigError) as err:
        case = load_case(name, overrides)
        builder(case.kind).spec(case)
    return err.value


@pytest.mark.parametrize("override, field, words", [
    (["bar.colour=1"], "bar.colour", "unknown field"),
    (["input.frequency=-5"], "input.frequency", "(0, 1e+100]"),
    (["input.frequency=0"], "input.frequency", "(0, 1e+100]"),
    (["input.frequency='fast'"], "input.frequency", "must be a number"),
    (["bar.spacing=0"], "bar.spacing", "(0, 1e+100]"),
    (["bar.segments.0.material={density = -1.0, young = 1e9, poisson = 0.2}"], "bar.segments.0.material.density", "> 0"),
    (["bar.segments.0.material={density = 2700.0, young = 1e9, poisson = 0.5}"], "bar.segments.0.material.poisson", "(-1, 0.5)"),
    (["bar.segments.0.material={density = 2700.0, young = 1e9, poisson = -1.2}"], "bar.segments.0.material.poisson", "(-1, 0.5)"),
    (["bar.segments.0.material='granite'"], "bar.segments.0.material", "unknown material"),
    (["joint.tensile_strength=-1.0"], "joint.tensile_strength", "[0, inf]"),
    (["joint.cohesion=-2e6"], "joint.cohesion", "[0, inf]"),
    (["joint.friction_angle=95"], "joint.friction_angle", "[0, 90)"),
    (["joint.behaviour='gooey'"], "joint.behaviour", "'brittle', 'plastic'"),
    (["joint.position=30.0"], "joint.position", "inside a bond"),
    (["joint.position=100.0"], "joint.position", "(0, 60) m"),
    (["joint.angle=70"], "joint.angle", "[0, 50]"),
    (["bar.wave='Q'"], "bar.wave", "'P', 'S'"),
    (["bar.segments.0.length=60.05"], "bar.segments.0.length", "multiple of bar.spacing"),
    (["input.ppv=1.0"], "input", "exactly one of ppv, strain, stress"),
    (["run.dt_safety=1.5"], "run.dt_safety", "[0.01, 1]"),
    (["run.threads=0"], "run.threads", "[1, 256]"),
    (["run.allow_coarse='yes'"], "run.allow_coarse", "true or false"),
    (["gauges.incident=-3.0"], "gauges.incident", "[0, 1e+100] m"),
])
def test_bad_field_is_named_with_its_range(override, field, words):
    err = refused("joint-tension", override)
    assert err.field == field
    assert words in str(err)


def test_missing_field_is_named():
    with pytest.raises(ConfigError, match="input.frequency: missing"):
        from rockdyn.cases import validate
        import tomllib
        from rockdyn.config import case_path
        raw = tomllib.loads(case_path("table5").read_text())
        del raw["input"]["frequency"]
        validate(raw)


def test_coarse_spacing_refused_with_the_spacing_needed():
    err = refused("joint-p", ["bar.spacing=2.0", "joint.position=31.0", "gauges.incident=11.0", "gauges.transmitted=51.0"])
    assert err.field == "bar.spacing"
    assert "Eq. 1 needs spacing <=" in str(err)


def test_coarse_spacing_override_is_recorded():
    case = load_case("joint-p", ["bar.spacing=2.0", "joint.position=31.0", "gauges.incident=11.0",
                                 "gauges.transmitted=51.0", "run.allow_coarse=true"])
    lat = builder(case.kind).spec(case)["lattice"]
    assert lat["adequacy"]["override"] and not lat["adequacy"]["adequate"]


def test_adequacy_uses_the_spectrum_not_only_the_nominal_frequency():
    from rockdyn import pulse
    assert pulse.highest_frequency(100.0, 0.01) > 250.0


def test_cli_refuses_before_writing(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["run", "table5", "--out", str(out), "--set", "input.frequency=-1"])
    assert code != 0
    assert not out.exists()
    assert "input.frequency" in capsys.readouterr().err
    code = main(["check", "table5", "--out", str(out), "--set", "bar.segments.0.material.density=0"])
    assert code != 0 and not out.exists()
    assert "bar.segments.0.material.density" in capsys.readouterr().err


def test_override_inside_a_named_material_copies_it():
    case = load_case("table5", ["bar.segments.1.material.density=2700.0"])
    mat = case.params["bar"]["segments"][1]["material"]
    assert mat["density"] == 2700.0 and mat["young"] == 71.7e9


def test_user_case_file_and_overrides(tmp_path):
    text = (tmp_path / "mine.toml")
    from rockdyn.config import case_path
    text.write_text(case_path("joint-p").read_text().replace('name = "joint-p"', 'name = "mine"'))
    case = load_case(text, ["input.frequency=50", "run.duration=0.05"])
    assert case.name == "mine" and case.params["input"]["frequency"] == 50.0


def test_console_script_fields_lists_every_field():
    out = subprocess.run([sys.executable, "-m", "rockdyn.cli", "fields"], capture_output=True, text=True, check=True).stdout
    for field in ("bar.spacing", "joint.tensile_strength", "input.frequency", "run.allow_coarse"):
        assert f"`{field}`" in out


def test_readme_documents_every_field():
    from pathlib import Path

    from rockdyn import cases
    from rockdyn.config import field_reference
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    for kind in cases.kinds():
        assert field_reference(kind, cases.get(kind).SCHEMA) in readme, "README field reference is stale: paste `rockdyn fields`"
