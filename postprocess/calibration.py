"""Calibration (issue 21): targets, achieved means, seed scatter, residuals, runs and wall time of material files.

Usage: python postprocess/calibration.py --out results --materials workflows/materials/calibrated.toml ... \
           [--drift workflows/materials/measured/*.toml workflows/materials/drift*.toml]
Writes results/calibration.md (one table per file: the paper's rock at default and paper fidelity, other rocks) and,
with --drift, a table of the drift's rock at each resolution the drift runs (measured with the material it names,
and recalibrated there).
"""
import argparse
import tomllib
from pathlib import Path

from rockdyn.tables import markdown

LABELS = {"modulus_2d": ("slope E'", 1e9, "GPa"), "poisson": ("Poisson's ratio", 1.0, ""),
          "tensile_strength": ("tensile strength", 1e6, "MPa"), "ucs": ("UCS", 1e6, "MPa")}


def _read(path: Path) -> dict:
    return tomllib.loads(Path(path).read_text())


def _value(v, scale):
    return f"{v / scale:.4g}"


def table(path: Path) -> str:
    """The markdown table of one material file: per macro property target, tolerance, mean +- seed std, residual."""
    d = _read(path)
    fit, sample = d.get("fit", {}), d.get("sample", {})
    rows = []
    for k, (label, scale, unit) in LABELS.items():
        if k not in d.get("achieved", {}):
            continue
        target = d.get("targets", {}).get(k)
        err = d.get("errors", {}).get(k)
        tol = d.get("tolerances", {}).get(k)
        rows.append([f"{label}" + (f" ({unit})" if unit else ""), _value(target, scale) if target else "not a target",
                     f"{100 * tol:g} %" if tol else "", f"{_value(d['achieved'][k], scale)} +- {_value(d['scatter'][k], scale)}",
                     f"{100 * err:+.2f} %" if err is not None else "",
                     ("yes" if abs(err) <= tol else "**no**") if err is not None and tol else ""])
    head = (f"### {path.stem}: discs r = {sample.get('mean_radius', float('nan')):g} m, blocks "
            f"{sample.get('edge_length', float('nan')):g} m, sample {sample.get('width', 0):g} x {sample.get('height', 0):g} m\n\n"
            f"{fit.get('method', '')}; verdict **{fit.get('verdict', '?')}**"
            + (f" ({fit['reason']})" if fit.get("reason") else "")
            + f"; Voronoi seeds {fit.get('seeds')}; {fit.get('runs')} YADE runs in {fit.get('iterates')} iterates, "
              f"{fit.get('wall_time')} s wall ({fit.get('yade_wall_time')} s in the runs); {fit.get('date')}. "
              f"Moved: {', '.join(fit.get('moved', [])) or 'nothing'}. File: `{path}`.\n\n")
    cols = ["property", "target", "tolerance", "achieved (mean +- seed std)", "residual", "within"]
    return head + markdown(cols, rows) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="results")
    ap.add_argument("--materials", nargs="+", default=["workflows/materials/calibrated.toml"])
    ap.add_argument("--drift", nargs="*", default=[])
    args = ap.parse_args()
    parts = ["## Calibration to the rock's macro properties\n\n"
             "Each iterate is the mean over the Voronoi seeds listed; the scatter is their standard deviation (ddof 1). "
             "See README \"Calibration\" for the knobs, the measured sensitivities and the method.\n\n"]
    parts += [table(Path(p)) for p in args.materials]
    if args.drift:
        parts.append("## The drift's rock at the drift's resolutions\n\n"
                     "Measured with the material the drift names (verdict 'measured') and recalibrated at that resolution "
                     "to the same targets.\n\n")
        parts += [table(Path(p)) for p in args.drift]
    Path(args.out).mkdir(parents=True, exist_ok=True)
    Path(args.out, "calibration.md").write_text("".join(parts))


if __name__ == "__main__":
    main()
