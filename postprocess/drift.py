"""The drift (beyond the paper) on YADE: drift.toml's run and the elastic checks; the study over PPV x f, stress ratio
and wave type at the workflow's fidelity.

Usage: python postprocess/drift.py base|grid --runs runs --out results
  base: reads runs/yade/drift (drift.toml: PPV 2 m/s, 40 Hz, sxx = syy, P), runs/yade/drift-pao-mow and drift-elastic,
        drift-elastic-2 (unbreakable bonds); writes results/drift.csv (its row), drift.md, drift_checks.csv, the
        base run's stretches in drift_stretches.csv and fig_drift_damage.png, fig_drift_ejection.png,
        fig_drift_kirsch.png.
  grid: reads runs/yade/drift and runs/yade/drift-<variant> (v<PPV>-f<Hz>, k<sxx/syy>, S); writes
        results/drift_grid.csv (one row per run), drift_grid.md (with Sec. 5.4's thesis) and fig_drift_grid.png.
"""
import argparse
import json
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import rundir  # noqa: E402
from rockdyn.analysis import drift as analysis  # noqa: E402
from rockdyn.checker import analytic, excavation  # noqa: E402
from rockdyn.tables import Check, load_metrics, markdown, within, write_checks  # noqa: E402

PPV, FREQ, RATIOS = ("1", "2", "3"), ("20", "40", "60"), ("0.5", "2")
KIRSCH_TOL, CHECKER_TOL, INSITU_TOL = 0.10, 0.03, 0.02     # the drift issue's tolerances (in-situ: the run's own 2 %)
COLUMNS = [("case", ""), ("wave", ""), ("PPV", "m/s"), ("f", "Hz"), ("sxx/syy", ""), ("static broken bonds", ""),
           ("static failure depth", "m"), ("dynamic broken bonds", ""),
           ("of them nearer the boundary than the opening", ""), ("failure depth after the wave", "m"),
           ("PPV free field", "m/s"), ("PPV wall max", "m/s"), ("ejected mass", "kg/m"), ("ejected fragments", ""),
           ("ejection velocity mean", "m/s"), ("ejection velocity max", "m/s"), ("ejected kinetic energy", "J/m"),
           ("energy demand max", "kJ/m2"), ("run wall time", "s")]


def variants():
    """(run name, label) of every study run; drift.toml itself is PPV 2 m/s, 40 Hz, sxx/syy 1, P."""
    grid = [("drift" if (v, f) == ("2", "40") else f"drift-v{v}-f{f}") for v in PPV for f in FREQ]
    return grid + [f"drift-k{k}" for k in RATIOS] + ["drift-S"]


def row(name, m, case) -> dict:
    p = case
    ratio = p["insitu"]["sxx"] / p["insitu"]["syy"] if p["insitu"]["syy"] else float("nan")
    values = [name, p["input"]["wave"], p["input"]["ppv"], p["input"]["frequency"], ratio, m["static_broken_bonds"],
              m["static_failure_depth"], m["dynamic_broken_bonds"],
              m["dynamic_broken_far_field"], m["dynamic_failure_depth"], m["ppv_free_field"],
              m["ppv_wall_max"], m["ejected_mass"], m["ejected_fragments"], m["ejection_velocity_mean"],
              m["ejection_velocity_max"], m["ejected_kinetic_energy"], m["energy_demand_max"], m["wall_time"]]
    return {f"{c} ({u})" if u else c: v for (c, u), v in zip(COLUMNS, values)}


