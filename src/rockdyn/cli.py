"""Command line: rockdyn run | check | analyse | sweep | sample | calibrate | cases | fields | metrics | paper."""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

from . import __version__
from .errors import ConfigError, Interrupted, RockdynError


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="rockdyn", description="Dynamic rock-mass modelling workflows on YADE.")
    ap.add_argument("--version", action="version", version=f"rockdyn {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    from .engines import MODULES as ENGINES

    for name, text in (("run", "run a case (in YADE unless --engine says otherwise)"),
                       ("check", "run a case on the independent numpy checker (= run --engine checker)")):
        p = sub.add_parser(name, help=text)
        p.add_argument("case", help="case file (.toml) or the name of a paper case (see `rockdyn cases`)")
        p.add_argument("--out", help="output folder (default runs/<engine>/<name>)")
        p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                       help="override a field for this run, dotted keys (input.frequency=200); repeatable")
        p.add_argument("--replace", action="store_true",
                       help="empty an output folder that holds another case's run first (default: refuse)")
        if name == "run":
            p.add_argument("--engine", choices=ENGINES, default="yade", help="the engine that runs the case")
            p.add_argument("--threads", help="YADE threads: an integer, or auto (2 for a large model, 1 otherwise; default run.threads)")
            p.add_argument("--ranks", help="MPI ranks of a LAMMPS run (default 1: serial, no MPI process manager)")
    p = sub.add_parser("sweep", help="ejecting-block sweeps of one (f, PPV): strength grid or threshold by bisection")
    p.add_argument("sweep", choices=["eject-grid", "eject-threshold"])
    p.add_argument("--engine", choices=ENGINES, default="yade")
    p.add_argument("--frequency", required=True, help="Hz")
    p.add_argument("--ppv", required=True, help="m/s")
    p.add_argument("--fractions", default="0,0.2,0.4,0.6,0.8,0.9,0.97,inf",
                   help="eject-grid: joint strengths as fractions of the rigid-block threshold, comma separated")
    p.add_argument("--case", default="eject", help="the ejecting-block case (default: eject)")
    p.add_argument("--out", required=True, help="eject-grid: parent folder of the runs; eject-threshold: folder of the bisection")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="further overrides of the case, e.g. joint.position=18 (a 2 m block)")
    p = sub.add_parser("sample", help="build and plot the Voronoi-clustered sample of a static case")
    p.add_argument("case")
    p.add_argument("--out", help="output folder (default runs/samples/<name>)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    p = sub.add_parser("calibrate", help="fit bond micro-parameters to macro targets (E', nu, tensile strength, UCS)")
    p.add_argument("targets", help="targets file (.toml), e.g. workflows/calibration.toml")
    p.add_argument("--out", help="material file to write (default workflows/materials/calibrated.toml)")
    p.add_argument("--work", default="runs/calibration", help="folder for the calibration runs")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="case field for both tests, e.g. sample.mean_radius=0.03 (the resolution to calibrate at)")
    p.add_argument("--fidelity", help="take the tests' sample resolution from workflows/fidelity/<name>.toml (e.g. paper)")
    p.add_argument("--sensitivity", action="store_true",
                   help="measure d ln(macro)/d ln(micro) at the file's fit.start instead of fitting (--out: a .md table)")
    p.add_argument("--measure", action="store_true",
                   help="measure the macro properties of fit.start (e.g. at another resolution) beside the targets, no fit")
    p = sub.add_parser("analyse", help="compute a finished run's metrics.json again from its outputs (after a change "
                                       "of the analysis), without running the engine again")
    p.add_argument("runs", nargs="+", metavar="RUN", help="run folder(s) of finished YADE or LAMMPS runs")
    sub.add_parser("cases", help="list the paper cases")
    sub.add_parser("fields", help="print every field of every case kind, with units and ranges")
    p = sub.add_parser("metrics", help="print every metrics.json key of a case kind, with units and meanings")
    p.add_argument("kind", nargs="?", help="a case kind that declares its metrics (default: every such kind)")
    p = sub.add_parser("paper", help="run the whole paper workflow with Snakemake")
    p.add_argument("targets", nargs="*", help="Snakemake targets (default: the report)")
    p.add_argument("--dry-run", action="store_true", help="print what would run")
    p.add_argument("--cores", default="all")
    p.add_argument("--fidelity", default="default", help="default | paper (workflows/fidelity/*.toml)")
    p.add_argument("--profile", help="Snakemake profile folder (default workflows/profiles/local; or .../slurm)")
    p.add_argument("--directory", help="source checkout to run in (default: the one rockdyn is installed from)")
    args = ap.parse_args(argv)
    try:
        return _COMMANDS[args.command](args)
    except Interrupted as exc:               # SIGTERM/SIGINT/SIGHUP while YADE ran: YADE stopped, folder marked failed
        print(f"rockdyn: {exc}", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print("rockdyn: interrupted", file=sys.stderr)
        return 128 + signal.SIGINT
    except RockdynError as exc:
        print(f"rockdyn: error: {exc}", file=sys.stderr)
        return 2


def _run(args) -> int:
    """`rockdyn run` and `rockdyn check` (the checker engine)."""
    from . import cases, rundir
    from .cases import load_case
    from .config import check_option
    from .runner import run_case

    engine = "checker" if args.command == "check" else args.engine
    case = load_case(args.case, args.overrides)
    threads = getattr(args, "threads", None)
    threads = None if threads is None else check_option(threads, cases.get(case.kind).SCHEMA, "run.threads", "--threads")
    out = rundir.default(engine, case.name) if args.out is None else args.out
    # run_case refuses a kind the engine does not model and an unusable --out before anything is written
    metrics = run_case(case, out, threads=threads, replace=args.replace, engine=engine,
                       ranks=getattr(args, "ranks", None))
    _summary(case.name, engine, out, metrics)
    return 0


def _analyse(args) -> int:
    """`rockdyn analyse RUN...`: each folder's metrics.json from its outputs by this version's analysis."""
    from .engines import analyse

    for out in args.runs:
        metrics = analyse(out)
        _summary(metrics["case"], metrics["engine"], out, metrics)
    return 0


def _summary(name, engine, out, metrics):
    keys = [k for k in ("incident_strain", "reflected_strain", "transmitted_strain", "transmission_stress",
                        "transmitted_stress", "split_at_joint", "failure_stress_normal", "wall_time") if k in metrics]
    print(f"{name} ({engine}) -> {Path(out) / 'metrics.json'}")
    for k in keys:
        print(f"  {k:28s} {metrics[k]}")


def _sample(args) -> int:
    from .cases import load_case
    from .rundir import check_out
    from .samples import make_sample, plot

    case = load_case(args.case, args.overrides)
    if "sample" not in case.params:
        raise ConfigError("kind", f"a case with a [sample] (static, bar2d), got case {case.name} of kind {case.kind!r}")
    out = check_out(f"runs/samples/{case.name}" if args.out is None else args.out)
    sample = make_sample(case.params["sample"])
    out.mkdir(parents=True, exist_ok=True)
    sample.save(out / "sample.npz")
    plot(sample, out / "sample.png")
    (out / "sample.json").write_text(json.dumps(sample.stats, indent=2))
    print(f"{case.name}: {out / 'sample.npz'}")
    for k, v in sample.stats.items():
        print(f"  {k:22s} {v}")
    return 0


def _calibrate(args) -> int:
    from .calibration import calibrate
    from .rundir import check_out

    check_out(args.work, "--work")
    if args.out is not None:                # a material file: its folder must be usable, and it no folder
        if Path(args.out).is_dir() or not Path(args.out).name:
            raise ConfigError("--out", f"must name a material file (.toml), got {args.out!r}, a folder")
        check_out(Path(args.out).parent, "--out")
    if args.sensitivity:
        from .calibration import sensitivity

        print(sensitivity(args.targets, out=args.out, work=args.work, overrides=args.overrides, fidelity=args.fidelity)["text"])
        return 0
    result = calibrate(args.targets, out=args.out, work=args.work, overrides=args.overrides, fidelity=args.fidelity,
                       measure=args.measure)
    print(f"calibrated material -> {result['path']}  ({result['verdict']}, {len(result['runs'])} runs, "
          f"{result['wall_time']:.0f} s)")
    for k, v in result["achieved"].items():
        target = result["targets"].get(k)
        against = (f"target {target:.6g} +- {100 * result['tolerances'][k]:g} %, error {100 * result['errors'][k]:+.2f} %"
                   if target else "not a target")
        print(f"  {k:22s} {v:.6g} +- {result['scatter'][k]:.3g} (seeds)  ({against})")
    if result["verdict"] not in ("converged", "measured"):
        print(f"  NOT CONVERGED: {result['reason']}")
        return 3
    return 0


def _cases(args) -> int:
    from ._paths import data_dir
    import tomllib

    for path in sorted(data_dir("cases").glob("*.toml")):
        raw = tomllib.loads(path.read_text())
        print(f"{path.stem:28s} {raw.get('kind', '?'):8s} {raw.get('description', '')}")
    return 0


def _sweep(args) -> int:
    from . import sweeps
    from .cases import get, load_case
    from .config import check_option, number
    from .rundir import check_out

    wave1d = get("wave1d").SCHEMA
    f = check_option(args.frequency, wave1d, "input.frequency", "--frequency")
    ppv = check_option(args.ppv, wave1d, "input.ppv", "--ppv")
    fractions = args.fractions.split(",")
    for frac in fractions:      # a fraction >= 0 of the rigid-block threshold, inf: unbreakable
        check_option(frac, {"fraction": number(lo=0, inf_ok=True)}, "fraction", "--fractions")
    case = load_case(args.case, args.overrides)
    if case.kind != "wave1d" or case.params["joint"] is None:
        raise ConfigError("--case", f"an ejecting-block case (kind 'wave1d' with a [joint]), got {case.name} of kind {case.kind!r}")
    check_out(args.out)
    if args.sweep == "eject-grid":
        runs = sweeps.ejection_grid(args.case, args.frequency, args.ppv, fractions, args.out, args.engine, args.overrides)
        for frac, m in zip(fractions, runs):
            print(f"rockdyn: {args.engine} f={args.frequency} Hz PPV={args.ppv} m/s strength {frac} x threshold: "
                  f"ejected={m['ejected']} v={m['ejection_velocity']:.4g} m/s")
        return 0
    guess = sweeps.rigid_block_threshold(args.case, f, ppv, args.overrides)     # where to bracket, no more
    res = sweeps.ejection_threshold(args.case, f, ppv, args.out, engine=args.engine, start=guess, sets=args.overrides)
    print(f"rockdyn: {args.engine} threshold {res['threshold']:.6g} Pa after {len(res['runs'])} runs")
    return 0


def _fields(args) -> int:
    from . import cases
    from .config import field_reference

    for kind in cases.kinds():
        print(field_reference(kind, cases.get(kind).SCHEMA))
    return 0


def _metrics(args) -> int:
    from . import cases
    from .engines import metric_table
    from .metricdoc import reference

    declared = [k for k in cases.kinds() if hasattr(cases.get(k), "METRICS")]
    if args.kind is not None and args.kind not in declared:
        raise ConfigError("kind", f"one of {', '.join(repr(k) for k in declared)} (the kinds that declare their metrics), "
                                  f"got {args.kind!r}")
    for kind in [args.kind] if args.kind else declared:
        print(reference(kind, metric_table(kind)))
    return 0


def _paper(args) -> int:
    """Snakemake on workflows/Snakefile. A lock left by a killed run is lifted when no Snakemake runs
    there; after failed jobs (the others went on) the report is still written, marking them FAILED."""
    root = Path(args.directory or Path(__file__).resolve().parents[2]).resolve()
    snakefile = root / "workflows" / "Snakefile"
    if not snakefile.exists():
        print(f"rockdyn: error: `rockdyn paper` needs a source checkout ({snakefile} not found)", file=sys.stderr)
        return 2
    fidelities = sorted(p.stem for p in (root / "workflows" / "fidelity").glob("*.toml"))
    if args.fidelity not in fidelities:
        raise ConfigError("--fidelity", f"one of {', '.join(fidelities)} (workflows/fidelity/*.toml), got {args.fidelity!r}")
    base = [sys.executable, "-m", "snakemake", "-s", str(snakefile), "--directory", str(root)]
    if not args.dry_run and not _snakemake_running(snakefile):
        subprocess.call(base + ["--unlock"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    profile = args.profile or str(root / "workflows" / "profiles" / "local")
    cmd = base + args.targets + ["--cores", str(args.cores), "--workflow-profile", profile]
    cmd += (["--dry-run"] if args.dry_run else []) + ["--config", f"fidelity={args.fidelity}"]   # --config takes all that follows
    code = subprocess.call(cmd)
    if code and not args.dry_run and not args.targets:
        report = [sys.executable, "postprocess/report.py", "--runs", "runs", "--out", "results",
                  "--fidelity", args.fidelity, "--partial"]
        if subprocess.call(report, cwd=root) == 0:
            print(f"rockdyn: some jobs failed; {root / 'results' / 'report.html'} marks them", file=sys.stderr)
    return code


def _snakemake_running(snakefile: Path) -> bool:
    """True when a Snakemake process runs this Snakefile (its lock is then no stale lock)."""
    for proc in Path("/proc").glob("[0-9]*"):
        try:
            argv = [a.decode(errors="replace") for a in (proc / "cmdline").read_bytes().split(b"\0")]
            cwd = Path(os.readlink(proc / "cwd"))
        except OSError:
            continue
        if not any("snakemake" in a for a in argv[:3]) or "--unlock" in argv:
            continue
        if any(a.endswith("Snakefile") and (cwd / a).resolve() == snakefile for a in argv):
            return True
    return False


_COMMANDS = {"run": _run, "check": _run, "analyse": _analyse, "sweep": _sweep, "sample": _sample, "calibrate": _calibrate,
             "cases": _cases, "fields": _fields, "metrics": _metrics, "paper": _paper}

if __name__ == "__main__":
    sys.exit(main())
