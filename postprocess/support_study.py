"""The supported drift study (issue 23, beyond the paper): unsupported, rebar with mesh, yielding bolts with mesh,
rebar with shotcrete.

Usage: python postprocess/support_study.py --runs runs --out results [--engine lammps]
Reads runs/<engine>/drift-support/<system>-v<PPV>-s<seed>/ (the Snakefile's yade_drift_support or lammps_drift_support: drift.toml at 40 Hz,
PPV 2 and 3 m/s, seeds 1-3) and writes results/support_study.csv (one row per run), support_study.md (per system
and PPV the mean, standard deviation and count over seeds) and fig_support_study.png (bolt load-displacement, the
factor of safety on energy around the perimeter, ejected and retained mass); on LAMMPS the same names with _lammps
(support_study_lammps.md, ...). Missing runs are listed, not invented.
"""
import argparse
import json
import re
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from rockdyn import references  # noqa: E402
from rockdyn.tables import seeds_mean_sd  # noqa: E402

TAG = re.compile(r"^(?P<system>none|rebar|yielding|shotcrete)-v(?P<ppv>[0-9.]+)-s(?P<seed>[0-9]+)$")
SYSTEMS = {"none": "unsupported", "rebar": "rebar + mesh", "yielding": "yielding bolts + mesh",
           "shotcrete": "rebar + shotcrete"}
METRICS = [("ejected_mass", "t/m", "ejected past the support"), ("retained_mass", "t/m", "retained by the support"),
           ("ejected_kinetic_energy", "kJ/m", "kinetic energy ejected"),
           ("ejection_velocity_mean", "m/s", "ejection velocity, mass mean"),
           ("support_energy_absorbed", "kJ/m", "energy the support absorbed"), ("bolts_yielded", "", "bolts yielded"),
           ("bolts_ruptured", "", "bolts ruptured"), ("mesh_broken", "", "mesh broken (share of seeds)"),
           ("bolt_displacement_max", "mm", "largest bolt displacement"), ("fs_energy_min", "", "worst FS on energy"),
           ("fs_displacement_min", "", "worst FS on displacement"), ("shotcrete_cracked", "", "shotcrete segments cracked"),
           ("shotcrete_detached", "", "shotcrete detached (share)"), ("dynamic_broken_bonds", "", "dynamic broken bonds")]


def load(runs: Path, engine: str = "yade") -> pd.DataFrame:
    rows = []
    for path in sorted((runs / engine / "drift-support").glob("*/metrics.json")):
        match = TAG.match(path.parent.name)
        if not match:
            continue
        m = json.loads(path.read_text())
        row = {"tag": path.parent.name, "system": match["system"], "ppv": float(match["ppv"]), "seed": int(match["seed"])}
        row.update({k: m.get(k, 0.0 if match["system"] == "none" else None) for k, _, _ in METRICS})
        row["ejected_mass"] = m["ejected_mass"] / 1e3
        row["retained_mass"] = (m.get("retained_mass") or 0.0) / 1e3
        row["ejected_kinetic_energy"] = m["ejected_kinetic_energy"] / 1e3
        row["bolt_displacement_max"] = 1e3 * (m.get("bolt_displacement_max") or 0.0)
        row["mesh_broken"] = float(bool(m.get("mesh_broken")))
        row["verdict"] = m.get("verdict", "unsupported")
        row["bolts"] = m.get("bolts", 0)
        row["wall_time"] = m["wall_time"]
        rows.append(row)
    return pd.DataFrame(rows)


def _cell(values) -> str:
    v = pd.to_numeric(pd.Series(values), errors="coerce").dropna()
    return seeds_mean_sd(v)


def table(t: pd.DataFrame) -> list[str]:
    heads = ["system", "PPV (m/s)"] + [f"{label} ({unit})" if unit else label for _, unit, label in METRICS] + ["verdicts", "seeds"]
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for (ppv, system), g in t.groupby(["ppv", "system"], sort=True):
        verdicts = ", ".join(f"{v} {n}" for v, n in g.verdict.value_counts().items())
        cells = [SYSTEMS[system], f"{ppv:g}"] + [_cell(g[k]) if system != "none" or k in ("ejected_mass", "ejected_kinetic_energy", "ejection_velocity_mean", "dynamic_broken_bonds") else "-"
                                                for k, _, _ in METRICS] + [verdicts, str(len(g))]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def retained_share(t: pd.DataFrame) -> list[str]:
    """The ejected mass each system leaves, against the unsupported drift's at the same PPV and seed."""
    out = []
    base = t[t.system == "none"].set_index(["ppv", "seed"]).ejected_mass
    for (ppv, system), g in t[t.system != "none"].groupby(["ppv", "system"]):
        pairs = [(r.ejected_mass, base.get((ppv, r.seed))) for r in g.itertuples() if (ppv, r.seed) in base.index]
        if pairs:
            ratio = np.array([a / b if b > 0 else np.nan for a, b in pairs])
            out.append(f"- {SYSTEMS[system]}, PPV {ppv:g} m/s: {np.nanmean(ratio):.2f} of the unsupported drift's ejected "
                       f"mass (seed by seed: {', '.join(f'{x:.2f}' for x in ratio)})")
    return out