def elastic_checks(runs, out):
    """Kirsch and the checker on the elastic runs: rows for the table, checks, and the profiles figure."""
    checks, lines = [], []
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, name in zip(axes, ("drift-elastic", "drift-elastic-2")):
        d = rundir.default("yade", name, runs)
        m = load_metrics(d)
        params = json.loads((d / "params.json").read_text())
        p, model = params["case"], params["model"]
        a, cell = p["opening"]["radius"], p["sample"]["edge_length"]
        sxx, syy = p["insitu"]["sxx"], p["insitu"]["syy"]
        radius = np.asarray(model["particles"]["radius"])
        center = params["center"]
        st = analysis.stresses(pd.read_csv(d / "static.csv"), radius, model["thickness"], m["sample"]["porosity"], center)
        b = float(np.sqrt(p["sample"]["width"] * p["sample"]["height"] / np.pi))     # the disc of the square's area
        ref = lambda r, th: analytic.kirsch_disc(sxx, syy, a, b, r, th)[:2]  # noqa: E731
        far = analysis.ring_profiles(st, a + 2 * cell, 3 * a, cell, reference=ref)
        err = max((far.stt / far.stt_ref - 1).abs().max(), (far.srr / far.srr_ref - 1).abs().max())
        sol = excavation.drift_equilibrium(model)
        pos = np.asarray(model["particles"]["positions"])
        mine = analysis.static_state(pos, sol["keep"], sol["moment"])
        st_c = analysis.stresses(mine, radius, model["thickness"], m["sample"]["porosity"], center)
        ring_y = analysis.ring_profiles(st, a, 4 * a, cell, reference=ref)
        ring_c = analysis.ring_profiles(st_c, a, 4 * a, cell)
        diff = float((ring_y.stt / ring_c.stt - 1).abs().max())
        label = f"sxx/syy = {sxx / syy:g}"
        checks += [Check("Drift", f"in-situ mean stress, {label}", m["insitu_stress_error"], 0.0, "", within(INSITU_TOL),
                         m["insitu_stress_error"] <= INSITU_TOL),
                   Check("Drift", f"rings vs Kirsch in the disc of the square's area (a + 2 cells <= r <= 3 a), {label}", err, 0.0, "", within(KIRSCH_TOL), err <= KIRSCH_TOL),
                   Check("Drift", f"hoop stress YADE vs checker, {label}", diff, 0.0, "", within(CHECKER_TOL), diff <= CHECKER_TOL)]
        wall = analysis.springline_hoop(st, a, 1.1 * a, 2 * a, 0.1 * a)
        effect = boundary_effect(sxx / syy)
        checks.append(Check("Drift", f"boundary effect on the ring hoop stresses (10 m vs 15 m square), {label}", effect, 0.0,
                            "", within(KIRSCH_TOL), effect <= KIRSCH_TOL))
        lines.append([label, m["insitu_stress_error"], err, diff, effect, wall, float(ref(np.array([a]), np.array([0.0]))[1][0])])
        for axis, marker in (("x", "o"), ("y", "s")):
            y, c = ring_y[ring_y.axis == axis], ring_c[ring_c.axis == axis]
            ax.plot(y.r / a, y.stt / 1e6, marker, mfc="none", label=f"YADE hoop, {axis} axis")
            ax.plot(c.r / a, c.stt / 1e6, "+", ms=9, label=f"checker hoop, {axis} axis")
            ax.plot(y.r / a, y.stt_ref / 1e6, "-", lw=1, label=f"Kirsch (disc of the square's area) hoop, {axis} axis")
            ax.plot(y.r / a, y.srr / 1e6, marker, ms=4, label=f"YADE radial, {axis} axis")
            ax.plot(y.r / a, y.srr_ref / 1e6, "--", lw=1)
        ax.axvline(1 + 2 * cell / a, color="grey", lw=0.5)
        ax.set(xlabel="r / a", ylabel="stress (MPa, compression +)", title=f"circular opening, {label}")
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "fig_drift_kirsch.png", dpi=130)
    plt.close(fig)
    return checks, lines


def pao_mow_check(runs):
    """drift-pao-mow (four sine cycles at ka = 0.71, unbreakable bonds): the springline's harmonic hoop-stress amplitude
    against Pao & Mow's solution averaged over the same rock with the same weights, and Kirsch's beside it."""
    from rockdyn.model import Model

    d = rundir.default("yade", "drift-pao-mow", runs)
    m = load_metrics(d)
    params = json.loads((d / "params.json").read_text())
    model, net, p = Model.from_json(params["model"]), m["network"], params["case"]
    a, f, ppv = p["opening"]["radius"], p["input"]["frequency"], p["input"]["ppv"]
    center = np.asarray(params["center"])
    ka = 2 * np.pi * f * a / net["cp"]
    amplitude = analysis.springline_amplitude(pd.read_csv(d / "histories.csv"), params, model, f, center[1] / net["cp"] + 1 / f)
    names, vol = analysis.springline_ring(model, center, a)
    dyn, static = 0.0, 0.0
    for g, v in zip(names, vol):
        ids = model.groups[g]
        rel = model.particles.positions[ids] - center
        r, th = np.hypot(rel[:, 0], rel[:, 1]), np.arctan2(rel[:, 1], rel[:, 0])
        w = model.particles.radius[ids] ** 2            # bulk volume per particle, up to a constant
        dyn = dyn + np.sum(w * analytic.cavity_p_wave(ka, net["poisson"], r / a, th - np.pi / 2)[1]) / w.sum() * v
        static += np.sum(w * analytic.kirsch(net["lateral"], 1.0, a, r, th)[1]) / w.sum() * v
    sigma0 = net["density"] * net["cp"] * ppv
    ref, kirsch = abs(dyn) / vol.sum() * sigma0, static / vol.sum() * sigma0
    check = Check("Drift", f"dynamic springline hoop amplitude vs Pao & Mow (ka = {ka:.2f}, 4 sine cycles)", amplitude, ref,
                  "Pa", within(KIRSCH_TOL), abs(amplitude / ref - 1) <= KIRSCH_TOL)
    return check, [ka, amplitude, ref, kirsch, m["springline_hoop_dynamic_peak"]]


