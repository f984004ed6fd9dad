"""How the rigid-block closed form departs from the model as the block grows against the wavelength
(paper Sec. 5.4; the closed form assumes a block much shorter than the wavelength).

Usage: python postprocess/eject_length.py --runs runs --out results
Reads runs/{checker,yade}/eject-length/L<length>-<joint>/threshold.json (bisected thresholds at one f and PPV;
joint "voronoi": Table 3's joint, "stiff": kn = 1e16 Pa/m, no joint compliance);
writes results/eject_length.csv, eject_length.md, eject_length_checks.csv, fig_eject_length.png.
"""
import argparse
import json
import math
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn.tables import Check, markdown, show, within, write_checks  # noqa: E402

SHORT = 0.05          # a block "much shorter than the wavelength": L / lambda below this
TOLERANCE = 0.05      # issue 4: the model within 5 % of the closed form for such blocks


def wave_limit(t) -> float:
    """Threshold (Pa) of a block of any length in a 1D elastic bar: the largest net tension the joint sees,
    sigma0 sin(min(2 pi L / lambda, pi / 2)) with sigma0 = rho C PPV (references/analytic.md)."""
    return t["incident_stress"] * math.sin(min(2 * math.pi * t["block_length"] / t["wavelength"], math.pi / 2))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    runs, out = Path(args.runs), Path(args.out)
    rows = []
    for engine in ("checker", "yade"):
        for path in sorted(rundir.default(engine, "eject-length", runs).glob("L*-*/threshold.json")):
            t = json.loads(path.read_text())
            rows.append({"engine": engine, "joint": path.parent.name.rsplit("-", 1)[1], "block_length": t["block_length"], "wavelength": t["wavelength"],
                         "ratio": t["block_length"] / t["wavelength"], "threshold": t["threshold"],
                         "rigid_block": t["rigid_block_threshold"],
                         "deviation": t["threshold"] / t["rigid_block_threshold"] - 1,
                         "wave_limit": wave_limit(t),
                         "deviation_wave": t["threshold"] / wave_limit(t) - 1,
                         "frequency": t["frequency"], "ppv": t["ppv"]})
    table = pd.DataFrame(rows).sort_values(["joint", "engine", "ratio"], ascending=[False, True, True])
    table.to_csv(out / "eject_length.csv", index=False)
    short = table[(table.ratio < SHORT) & (table.joint == "voronoi")]
    stiff = table[table.joint == "stiff"]
    checks = [Check("Ejection vs block length",
                    f"{r.engine}, block {r.block_length:g} m (L/lambda {r.ratio:.3f}): threshold vs rigid block",
                    r.threshold, r.rigid_block, "Pa", within(TOLERANCE), abs(r.deviation) <= TOLERANCE) for r in short.itertuples()]
    checks = checks or [Check("Ejection vs block length", f"a block shorter than {SHORT:g} lambda (none ran)", float("nan"),
                              float("nan"), "Pa", within(TOLERANCE), False)]
    write_checks(out / "eject_length_checks.csv", checks)
    ok = all(c.passed for c in checks)
    f, ppv = table.frequency.iloc[0], table.ppv.iloc[0]
    (out / "eject_length.md").write_text(
        f"## Ejection threshold against block length / wavelength (f = {f:g} Hz, PPV = {ppv:g} m/s)\n\n"
        + markdown(["engine", "joint", "block length (m)", "L / lambda", "threshold, model (Pa)", "rigid block 2 pi f PPV m/A (Pa)",
                    "vs rigid block (%)", "1D wave limit (Pa)", "vs wave limit (%)"],
                   [[r.engine, r.joint, r.block_length, r.ratio, r.threshold, r.rigid_block, r.deviation, r.wave_limit,
                     r.deviation_wave] for r in table.itertuples()])
        + f"\nBlocks shorter than {SHORT:g} lambda within {100 * TOLERANCE:g} % of the rigid-block closed form: "
          f"**{'pass' if ok else 'FAIL'}**. The rigid-block estimate grows without bound with the block; the joint of a "
          "long block never sees more than the incident stress sigma0 = rho C PPV: the largest net tension at depth L "
          "behind a free surface is sigma0 sin(2 pi L / lambda) for L <= lambda/4 and sigma0 beyond (derivation in "
          "references/analytic.md; its small-L limit is the rigid block). With Table 3's joint the model lies a few per "
          "cent above that limit where the block is short: the block rings on the compliant joint spring. With a stiff "
          f"joint (kn = 1e16 Pa/m) the deviation from the wave limit is at most {show(stiff.deviation_wave.abs().max(), '%')}.\n")
    fig, ax = plt.subplots(figsize=(6, 4))
    for engine, mark in (("checker", "o-"), ("yade", "s")):
        sel = table[(table.engine == engine) & (table.joint == "voronoi")]
        ax.plot(sel.ratio, 100 * sel.deviation, mark, label=f"{engine} vs rigid block", mfc="none" if engine == "yade" else None)
    ref = table[(table.engine == "checker") & (table.joint == "voronoi")]
    ax.plot(ref.ratio, 100 * (ref.wave_limit / ref.rigid_block - 1), "k--", label="1D wave limit vs rigid block")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("block length / wavelength")
    ax.set_ylabel("threshold: model / rigid block - 1 (%)")
    ax.set_title(f"Rigid-block closed form vs model, {f:g} Hz, PPV {ppv:g} m/s")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig_eject_length.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
