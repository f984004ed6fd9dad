"""Long runs: a killed workflow leaves nothing that looks done and finishes on rerun; a failed run is
marked FAILED in the report while the rest of it is still written."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rockdyn import RunFailed, load_case, run_case

pytestmark = pytest.mark.yade

ROOT = Path(__file__).resolve().parents[1]


def _checkout(tmp_path):
    """The parts of the source tree the workflow reads, in a fresh folder (runs/ and results/ empty)."""
    root = tmp_path / "checkout"
    for part in ("workflows", "yade_scripts", "postprocess", "references", "src"):     # src: the rules' code inputs
        shutil.copytree(ROOT / part, root / part)
    return root


def _paper(root, *targets):
    return [sys.executable, "-m", "rockdyn.cli", "paper", "--directory", str(root), "--cores", "1", *targets]


def test_sigkill_mid_run_then_rerun_finishes(tmp_path):
    root = _checkout(tmp_path)
    target = "runs/yade/direct-tension/metrics.json"
    run_dir = root / "runs" / "yade" / "direct-tension"
    proc = subprocess.Popen(_paper(root, target), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    log = run_dir / "yade.log"
    deadline = time.time() + 120
    while time.time() < deadline and not (log.exists() and "rockdyn-progress" in log.read_text()):
        assert proc.poll() is None, "the workflow ended before it could be killed"
        time.sleep(0.2)
    assert log.exists(), "YADE never started"
    os.killpg(proc.pid, signal.SIGKILL)          # Snakemake, rockdyn and YADE at once, as a power cut would
    proc.wait()
    time.sleep(0.5)
    assert not (run_dir / "done.json").exists() and not (run_dir / "metrics.json").exists()
    assert (root / ".snakemake" / "locks").exists() and any((root / ".snakemake" / "locks").iterdir())

    rerun = subprocess.run(_paper(root, target), capture_output=True, text=True, timeout=600)
    assert rerun.returncode == 0, rerun.stdout[-2000:] + rerun.stderr[-2000:]
    done = json.loads((run_dir / "done.json").read_text())
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert done["steps"] == metrics["steps"] > 0 and metrics["peak_stress"] > 0
    assert not (run_dir / "failed.json").exists()


def test_failed_run_is_marked_and_the_report_still_written(tmp_path):
    runs, results = tmp_path / "runs", tmp_path / "results"
    run_dir = runs / "yade" / "ucs"
    with pytest.raises(RunFailed, match="timed out"):
        run_case(load_case("ucs", ["run.timeout=16"]), run_dir)   # above the refusal (3 x 16 s > ~40 s estimated), below the run (~60-80 s)
    failed = json.loads((run_dir / "failed.json").read_text())
    assert failed["case"] == "ucs" and "timed out after 16 s" in failed["reason"]
    assert not (run_dir / "done.json").exists() and not (run_dir / "metrics.json").exists()

    res = subprocess.run([sys.executable, str(ROOT / "postprocess" / "report.py"), "--runs", str(runs), "--out", str(results),
                          "--partial"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    report = (results / "report.md").read_text()
    assert "1 run(s) FAILED" in report and "## static: not produced" in report
    row = [line for line in report.splitlines() if line.startswith(f"| {run_dir} |")]
    assert row and "| FAIL |" in row[0] and "timed out" in row[0]
    assert 'class="fail">FAIL<' in (results / "report.html").read_text()