def boundary_effect(ratio: float, large: float = 15.0, small: float = 10.0) -> float:
    """How much the domain's boundary changes the stresses at the opening: drift-elastic's circle in a `large` (m)
    square, and the same particles and bonds cut to the central `small` square (its own boundary bands loaded),
    both solved by the checker (rockdyn.checker.excavation); the largest relative difference of the ring hoop
    stresses (one cell deep, 30 degrees of each axis) from a to 3 a."""
    from types import SimpleNamespace

    from rockdyn import load_case
    from rockdyn.cases import drift

    spec = drift.spec(load_case("drift-elastic", [f"sample.width={large}", f"sample.height={large}",
                                                  f"insitu.sxx={ratio * 10e6!r}"]))
    model, p = spec["model"], spec["case"]
    pos, radius = model.particles.positions, model.particles.radius
    a, cell = p["opening"]["radius"], p["sample"]["edge_length"]
    stress = np.array([p["insitu"]["sxx"], p["insitu"]["syy"]])
    rings = []
    for size in (large, small):
        low = (large - size) / 2
        box = np.all((pos > low) & (pos < low + size), axis=1)
        ids = np.nonzero(box)[0]
        new = -np.ones(len(pos), int)
        new[ids] = np.arange(len(ids))
        inside = box[model.bonds.pairs[:, 0]] & box[model.bonds.pairs[:, 1]]
        part = SimpleNamespace(positions=pos[ids] - low, r=radius[ids], width=size, height=size,
                               bonds=new[model.bonds.pairs[inside]])
        members, normal, length = drift.boundary_shares(part, 2.5 * p["sample"]["mean_radius"])
        forces = np.zeros((len(ids), 2))
        np.add.at(forces, members, -length[:, None] * model.thickness * normal * stress)
        keep = ~np.isin(ids, model.groups["opening"])
        sol = excavation.solve(part.positions, part.r, part.bonds, model.bonds.law["kn"][inside],
                               model.bonds.law["ks"][inside], forces, keep)
        st = analysis.static_state(part.positions, keep, sol["moment"])
        moments = analysis.stresses(st, part.r, model.thickness, spec["sample_stats"]["porosity"], (size / 2, size / 2))
        rings.append(analysis.ring_profiles(moments, a, 3 * a, cell))
    return float((rings[1].stt / rings[0].stt - 1).abs().max())


def damage_figure(run_dir, out):
    params = json.loads((run_dir / "params.json").read_text())
    static = pd.read_csv(run_dir / "static.csv")
    bonds = pd.read_csv(run_dir / "bonds.csv")
    xy = static[["x_excavated", "y_excavated"]].to_numpy()
    pairs = bonds[["i", "j"]].to_numpy(int)
    mid = 0.5 * (xy[pairs[:, 0]] + xy[pairs[:, 1]])
    line = np.asarray(params["outline"])
    c = np.asarray(params["center"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.4))
    styles = {(1, 1): ("tension, joint", "tab:blue"), (1, 0): ("tension, intact", "tab:cyan"),
              (2, 1): ("shear, joint", "tab:red"), (2, 0): ("shear, intact", "tab:orange")}
    for ax, (title, stages) in zip(axes, (("static: in-situ and excavation", (0, 1)), ("after the wave (all)", (0, 1, 2)))):
        ax.fill(*(np.vstack([line, line[:1]]) - c).T, color="0.92")
        for (mode, jt), (label, color) in styles.items():
            sel = (bonds.state == mode) & (bonds.joint == jt) & bonds.stage.isin(stages)
            ax.plot(mid[sel, 0] - c[0], mid[sel, 1] - c[1], ".", ms=2, color=color, label=f"{label} ({sel.sum()})")
        ax.set(aspect="equal", xlim=(-6, 6), ylim=(-6, 6), xlabel="x (m)", ylabel="y (m)", title=title)
        ax.legend(fontsize=7, loc="upper right", markerscale=4)
    fig.suptitle("Broken bonds around the drift (drift.toml)")
    fig.tight_layout()
    fig.savefig(out / "fig_drift_damage.png", dpi=130)
    plt.close(fig)


