"""The Snakemake workflow: the DAG builds, locally and with the Slurm profile (dry runs only)."""
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def dry_run(*extra):
    cmd = [sys.executable, "-m", "snakemake", "-s", "workflows/Snakefile", "--dry-run", "--forceall", *extra]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("profile", ["local", "slurm"])
def test_profile_dry_run_lists_every_case(profile):
    res = dry_run("--workflow-profile", f"workflows/profiles/{profile}")
    assert res.returncode == 0, res.stderr[-2000:]
    text = res.stdout + res.stderr
    for case in ("table5", "joint-shear-failure", "joint-tension-reflection"):
        assert f"runs/yade/{case}/metrics.json" in text
        assert f"runs/checker/{case}/metrics.json" in text
    assert "rule report" in text


def test_paper_fidelity_changes_the_table5_run():
    res = dry_run("--cores", "1", "--config", "fidelity=paper", "--printshellcmds")
    assert res.returncode == 0, res.stderr[-2000:]
    assert "bar.spacing=0.1" in res.stdout + res.stderr


def test_big_jobs_get_the_threads_auto_gives_them():
    """Each YADE run of a case gets the cores run.threads = "auto" gives it (estimated from the case's fields),
    or the run.threads its case file states, at most the cores given to Snakemake."""
    import re

    from rockdyn import load_case
    from rockdyn.engines.yade import case_threads

    res = dry_run("--cores", "2", "--config", "fidelity=paper", "--printshellcmds")
    assert res.returncode == 0, res.stderr[-2000:]
    fidelity = tomllib.loads((ROOT / "workflows" / "fidelity" / "paper.toml").read_text())
    seen = re.findall(r"rockdyn\.cli run workflows/cases/([a-z0-9-]+)\.toml --out runs/yade/\1 --threads (\d+)", res.stdout + res.stderr)
    assert len(seen) > 10
    for case, threads in seen:
        path = ROOT / "workflows" / "cases" / f"{case}.toml"
        if "threads" in tomllib.loads(path.read_text()).get("run", {}):      # stated in the file (drift.toml: 1)
            expected = load_case(path, fidelity.get(case, {})).params["run"]["threads"]
        else:
            expected = case_threads(load_case(path, fidelity.get(case, {})))
        assert int(threads) == min(2, int(expected)), case
    assert ("drift", "1") in seen                                  # a fracturing run on one thread: it repeats


def test_the_drift_study_runs_each_cell_beside_its_no_wave_baseline():
    """Each grid cell of the paper-rock study and its frequency's no-wave baseline run the same sample, rock and
    domain (their commands differ only in the wave's --set options), for every frequency and seed of the study."""
    import re

    res = dry_run("--cores", "2", "--printshellcmds", "drift_study")
    assert res.returncode == 0, res.stderr[-2000:]
    commands = {m["tag"]: m["sets"] for m in re.finditer(
        r"--engine lammps --ranks 2 (?P<sets>.*?) --set run\.frames=0 --set name=drift-(?P<tag>[a-z0-9-]+) ", res.stdout)}
    for f in ("20", "40", "60"):
        for s in (1, 2, 3):
            cell, baseline = commands[f"v1-f{f}-d6-w15-s{s}"], commands[f"nowave-f{f}-d6-w15-s{s}"]
            assert cell.endswith(f" --set input.ppv=1 --set input.frequency={f}")
            assert baseline == cell.replace("--set input.ppv=1 ", "--set input.wave=none ")
            assert f"--set sample.packing_seed={s} --set sample.voronoi_seed={s + 1}" in baseline
    # every run on the spring boundary, and the dead-load cells the same commands on the dead load
    assert all("--set dynamic.boundary=spring" in c for t, c in commands.items() if not t.startswith("dead-"))
    for cell in ("base", "v1-f20", "v1-f40"):
        for s in (1, 2, 3):
            spring, dead = commands[f"{cell}-d6-w15-s{s}"], commands[f"dead-{cell}-d6-w15-s{s}"]
            assert dead == spring.replace("--set dynamic.boundary=spring", "--set dynamic.boundary=dead")
    # a damaged exterior (ext<share>-<cell>, named ext<share with p for the dot>-...): its twin's command with the
    # far-field springs at that share of 2 G / r
    exterior = [t for t in commands if t.startswith("ext")]
    assert len(exterior) >= 6
    for tag in exterior:
        twin = tag.split("-", 1)[1]
        command, share = commands[tag].rsplit(" --set dynamic.exterior_stiffness=", 1)
        assert command == commands[twin] and 0 < float(share) < 1
        assert tag.startswith("ext" + share.replace(".", "p") + "-")
