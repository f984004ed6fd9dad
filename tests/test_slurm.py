"""The Slurm profile for real: a single-node Slurm on this machine (workflows/slurm/local_cluster.sh) runs
table5's YADE and checker runs as Slurm jobs through `--workflow-profile workflows/profiles/slurm`, and
Snakemake sees them finish; twice: on a cluster with accounting (slurmdbd and MariaDB, as at most sites) with
the profile's status command, sacct, and on one without, with --slurm-status-command squeue.

Opt-in, never in the default suite (`slow`): ROCKDYN_SLURM_TEST=1, as root (the test cluster's daemons run as
root; slurm-wlm, munge, slurmdbd and MariaDB's server and client cores are installed by apt-get if missing), on
a machine without a Slurm of its own. 61-74 s on an idle 2-core machine (README, "Running on Slurm"):

    ROCKDYN_SLURM_TEST=1 .venv/bin/pytest -m slow tests/test_slurm.py
"""
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "workflows" / "slurm" / "local_cluster.sh"
SYSTEM_CONF = Path("/etc/slurm/slurm.conf")
TIMEOUT = 600    # s for the whole workflow; it takes about 30 s

pytestmark = [pytest.mark.slow, pytest.mark.yade]


def skip_reason():
    if os.environ.get("ROCKDYN_SLURM_TEST") != "1":
        return "starts Slurm daemons on this machine: opt in with ROCKDYN_SLURM_TEST=1 (as root)"
    if os.geteuid() != 0:
        return "the test cluster's daemons (munged, slurmctld, slurmd) run as root: run as root"
    tools = ("munged", "slurmctld", "slurmd", "sbatch", "squeue")
    if not all(shutil.which(t) for t in tools) and not shutil.which("apt-get"):
        return "slurm-wlm and munge are not installed and there is no apt-get to install them"
    if SYSTEM_CONF.exists() and not SYSTEM_CONF.is_symlink():
        return f"{SYSTEM_CONF} exists: this machine has a Slurm of its own"
    if shutil.which("yade") is None:
        return "yade is not installed (make setup)"
    return None


def cluster_cmd(cluster_dir, *args):
    env = dict(os.environ, ROCKDYN_SLURM_DIR=str(cluster_dir))
    return subprocess.run(["bash", str(SCRIPT), *args], env=env, capture_output=True, text=True, timeout=900)


@pytest.fixture(params=["sacct", "squeue"])
def cluster(request, tmp_path_factory):
    """A running single-node cluster, with accounting (its jobs' status from sacct) or without (from squeue);
    stopped (daemons gone, its dir removed) whatever the test did."""
    reason = skip_reason()
    if reason:
        pytest.skip(reason)
    status = request.param
    cluster_dir = tmp_path_factory.mktemp("slurm") / "cluster"
    try:
        started = cluster_cmd(cluster_dir, "start", *(["--accounting"] if status == "sacct" else []))
        assert started.returncode == 0, started.stderr[-3000:]
        yield status
    finally:
        stopped = cluster_cmd(cluster_dir, "stop")
        assert stopped.returncode == 0, stopped.stderr[-3000:]
        assert not cluster_dir.exists()


@pytest.fixture
def workdir(tmp_path_factory):
    """This checkout's workflow and code, without its runs, results or Snakemake state."""
    dest = tmp_path_factory.mktemp("slurm-run") / "rockdyn"
    shutil.copytree(ROOT, dest, ignore=shutil.ignore_patterns(
        ".git", ".venv", "runs", "results", ".snakemake", ".pytest_cache", ".hypothesis", "__pycache__", "*.egg-info"))
    return dest