def ejection_figure(run_dir, m, out):
    ej = pd.read_csv(run_dir / "ejection.csv")
    st = pd.read_csv(run_dir / "stretches.csv")
    st.to_csv(out / "drift_stretches.csv", index=False)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    if len(ej):
        axes[0].hist(ej.speed, bins=20, weights=ej.mass, color="tab:orange")
    axes[0].axvline(2 * m["_ppv"], color="k", ls="--", label="2 PPV (1D rigid block, free face)")
    axes[0].set(xlabel="ejection velocity (m/s)", ylabel="ejected mass (kg/m)", title="ejection velocity distribution")
    axes[0].legend(fontsize=8)
    axes[1].bar(0.5 * (st.s_start + st.s_end), st.energy_demand, width=0.9 * (st.s_end - st.s_start))
    axes[1].set(xlabel="arc length along the perimeter from the right springline, anticlockwise (m)",
                ylabel="energy demand (kJ/m2)", title="support energy demand around the perimeter")
    fig.tight_layout()
    fig.savefig(out / "fig_drift_ejection.png", dpi=130)
    plt.close(fig)


def grid_figure(table, out):
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    grid = table[table["case"].str.match(r"^drift(-v.*)?$")]
    for f in FREQ:
        sel = grid[grid["f (Hz)"] == float(f)].sort_values("PPV (m/s)")
        for ax, col in zip(axes, ("ejected mass (kg/m)", "energy demand max (kJ/m2)", "dynamic broken bonds")):
            ax.plot(sel["PPV (m/s)"], sel[col], "o-", label=f"{f} Hz")
            ax.set(xlabel="PPV (m/s)", ylabel=col)
    axes[0].legend()
    fig.suptitle("Drift under a P wave from below: damage and ejection against PPV and frequency")
    fig.tight_layout()
    fig.savefig(out / "fig_drift_grid.png", dpi=130)
    plt.close(fig)


def frequency_thesis(table) -> str:
    """Sec. 5.4's thesis on the grid: at the same PPV, does a higher frequency do more damage at the wall?"""
    lines = []
    grid = table[table["case"].str.match(r"^drift(-v.*)?$")]
    for v in PPV:
        sel = grid[grid["PPV (m/s)"] == float(v)].sort_values("f (Hz)")
        mass = sel["ejected mass (kg/m)"].to_numpy()
        broken = sel["dynamic broken bonds"].to_numpy()
        trend = lambda a: "rises" if np.all(np.diff(a) > 0) else "falls" if np.all(np.diff(a) < 0) else "is not monotonic"  # noqa: E731
        lines.append(f"- PPV {v} m/s, 20 -> 40 -> 60 Hz: ejected mass {' -> '.join(f'{x:.0f}' for x in mass)} kg/m "
                     f"({trend(mass)}), bonds broken by the wave {' -> '.join(str(int(x)) for x in broken)} ({trend(broken)}).")
    return "\n".join(lines)


def frequency_falls(table) -> bool:
    """Whether, at every PPV of the grid where the wave breaks bonds, damage falls as f rises."""
    grid = table[table["case"].str.match(r"^drift(-v.*)?$")]
    out = []
    for v in PPV:
        broken = grid[grid["PPV (m/s)"] == float(v)].sort_values("f (Hz)")["dynamic broken bonds"].to_numpy()
        if broken.max() > 100:
            out.append(bool(np.all(np.diff(broken) < 0)))
    return bool(out) and all(out)