def _layer(runs: Path, t: pd.DataFrame) -> str:
    """The shotcrete system's words for the study's opening sentence, its layer as a run's params.json has it."""
    sel = t[t.system == "shotcrete"]
    if sel.empty:
        return ""
    c = json.loads((runs / "drift-support" / sel.tag.iloc[0] / "params.json").read_text())["case"]
    layer = c["support"]["shotcrete_properties"]
    return (f"; the rebar with plain shotcrete instead of mesh ({layer['thickness'] * 1e3:g} mm, "
            f"{layer['young'] / 1e9:g} GPa, {layer['tensile_strength'] / 1e6:g} MPa tensile, "
            f"{layer['adhesion'] / 1e6:g} MPa adhesion)")


def figure(runs: Path, t: pd.DataFrame, out: Path, engine: str = "yade") -> None:
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.6))
    shown = t[(t.system != "none") & (t.seed == t.seed.min())].sort_values(["system", "ppv"])
    for r, color in zip(shown.itertuples(), ["tab:blue", "tab:cyan", "tab:green", "tab:olive", "tab:red", "tab:orange"]):
        folder = runs / engine / "drift-support" / r.tag
        h = pd.read_csv(folder / "support_histories.csv")
        per = json.loads((folder / "metrics.json").read_text())["bolts_per_row"]
        for k in range(int(r.bolts)):
            ax[0].plot(1e3 * h[f"bolt{k}_u"], h[f"bolt{k}_force"] / per / 1e3, color=color, lw=0.7,
                       label=f"{SYSTEMS[r.system]}, PPV {r.ppv:g}" if k == 0 else None)
        st = pd.read_csv(folder / "stretches.csv")
        st["angle"] = np.degrees(np.arctan2(st.y - st.y.mean(), st.x - st.x.mean()))
        st = st.sort_values("angle")                       # unsupported stretches (NaN) break the line
        ax[1].plot(st.angle, st.fs_energy.clip(upper=20), "o-", color=color, ms=3, label=f"{SYSTEMS[r.system]}, PPV {r.ppv:g}")
    ax[0].set(xlabel="plate displacement from the toe (mm)", ylabel="bolt load (kN per bolt)", title="bolts, seed 1")
    ax[1].axhline(1.0, color="k", lw=0.8)
    ax[1].set(xlabel="angle about the opening's centre (deg, 90 = crown)", ylabel="FS on energy (clipped at 20)",
              title="perimeter, seed 1")
    for k, system in enumerate(SYSTEMS):
        g = t[t.system == system].groupby("ppv")
        mean, std = g.ejected_mass.mean(), g.ejected_mass.std(ddof=1)
        ax[2].errorbar(mean.index + 0.08 * (k - 1), mean, yerr=std, fmt="o", capsize=3, label=f"{SYSTEMS[system]}: ejected")
        if system != "none":
            ret = g.retained_mass.mean()
            ax[2].plot(ret.index + 0.08 * (k - 1), ret, "x", label=f"{SYSTEMS[system]}: retained")
    ax[2].set(xlabel="incident PPV (m/s)", ylabel="mass (t per m of drift)", title="ejected and retained, mean ± std")
    for a in ax:
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"fig_support_study{_suffix(engine)}.png", dpi=110)


ENGINES = {"yade": "YADE", "lammps": "LAMMPS"}


