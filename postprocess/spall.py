"""Spall of the bar end (paper Sec. 5.5, Fig 21): ejected length against lambda/2, peak ejection
velocity against 2 PPV, ejection velocity against depth, fragment table.

Usage: python postprocess/spall.py --runs runs --out results --cases spall spall-t0.1MPa ...
Writes results/spall.csv, spall.md, spall_checks.csv, fragments.csv, fig21_spall.png. spall.md shows the
columns of spall.csv in two narrower tables (ejected length, ejection velocity) and leaves out the checker's
1D values and the ejected mass.
"""
import argparse
import json
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn.tables import Check, deviation, load_metrics, markdown, show, within, write_checks  # noqa: E402

PERCENT = ("vs lambda/2", "ejected vs lambda/2", "vs 2 PPV", "tail behind the pulse")      # ratios in spall.csv
LENGTH_COLUMNS = ["case", "Voronoi seed", "joint tensile strength (Pa)", "lambda/2 (m)", "ejection depth (m)", "vs lambda/2",
                  "ejected length (m)", "ejected vs lambda/2", "theory on these fragments (m)", "ejected fragments"]
VELOCITY_COLUMNS = ["case", "peak ejection velocity (m/s)", "2 PPV (m/s)", "vs 2 PPV", "profile amplitude A (m/s)",
                    "deep fragments rms (m/s)", "tail behind the pulse"]


