"""A run folder never mixes two runs: a rerun empties it first, another case's run is refused."""
import json

import pytest

from rockdyn import ConfigError, check_case, load_case, run_case

pytestmark = pytest.mark.yade

SMALL_TENSION = ["sample.width=0.5", "sample.height=1.0", "sample.mean_radius=0.025", "sample.porosity=0.19",
                 "test.max_strain=2e-6"]


@pytest.fixture(scope="module")
def static_folder(tmp_path_factory):
    """A real static run's folder: sample.npz, frames.pvd and frames/ beside the histories."""
    d = tmp_path_factory.mktemp("rundir") / "run"
    run_case(load_case("direct-tension", SMALL_TENSION), d)
    assert (d / "sample.npz").exists() and (d / "frames.pvd").exists() and (d / "frames").is_dir()
    return d


def _listing(folder):
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*")}


def test_another_case_is_refused_and_the_folder_kept(static_folder):
    before = _listing(static_folder)
    for run in (lambda: run_case(load_case("table5"), static_folder), lambda: check_case(load_case("table5"), static_folder)):
        with pytest.raises(ConfigError, match=r"--out: .* holds a run of case 'direct-tension' .*--replace"):
            run()
        assert _listing(static_folder) == before


def test_replace_leaves_nothing_of_the_earlier_run(static_folder, tmp_path):
    import shutil

    d = tmp_path / "run"
    shutil.copytree(static_folder, d)
    (d / "frames_raw").mkdir()
    (d / "frames_raw" / "f0001.csv").write_text("x\n")
    run_case(load_case("table5"), d, replace=True)
    left = _listing(d)
    for old in ("sample.npz", "frames.pvd", "frames", "frames_raw"):
        assert old not in left, old
    assert json.loads((d / "run.json").read_text()) == {"case": "table5", "kind": "wave1d", "engine": "yade"}
    assert json.loads((d / "metrics.json").read_text())["case"] == "table5"


def test_rerun_of_the_same_case_empties_the_folder(tmp_path):
    d = tmp_path / "run"
    check_case(load_case("table5"), d)
    (d / "stale.csv").write_text("from an earlier run\n")
    check_case(load_case("table5"), d)
    assert _listing(d) == {"run.json", "histories.csv", "metrics.json"}


def test_a_folder_rockdyn_did_not_write_is_never_emptied(tmp_path):
    d = tmp_path / "mine"
    d.mkdir()
    (d / "notes.txt").write_text("my field notes\n")
    for replace in (False, True):
        with pytest.raises(ConfigError, match="--out: .* holds no rockdyn run"):
            check_case(load_case("table5"), d, replace=replace)
    assert _listing(d) == {"notes.txt"}


def test_a_finished_run_is_analysed_again_from_its_outputs_without_its_engine(static_folder, tmp_path, monkeypatch):
    # `rockdyn analyse`: metrics.json from the run's outputs by the same analysis, the same file to the byte, with
    # no YADE to be found (the engine is not run again)
    import shutil

    from rockdyn.engines import analyse

    run = shutil.copytree(static_folder, tmp_path / "run")
    before = (run / "metrics.json").read_text()
    (run / "metrics.json").unlink()
    monkeypatch.setenv("ROCKDYN_YADE", str(tmp_path / "no-yade-here"))
    m = analyse(run)
    assert (run / "metrics.json").read_text() == before and m["engine"] == "yade"


def test_a_run_that_did_not_finish_is_not_analysed_and_its_folder_kept(static_folder, tmp_path):
    import shutil

    from rockdyn.engines import analyse

    run = shutil.copytree(static_folder, tmp_path / "run")
    (run / "done.json").unlink()
    before = _listing(run)
    with pytest.raises(ConfigError, match=r"--out: the yade run in .* did not finish \(no done.json\): run its case again"):
        analyse(run)
    assert _listing(run) == before
    (tmp_path / "empty").mkdir()
    with pytest.raises(ConfigError, match=r"--out: .* holds no rockdyn run"):
        analyse(tmp_path / "empty")
    checker = tmp_path / "checker"
    check_case(load_case("table5"), checker)
    with pytest.raises(ConfigError, match=r"--out: .* is a checker run: run its case again"):
        analyse(checker)
