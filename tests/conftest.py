"""Shared fixtures: real YADE runs of the paper's 1D cases, once per session, plus the checker."""
import shutil

import pytest

from rockdyn import check_case, load_case, run_case

WAVE_CASES = ["table5", "joint-p", "joint-p45", "joint-s", "joint-soft", "joint-shear-failure",
              "joint-tension", "joint-tension-reflection"]


def yade_available() -> bool:
    return shutil.which("yade") is not None


@pytest.fixture(scope="session")
def runs_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("runs")


@pytest.fixture(scope="session")
def yade_metrics(runs_dir):
    """metrics.json of every 1D paper case, run in the real YADE (a few seconds each)."""
    if not yade_available():
        pytest.fail("yade is not installed: run `make test`, which installs it")
    return {name: run_case(load_case(name), runs_dir / name) for name in WAVE_CASES}


@pytest.fixture(scope="session")
def checker_metrics(runs_dir):
    """metrics.json of every 1D paper case on the independent numpy checker."""
    return {name: check_case(load_case(name), runs_dir / f"{name}-checker") for name in WAVE_CASES}