def shown(rows, columns) -> str:
    """Some columns of the spall table in Markdown, the ratios in %."""
    return markdown([f"{c} (%)" if c in PERCENT else c for c in columns], [[r[c] for c in columns] for r in rows])


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    ap.add_argument("--cases", nargs="+", default=["spall"])
    args = ap.parse_args()
    out = Path(args.out)
    yade = lambda case: rundir.default("yade", case, args.runs)  # noqa: E731
    rows, checker, metrics, samples = [], {}, {}, {}
    for name in args.cases:
        m = metrics[name] = load_metrics(yade(name))
        c = checker[name] = _checker(rundir.default("checker", name, args.runs))
        half, v2 = m["half_wavelength"], 2 * m["ppv"]
        samples[name] = json.loads((yade(name) / "params.json").read_text())["case"]["sample"]
        seed = samples[name]["voronoi_seed"]
        rows.append({
            "case": name, "Voronoi seed": seed, "joint tensile strength (Pa)": m["micro"]["joint_tensile_strength"],
            "lambda/2 (m)": half,
            "ejection depth (m)": m["ejection_depth"], "vs lambda/2": deviation(m["ejection_depth"], half),
            "ejected length (m)": m["ejected_length"], "ejected vs lambda/2": deviation(m["ejected_length"], half),
            "theory on these fragments (m)": m["theory_ejected_length"], "checker 1D (m)": c.get("ejected_length", np.nan),
            "peak ejection velocity (m/s)": m["peak_ejection_velocity"], "2 PPV (m/s)": v2,
            "vs 2 PPV": deviation(m["peak_ejection_velocity"], v2), "checker 1D (m/s)": c.get("peak_ejection_velocity", np.nan),
            "profile amplitude A (m/s)": m["ejection_amplitude"], "ejected fragments": m["ejected_fragments"],
            "ejected mass (kg)": m["ejected_mass"], "deep fragments rms (m/s)": m["deep_velocity_rms"],
            "tail behind the pulse": m["tail_near"]})
    table = pd.DataFrame(rows)
    table.to_csv(out / "spall.csv", index=False)
    paper_case = rows[0]
    frags = pd.read_csv(yade(args.cases[0]) / "fragments.csv")
    first = frags.sort_values("depth").iloc[0]
    slab = first.velocity / first.theory_velocity - 1
    chord = np.pi * np.sqrt(3) / 4 * samples[args.cases[0]]["edge_length"]
    name, half = args.cases[0], paper_case["lambda/2 (m)"]
    depth, length = paper_case["ejection depth (m)"], paper_case["ejected length (m)"]
    checks = [Check("Spall", f"{name}: ejection depth vs lambda/2", depth, half, "m", within(0.10),      # issue 4
                    abs(paper_case["vs lambda/2"]) <= 0.10),
              Check("Spall", f"{name}: ejected length vs lambda/2", length, half, "m", within(chord, "m") + " (one cell)",
                    abs(length - half) <= chord),
              Check("Spall", f"{name}: free-end slab velocity vs theory on its particles", first.velocity,
                    first.theory_velocity, "m/s", within(0.05), abs(slab) <= 0.05)]
    write_checks(out / "spall_checks.csv", checks)
    mark = lambda check: "**pass**" if check.passed else "**FAIL**"  # noqa: E731
    verdict = (f"`{name}` against the paper (ejected width = lambda/2, peak = 2 PPV): ejection depth "
               f"{show(paper_case['vs lambda/2'], '%')} of lambda/2, tolerance 10 % (issue 4): {mark(checks[0])}; "
               f"ejected length within one cell ({show(chord, 'm')}) of lambda/2: {mark(checks[1])}; "
               f"free-end slab {show(first.velocity, 'm/s')} against the theory on its particles "
               f"{show(first.theory_velocity, 'm/s')} ({show(slab, '%')}, tolerance 5 %): {mark(checks[2])}.\n")
    free = table[table["joint tensile strength (Pa)"] == 0]          # joints of no tensile strength, every seed
    depth_vs, length_vs = free["vs lambda/2"], free["ejected vs lambda/2"]
    spread = (f"Joints of no tensile strength over Voronoi seeds {', '.join(str(x) for x in free['Voronoi seed'])}: "
              f"ejection depth vs lambda/2 {show(depth_vs.mean(), '%')} on average (sd {show(depth_vs.std(), '%').lstrip('+')}, "
              f"{show(depth_vs.min(), '%')} to {show(depth_vs.max(), '%')}); ejected length {show(length_vs.mean(), '%')} "
              f"(sd {show(length_vs.std(), '%').lstrip('+')}).\n") if len(free) > 1 else ""
    frags.to_csv(out / "fragments.csv", index=False)
    ejected = frags[frags.ejected].sort_values("depth")
    fragment_columns = ["fragment", "particles", "mass", "velocity", "theory_velocity", "kinetic_energy", "depth"]
    (out / "spall.md").write_text(
        "## Spall of the bar end (Sec. 5.5, Fig 21)\n\n"
        + "Ejected length against lambda/2:\n\n" + shown(rows, LENGTH_COLUMNS)
        + "\nEjection velocity against 2 PPV:\n\n" + shown(rows, VELOCITY_COLUMNS)
        + "\n" + verdict + "\n" + spread
        + "\nlambda = Cp / f with Cp of the bar's own network (rockdyn.samples.network, static; Table 6). Joints open per "
          "Voronoi face (bar.joint_criterion = \"face\"): all bonds of a face go when the net normal force across it exceeds "
          "its strength. Fragments: connected components over intact bonds. Ejection depth: where the ejection velocity "
          "reaches zero, from the theory's profile A (1 + cos(pi d / D)) averaged over each fragment's particles and "
          "fitted (mass-weighted) to the velocities of the fragments within one wavelength of the free end (theory: "
          "D = lambda/2, A = PPV). Ejected length: from the free end inwards, the fragments moving away from the bar faster "
          "than 5 % of the PPV, up to the first that does not; a threshold cannot measure lambda/2 itself (the continuous "
          "theory reaches 5 % of the PPV at 0.90 lambda/2, and fragments are whole cells, whose velocities near lambda/2 "
          "scatter by a few % of the PPV), so it is held to lambda/2 within one cell. Theory (joints of no "
          "tensile strength, 1D): every joint within lambda/2 opens when the peak reaches the free surface and a slab at "
          "depth d leaves with PPV (1 + cos 2 pi d / lambda); 'theory on these fragments' applies that velocity to the "
          "particles of each YADE fragment and the same ejection rule: lambda/2 as the whole cells can resolve it. "
          "Deep fragments rms: velocity scatter of the fragments deeper than one wavelength, which the theory leaves at "
          "rest. Tail behind the pulse: the most negative velocity within one period after the pulse at the near gauge, "
          "over its peak (tension behind a compression pulse: it opens joints of no tensile strength anywhere it passes). "
          "Checker 1D (in spall.csv, with the ejected mass): rockdyn.checker.spall, a chain with the "
          "calibrated static modulus and joints at the mean chord of hexagonal cells of the case's edge length "
          f"({checker[args.cases[0]].get('joint_spacing', float('nan')):.3g} m); its own lambda/2 is "
          f"{checker[args.cases[0]].get('half_wavelength', float('nan')):.3g} m.\n\n"
        + f"### Ejected fragments of `{args.cases[0]}` (depth from the free end)\n\n"
        + markdown(["fragment", "particles", "mass (kg)", "velocity (m/s)", "theory, sigma_t = 0 (m/s)", "kinetic energy (J)", "depth (m)"],
                   [list(r) for r in ejected[fragment_columns].itertuples(index=False)]))
    figure(yade(args.cases[0]), frags, checker[args.cases[0]], metrics[args.cases[0]], out / "fig21_spall.png")