def test_slurm_profile_runs_table5(cluster, workdir):
    status = cluster
    targets = ["runs/yade/table5/metrics.json", "runs/checker/table5/metrics.json", "results/table5.md"]
    cmd = [sys.executable, "-m", "snakemake", "-s", "workflows/Snakefile", *targets,
           "--workflow-profile", "workflows/profiles/slurm",
           "--slurm-init-seconds-before-status-checks", "5",   # its default, 40 s, only slows the test
           "--set-threads", "yade_case=2",                     # a 2-CPU job: threads must become --cpus-per-task
           "--verbose"]                                        # to see which status command the plugin used
    if status == "squeue":
        cmd += ["--slurm-status-command", "squeue"]           # no accounting on this cluster: sacct cannot answer
    # the jobs (sbatch --export=ALL) run this checkout's code with the venv's python (the Snakefile's PY)
    env = dict(os.environ, PYTHONPATH=str(workdir / "src"))
    t0 = time.monotonic()
    res = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    elapsed = time.monotonic() - t0
    log = res.stdout + res.stderr
    assert res.returncode == 0, log[-4000:]
    print(f"snakemake on the test cluster ({status}): {elapsed:.1f} s")

    for engine in ("yade", "checker"):
        assert (workdir / "runs" / engine / "table5" / "metrics.json").stat().st_size > 0
    assert (workdir / "results" / "table5.md").is_file()
    # both runs were Slurm jobs (the table a localrule), and Snakemake saw each finish
    assert log.count("has been submitted with SLURM jobid") == 2, log[-4000:]
    assert "Finished jobid" in log and "(Rule: yade_case)" in log and "(Rule: checker_wave1d)" in log
    assert f"command={status}," in log and "could not check status" not in log, log[-4000:]
    # Slurm's view (finished jobs stay in squeue for MinJobAge = 600 s): both COMPLETED, the YADE job on 2 CPUs
    jobs = subprocess.run(["squeue", "-h", "-t", "all", "-o", "%i|%T|%C|%k"], capture_output=True, text=True,
                          timeout=60)
    assert jobs.returncode == 0, jobs.stderr
    rows = [line.split("|") for line in jobs.stdout.split()]
    assert sorted(state for _, state, _, _ in rows) == ["COMPLETED", "COMPLETED"], jobs.stdout
    assert {comment: int(cpus) for _, _, cpus, comment in rows} == {
        "rule_yade_case_wildcards_table5": 2, "rule_checker_wave1d_wildcards_table5": 1}, jobs.stdout
    if status == "sacct":   # and slurmdbd's: both jobs, COMPLETED
        acct = subprocess.run(["sacct", "-X", "-n", "-P", "-o", "JobID,State,AllocCPUS"], capture_output=True,
                              text=True, timeout=60)
        assert acct.returncode == 0, acct.stderr
        assert sorted(line.split("|")[1:] for line in acct.stdout.split()) == [["COMPLETED", "1"], ["COMPLETED", "2"]]


def test_slurm_profile_runs_lammps_on_two_ranks(cluster, workdir):
    # a multi-rank LAMMPS job: the rule's threads (= --config lammps_ranks) become --cpus-per-task, and rockdyn
    # starts the ranks inside the job (mpich's forking launcher: one node)
    if cluster == "sacct":
        pytest.skip("the status command does not matter here: run once, on the cluster without accounting")
    cmd = [sys.executable, "-m", "snakemake", "-s", "workflows/Snakefile", "runs/lammps/joint-soft/metrics.json",
           "--workflow-profile", "workflows/profiles/slurm", "--config", "lammps_ranks=2",
           "--slurm-init-seconds-before-status-checks", "5", "--slurm-status-command", "squeue"]
    env = dict(os.environ, PYTHONPATH=str(workdir / "src"))
    res = subprocess.run(cmd, cwd=workdir, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    assert res.returncode == 0, (res.stdout + res.stderr)[-4000:]
    metrics = json.loads((workdir / "runs" / "lammps" / "joint-soft" / "metrics.json").read_text())
    assert metrics["engine"] == "lammps" and metrics["ranks"] == 2
    jobs = subprocess.run(["squeue", "-h", "-t", "all", "-o", "%T|%C|%k"], capture_output=True, text=True, timeout=60)
    assert ["COMPLETED", "2", "rule_lammps_case_wildcards_joint-soft"] in [line.split("|") for line in jobs.stdout.split()]
