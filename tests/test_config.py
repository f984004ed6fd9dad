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


def test_readme_documents_every_metric():
    # README's block between the metrics markers is `rockdyn metrics`, as printed (a stale README fails)
    import re
    from pathlib import Path

    out = subprocess.run([sys.executable, "-m", "rockdyn.cli", "metrics"], capture_output=True, text=True, check=True).stdout
    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = re.search(r"<!-- metrics:begin \(generated by `rockdyn metrics`\) -->\n(.*)<!-- metrics:end -->", readme, re.S)
    assert block, "README has no metrics block"
    assert block.group(1) == out, "README metrics reference is stale: paste `rockdyn metrics`"
    assert "`insitu_stress_measured.sxx` | Pa |" in out and "`energy_demand_max` | kJ/m2 |" in out


def test_metrics_of_a_kind_without_a_declaration_is_refused(capsys):
    assert main(["metrics", "wave1d"]) == 2
    assert "kind: one of 'drift'" in capsys.readouterr().err


# ------------------------------------------------------------------ run.threads = "auto"
@pytest.mark.parametrize("value", ["0", "257", "'two'", "'Auto'", "1.5", "true"])
def test_bad_threads_refused_naming_auto_and_the_range(value):
    with pytest.raises(ConfigError) as err:
        load_case("direct-tension", [f"run.threads={value}"])
    assert err.value.field == "run.threads"
    assert "must be 'auto' or an integer in [1, 256], got" in str(err.value)


@pytest.mark.parametrize("value", ["0", "two", "1.5"])
def test_bad_threads_option_refused(value):
    from rockdyn.cases import get
    from rockdyn.config import check_option

    with pytest.raises(ConfigError, match=r"--threads: must be 'auto' or an integer in \[1, 256\], got"):
        check_option(value, get("static").SCHEMA, "run.threads", "--threads")


def test_threads_take_auto_or_an_integer():
    from rockdyn.cases import get
    from rockdyn.config import check_option

    for kind, case in (("static", "direct-tension"), ("wave1d", "table5"), ("bar2d", "spall")):
        assert load_case(case, ["run.threads='auto'"]).params["run"]["threads"] == "auto"
        assert load_case(case, ["run.threads=2"]).params["run"]["threads"] == 2
        assert check_option("auto", get(kind).SCHEMA, "run.threads", "--threads") == "auto"
        assert check_option("3", get(kind).SCHEMA, "run.threads", "--threads") == 3
    assert load_case("direct-tension").params["run"]["threads"] == 1       # the default stays one thread


def test_auto_threads_are_1_up_to_the_threshold_and_2_above():
    from rockdyn.engines import yade

    n = yade.AUTO_THREADS_ABOVE
    assert yade.auto_threads(n) == yade.resolve_threads("auto", n) == 1
    assert yade.auto_threads(n + 1) == yade.resolve_threads("auto", n + 1) == 2
    assert yade.auto_threads(10) == 1 and yade.auto_threads(None) == 1       # unknown size: one thread
    assert yade.resolve_threads(3, 10) == 3 and yade.resolve_threads(1, 10 * n) == 1   # a number is kept


def test_case_threads_come_from_the_fields_without_building_the_sample(monkeypatch):
    import math

    from rockdyn.cases import static
    from rockdyn.engines import yade

    def refuse(*args, **kwargs):
        raise AssertionError("the sample was built")
    monkeypatch.setattr(static, "make_sample", refuse)
    small = load_case("direct-tension")                          # 1 x 2 m at r = 0.02 m: about 1300 particles
    side = 0.02 * math.sqrt(4 * yade.AUTO_THREADS_ABOVE)          # about 2.1 x the threshold
    large = load_case("direct-tension", [f"sample.width={side}", f"sample.height={side}"])
    assert yade.case_particles(small) < yade.AUTO_THREADS_ABOVE < yade.case_particles(large)
    assert yade.case_threads(small) == 1 and yade.case_threads(large) == 2
    assert yade.case_threads(load_case("table5")) == 1          # a 1D chain of 801 nodes