def _checker(run_dir) -> dict:
    """The checker's 1D spall analogue of a case, if it ran (else empty: its columns show nan)."""
    path = run_dir / "metrics.json"
    return load_metrics(run_dir) if path.exists() else {}


def figure(run, frags, checker, m, path):
    final = pd.read_csv(run / "final.csv")
    bonds = pd.read_csv(run / "bonds.csv")
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(11, 6.5), gridspec_kw={"height_ratios": [1.3, 1]})
    length = final.x.max()
    near = final.x > length - 3.0
    speed = np.hypot(final.vx, final.vy)
    q = ax.quiver(final.x[near], final.y[near], final.vx[near], final.vy[near], speed[near], scale=150, width=0.0015)
    fig.colorbar(q, ax=ax, label="speed (m/s)")
    xy = final[["x", "y"]].to_numpy()
    sel = (bonds.state > 0) & (bonds.joint == 1)
    segs = np.stack([xy[bonds.i[sel].to_numpy(int)], xy[bonds.j[sel].to_numpy(int)]], axis=1)
    segs = segs[np.abs(segs[:, 0, 1] - segs[:, 1, 1]) < 0.25]          # not across the y period
    ax.add_collection(LineCollection(segs, colors="tab:red", linewidths=1.5, label="opened joints"))
    ax.set_xlim(length - 3.0, length + 0.2)
    ax.set_aspect("equal")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("Fig 21 equivalent: velocity vectors and opened joints near the free end")
    ax2.plot(frags.depth, frags.velocity, "o", mfc="none", color="0.6", label="all fragments")
    e = frags[frags.ejected]
    ax2.plot(e.depth, e.velocity, "o", label="ejected")
    ax2.plot(frags.depth, frags.theory_velocity, "k_", ms=12, label="1D theory, sigma_t = 0")
    if checker:
        slabs = pd.DataFrame(checker["slabs"])
        ax2.step(np.r_[slabs.depth_min, slabs.depth_max.iloc[-1]], np.r_[slabs.velocity, slabs.velocity.iloc[-1]],
                 where="post", color="tab:green", lw=1, label="checker 1D slabs")
    d = np.linspace(0.0, 3.0, 301)
    a, depth = m["ejection_amplitude"], m["ejection_depth"]
    ax2.plot(d, np.where(d < depth, a * (1 + np.cos(np.pi * d / depth)), 0.0), color="tab:orange", lw=1,
             label=f"fitted profile, zero at {depth:.2f} m")
    ax2.axvline(m["half_wavelength"], color="k", ls=":", lw=1, label=f"lambda/2 = {m['half_wavelength']:.2f} m")
    ax2.set_xlim(0, 3.0)
    ax2.legend(fontsize=8)
    ax2.set_xlabel("depth of the fragment's centre of mass below the free surface (m)")
    ax2.set_ylabel("ejection velocity (m/s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