def _suffix(engine: str) -> str:
    return "" if engine == "yade" else "_" + engine


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=Path, default=Path("runs"))
    ap.add_argument("--out", type=Path, default=Path("results"))
    ap.add_argument("--tags", nargs="*", help="only these runs (the workflow's rule lists its own); default: all found")
    ap.add_argument("--engine", choices=tuple(ENGINES), default="yade")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    engine, suffix = args.engine, _suffix(args.engine)
    t = load(args.runs, engine)
    if args.tags is not None and not t.empty:
        t = t[t.tag.isin(args.tags)]
    if t.empty:
        raise SystemExit(f"support_study: no runs under {args.runs / engine / 'drift-support'}")
    t.to_csv(args.out / f"support_study{suffix}.csv", index=False)
    ref = references.support()
    mesh = ref["tecco_vs_welded_mesh"]
    lines = [f"## The supported drift{'' if engine == 'yade' else ' on ' + ENGINES[engine]} (beyond the paper)", "",
             "drift.toml (3.5 m horseshoe, 10 MPa in situ, P wave from below at 40 Hz) at PPV 2 and 3 m/s, three seeds "
             f"each (packing seed s, Voronoi seed s + 1), on {ENGINES[engine]}: unsupported; 20 mm fully grouted rebar with mesh; "
             f"yielding bolts with mesh (a Roofex: {ref['roofex']['sliding_force'] / 1e3:g} kN over "
             f"{ref['roofex']['sliding_length'] * 1e3:g} mm, references/support.toml){_layer(args.runs / engine, t)}. "
             "Bolts 1 m apart along the wall "
             "and along the drift, from the crown to 130 degrees either side; masses in t per m of drift, energies per "
             "m of drift, mean ± standard deviation over seeds.", ""]
    lines += table(t) + [""] + retained_share(t) + [""]
    caps, mesh_stored, net = {}, float("nan"), None
    for system in ("rebar", "yielding"):
        sel = t[t.system == system]
        if len(sel):
            spec = json.loads((args.runs / engine / "drift-support" / sel.tag.iloc[0] / "params.json").read_text())
            caps[system] = spec["model"]["extra"]["support"]["capacity"]
            mesh_stored = spec["model"]["extra"]["support"]["mesh_capacity"]
            net = spec["case"]["support"]["mesh_properties"]
    woven, wire = ref["double_twist_mesh"], ref["double_twist_wire"]
    if net is not None:
        lines += [f"The mesh: {net['strength'] / 1e3:g} kN/m at {net['elongation']:.0%} elongation, {net['mass']:g} kg/m2. Its "
                  f"strength is the specified minimum of a woven double-twist steel mesh ({woven['strength'] / 1e3:g} kN/m, "
                  "ASTM A975; a rockfall and soil mesh, not an underground one: no per-metre strength of welded or "
                  "chain-link mine mesh was found, references/support.toml says what was looked for); its elongation "
                  f"is assumed, above the wire's specified minimum ({wire['elongation']:.0%}, EN 10223-3) because a "
                  "woven panel's twists open before its wire parts; its mass is assumed."]
    lines += ["The study's other assumptions, stated: the grout (resin) k_b = 100 MN/m per m and s_b = 200 kN/m are not "
              "sourced values. "
              + "".join(f"The modelled {SYSTEMS[k].split(' +')[0]}: {c['force'] / 1e3:.0f} kN, {c['displacement'] * 1e3:.0f} mm, "
                        f"{c['energy'] / 1e3:.1f} kJ to rupture (rockdyn.support.bolt_capacity). " for k, c in caps.items())
              + f"Drop tests of 20 mm threadbar dissipated {ref['threadbar_20mm_drop']['energy_low'] / 1e3:g}-"
              f"{ref['threadbar_20mm_drop']['energy_high'] / 1e3:g} kJ (Player et al. 2009); a Roofex's "
              f"{ref['roofex']['sliding_force'] / 1e3:g} kN over {ref['roofex']['sliding_length'] * 1e3:g} mm is "
              f"{ref['roofex']['sliding_force'] * ref['roofex']['sliding_length'] / 1e3:g} kJ. "
              f"The modelled mesh stores {mesh_stored / 1e3:g} kJ/m2 "
              "to failure (strength x elongation / 2), between what the maker quotes for dynamic tests of welded mesh "
              f"({mesh['welded_energy'] / mesh['tecco_area'] / 1e3:.2g} kJ/m2) and of high-tensile chain-link "
              f"({mesh['tecco_energy'] / mesh['tecco_area'] / 1e3:.2g} kJ/m2; Mining Weekly 2013, trade press).", "",
              "What the plane-strain model cannot say: a row of bolts stands for bolts at the row spacing out of the "
              "plane, smeared (stiffness, strength and mass per metre of drift); the mesh is a line tied to the plates, "
              "so it cannot bag between bolts along the drift, load a bolt eccentrically or tear around a plate; rock "
              "cannot fall out between rows; the shotcrete is a chain without bending, so its flexural capacity "
              "between bolts, the main one of a 3D panel, is left out. The 3D bolt-mesh interaction, and so the mesh's "
              "share of the energy, is outside what this model answers.", ""]
    (args.out / f"support_study{suffix}.md").write_text("\n".join(lines) + "\n")
    figure(args.runs, t, args.out, engine)


if __name__ == "__main__":
    main()