FALLS_NOTE = ("Here the thesis is reversed: at the same PPV the lower frequency does more damage. The 1D ejection "
              "threshold of Sec. 5.4 is set by the acceleration 2 pi f PPV that a joint must resist in tension at a free "
              "face, which rises with f. Around the drift the rock fails in compression and shear at the springlines "
              "and the joints open behind them; what grows that failure is how long the incident stress rho Cp PPV lasts, "
              "its impulse per unit area rho Cp PPV / (2 f) (Eq. 10's pulse), which falls with f. Part of the trend is the "
              "observation window, 1.5 times the crossing plus the pulse, longer at low f: failure that is still growing "
              "at the end is counted later in a 20 Hz run than in a 60 Hz one.")


def load_rows(runs, names):
    rows, metrics = [], {}
    for name in names:
        d = rundir.default("yade", name, runs)
        m = metrics[name] = load_metrics(d)
        case = json.loads((d / "params.json").read_text())["case"]
        rows.append(row(name, m, case))
    return pd.DataFrame(rows), metrics


def grid(runs, out):
    table, _ = load_rows(runs, variants())
    table.to_csv(out / "drift_grid.csv", index=False)
    grid_figure(table, out)
    md = ["### The drift study on YADE at the workflow's fidelity", "",
          "`snakemake -s workflows/Snakefile --cores 2 drift_grid` (not part of `make paper`): the PPV x f grid, the "
          "stress ratios and an S wave, one seed each, at the fidelity's rock mass (default: 0.65 m blocks, not Table 1's "
          "0.25 m; the study at the paper's rock mass with its seed scatter is `drift_study`, section \"The drift at the "
          "paper's rock mass\").", "",
          markdown([c for c in table.columns], table.to_numpy().tolist()), "",
          "**Sec. 5.4's thesis on this grid** (do higher frequencies at the same PPV do more damage at the wall?), one "
          "seed per cell:", "", frequency_thesis(table), "",
          "Eq. 6 (v = C eps, so sigma = rho C PPV) makes the incident stress depend on PPV only; the frequency enters through the "
          "wavelength against the opening (ka = 2 pi f a / Cp = 0.07-0.22 here, nearly quasi-static) and through the "
          "pulse's length. " + (FALLS_NOTE if frequency_falls(table) else "The grid gives no single trend with f."), "",
          "![grid](fig_drift_grid.png)"]
    (out / "drift_grid.md").write_text("\n".join(md) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("base", "grid"))
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(exist_ok=True)
    if args.what == "grid":
        return grid(args.runs, out)
    table, metrics = load_rows(args.runs, ["drift"])
    table.to_csv(out / "drift.csv", index=False)
    base = rundir.default("yade", "drift", args.runs)
    metrics["drift"]["_ppv"] = json.loads((base / "params.json").read_text())["case"]["input"]["ppv"]
    damage_figure(base, out)
    ejection_figure(base, metrics["drift"], out)
    checks, elastic = elastic_checks(args.runs, out)
    pao_check, pao = pao_mow_check(args.runs)
    checks.append(pao_check)
    write_checks(out / "drift_checks.csv", checks)
    b = metrics["drift"]
    md = ["## Drift (beyond the paper)", "",
          "The application the paper was written for (its Sec. 2 and 7): a 3.5 m x 3.5 m horseshoe drift in the "
          "Voronoi-clustered rock, brought to its in-situ stress, excavated with gradual relaxation of the removed "
          "particles' forces, then struck by a plane wave from a remote source below, entering across a viscous "
          "(Lysmer) boundary (Eq. 7) whose side boundaries carry the wave's free field. Default fidelity uses a coarser "
          "rock mass (0.65 m blocks of 0.16 m discs, stated in workflows/cases/drift.toml); paper fidelity Table 1's "
          "0.25 m blocks. Damage is the broken bonds by kind (joint, intact) and mode; ejected rock is fragments "
          f"(connected over intact bonds) detached from the boundary and moving into the opening ({b['ejection_rule']}); "
          "energy demand is their kinetic energy over the wall area of the stretch they came from.", "",
          "### Elastic checks (unbreakable bonds, circular opening a = 1 m in 10 m x 10 m)", "",
          markdown(["far field", "in-situ stress error", "rings vs Kirsch in the disc, max (a + 2 cells <= r <= 3 a)", "YADE vs checker hoop, max",
                    "boundary effect, max (checker: the same particles in 10 m vs 15 m)",
                    "springline hoop extrapolated to the wall (Pa)", "Kirsch in the disc, springline wall (Pa)"], elastic), "",
          "The reference is Kirsch's problem in the disc of the square's area (R = 5.64 m; Lame's thick cylinder for the "
          "mean stress and Michell's cos 2 theta solution for the deviator, references/analytic.md): the square's "
          "traction boundary raises the stresses near the opening by about a^2 / (R^2 - a^2) = 3 %, which infinite "
          "Kirsch leaves out (against it the largest ring error was 7.2 % at sxx = syy, and 26.6 % for a = 1.5 m at "
          "sxx = syy / 2, where the disc gives 9.0 %: tests/test_drift.py). What the disc leaves, the square's corners, "
          "shows in the outermost rings of a large opening. Measured "
          "(column 'boundary effect'): the checker's solve of a 15 m square against the same particles and bonds cut to "
          "its central 10 m, each loaded on its own boundary, compared ring by ring out to 3 a. "
          "The springline value at the wall is extrapolated (analysis.drift.springline_hoop) from whole rings 0.1 a "
          "deep from 1.1 a to 2 a: each ring's mean and cos 2 theta amplitude are fitted over its particles' angles, "
          "then carried to r = a by Kirsch's radial forms (c0 + c1 (a/r)^2 and d0 + d1 (a/r)^4). At sxx = syy it "
          "is within 10 % of the disc's value; at sxx = 2 syy it is not resolved, and refining does not resolve it: "
          "the wall value there, 3 syy - sxx in infinite Kirsch, is a small difference of two 20 MPa terms, so that "
          "an error of 10 % in either mode is half the answer. Measured (drift-elastic at sxx = 2 syy, against the "
          "disc's 8.32 MPa): discs of 0.05, 0.035 and 0.025 m in 0.4 m cells gave 4.27, 5.55 and 6.39 MPa on the "
          "case's sample and 4.73, 3.97 and 4.62 on another (seeds 7 and 8): no trend in the disc size; halving the "
          "cells to 0.2 m at 0.025 m discs gave 6.60 and 5.20. The samples differ by more than the refinements move "
          "them: at 2.5 cells (0.4 m) or 5 cells (0.2 m) per radius, where the joints cross the first ring decides "
          "the near-wall moduli. The first ring's mean is also about 80 % of Kirsch's (the wall layer, with its "
          "missing neighbours, is soft), and its cos 2 theta amplitude 1.4-1.7 times Kirsch's. What the rings from "
          "a + 2 cells outwards carry is Kirsch's to the tolerance of the checks above; the wall value itself is a "
          "property of each sample, not of the continuum.", "",
          "![Kirsch](fig_drift_kirsch.png)", "", "### Dynamic stress concentration (workflows/cases/drift-pao-mow.toml)", "",
          markdown(["ka", "springline hoop amplitude (Pa)", "Pao & Mow (Pa)", "Kirsch, quasi-static (Pa)",
                    "first-cycle peak (Pa)"], [pao]), "",
          "The wave is four sine cycles, so that the rock near the opening reaches the steady state Pao & Mow's "
          "harmonic solution describes (their wave-function expansion, references/analytic.md); the amplitude is "
          "sqrt(2) times the RMS of the springline's weighted-mean hoop stress over two periods from one period after the "
          "wave reaches the centre, and the references are averaged over the same particles with the same weights. At "
          "this ka the concentration is well below Kirsch's: the quasi-static check of tests/test_drift.py (ka = 0.09) "
          "does not carry over to a drift struck by a short wave. The first cycle overshoots the steady amplitude "
          "(the last column), which is why the amplitude, not the peak, is compared.", "",
          "### drift.toml's run at the workflow's fidelity", "",
          markdown([c for c in table.columns], table.to_numpy().tolist()), "",
          "![damage](fig_drift_damage.png)", "", "![ejection](fig_drift_ejection.png)", "",
          "**Against the 1D rigid-block law.** A block at a free face in 1D leaves at most at 2 PPV (the free surface "
          f"doubles the particle velocity). Here, at PPV {metrics['drift']['_ppv']:g} m/s, the mass-weighted mean ejection "
          f"velocity is {b['ejection_velocity_mean']:.2f} m/s and the fastest fragment {b['ejection_velocity_max']:.2f} m/s: "
          "the 2D opening departs from the 1D law where the wall's static hoop stress (stored strain energy) is released "
          "as the wave breaks the rock (faster than 2 PPV), and where the wave meets the wall obliquely (slower)."]
    (out / "drift.md").write_text("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
