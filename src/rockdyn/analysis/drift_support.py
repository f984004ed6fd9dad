"""A supported drift's answers (issue 23): per bolt, per stretch of wall and in total, demand against capacity.

Reads support_bonds.csv (per support bond: kind 0 bar, 1 grout, 2 mesh, 3 shotcrete, 4 its adhesion; state 1
parted; peak tension, N; plastic elongation, m; energy it took, J: elastic held plus plastic work, and that energy at the start of the dynamic
stage), support_nodes.csv (final positions) and support_histories.csv (each bolt's largest bar tension and the plate's travel from the toe); writes
bolts.csv (one row per bolt, as a designer counts them: forces and energies per bolt, divided back by the model's
bolts per row, `per`) and adds the support's columns to stretches.csv.

- energy absorbed by the support: the energy its bonds and grout hold elastically plus what their plastic flow and
  slip dissipated (a brittle mesh segment that parted gave its elastic energy back); per stretch, each bolt's
  spread over its tributary wall (spacing / 2 either side of its plate: `tributary`) and the mesh segments whose middle lies on it, per m2 of wall (the stretch's length x
  the model's thickness); `bolts` of a stretch is the bolts' tributary share it holds;
- demand on a stretch: what the wave asked of it, the support energy absorbed during the dynamic stage plus the
  kinetic energy of the rock ejected past the support from it (the unsupported drift's energy demand, when none);
- capacity of a stretch: its bolts' energy to rupture (rockdyn.support.bolt_capacity, spread likewise) plus its
  mesh's (mesh_capacity, over the meshed length), per m2, less what the static stage already took: fs_energy =
  capacity remaining / demand; fs_displacement = a bolt's displacement capacity / the largest displacement of the
  bolts that share the stretch;
- verdict of a stretch: unsupported (no bolt, no mesh), fails (a bolt ruptured, the mesh broke, or an FS below 1),
  marginal (an FS below support.design_factor), holds;
- shotcrete: its segments cracked and the share of its adhesion to the rock broken, per stretch (by the middle of a
  segment, the layer's node of an adhesion bond) and in total, beside the verdict and not in it: plain shotcrete is
  brittle, its energy to cracking (ft^2 t / 2 E per m2) is a few tens of J/m2, and its part in a burst is holding
  the surface, which the retained mass measures; its energy absorbed is in support_energy;
- retained: detached rock (not connected to the boundary over intact bonds) touching the mesh or a plate at the
  end, within a tenth of its radius of a head or mesh node, moving or not: the ejection rule leaves it, and the rock
  behind it, out of the ejected mass (analysis.drift.held_by_support).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from ..support import BOND_ADHESION, BOND_BAR, BOND_MESH, BOND_SHOTCRETE, NODE_HEAD
from .outline import outline_arcs, stretch_index

VERDICTS = ("holds", "marginal", "fails", "unsupported")


def tables(run_dir: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """support_bonds.csv and support_nodes.csv of a supported run, their integer columns typed."""
    bonds = pd.read_csv(run_dir / "support_bonds.csv").astype({"i": int, "j": int, "kind": int, "bolt": int, "state": int})
    nodes = pd.read_csv(run_dir / "support_nodes.csv").astype({"kind": int, "bolt": int})
    return bonds, nodes


def tied_to_a_plate(bonds: pd.DataFrame, nodes: pd.DataFrame, n_rock: int) -> np.ndarray:
    """Per support node: a head (plate), or a mesh or shotcrete node joined to one by intact mesh or shotcrete
    segments (support_bonds.csv kinds 2 and 3, state 0): what is left of the surface that the bolts hold."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    keep = bonds.kind.isin([BOND_MESH, BOND_SHOTCRETE]).to_numpy() & (bonds.state.to_numpy() == 0)
    i, j = bonds.i.to_numpy()[keep] - n_rock, bonds.j.to_numpy()[keep] - n_rock
    n = len(nodes)
    _, label = connected_components(coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n)), directed=False)
    return np.isin(label, label[nodes.kind.to_numpy() == NODE_HEAD])


def metrics(run_dir: Path, model, line: np.ndarray, stretches: pd.DataFrame, final: pd.DataFrame, retained,
            support: tuple[pd.DataFrame, pd.DataFrame]) -> dict:
    """bolts.csv, the support's columns of stretches.csv (rewritten) and the run's support metrics. `retained`:
    (fragment label per particle, the detached fragments touching the support: analysis.drift.held_by_support);
    `support`: the run's (bonds, nodes) tables."""
    spec = model.extra["support"]
    T, per = model.thickness, spec["per"]
    bonds, nodes = support
    hist = pd.read_csv(run_dir / "support_histories.csv")
    n_rock = len(model.particles.radius)
    tree = cKDTree(line)
    s_line, perimeter = outline_arcs(line)
    n_str = len(stretches)

    def stretch_of(xy):
        return stretch_index(s_line[tree.query(np.atleast_2d(xy))[1]], perimeter, n_str)

    cap = spec["capacity"]
    tensile_of = np.asarray(spec["bonds"]["tensile"])
    rows = []
    for k, bolt in enumerate(spec["bolts"]):
        own = bonds[(bonds.bolt == k) & (bonds.kind != BOND_MESH)]
        bars = own[own.kind == BOND_BAR]
        tensile = tensile_of[bars.index]
        u = hist[f"bolt{k}_u"].to_numpy()
        ruptured = bool(bars.state.any())
        yielded = ruptured or bool(np.any(bars.plastic > 0) or np.any(bars.peak_tension >= 0.999 * tensile))
        displacement = float(max(0.0, u.max())) if len(u) else 0.0
        rows.append({"bolt": k, "stretch": int(stretch_of([bolt["x"], bolt["y"]])[0]), "x": bolt["x"], "y": bolt["y"],
                     "peak_load": float(bars.peak_tension.max()) / per / 1e3, "displacement": displacement,
                     "energy": float(own.work.sum()) / per / 1e3, "energy_static": float(own.work_static.sum()) / per / 1e3,
                     "state": "ruptured" if ruptured else "yielded" if yielded else "elastic",
                     "capacity_load": cap["force"] / 1e3, "capacity_displacement": cap["displacement"],
                     "capacity_energy": cap["energy"] / 1e3})
    bolts = pd.DataFrame(rows)
    bolts.to_csv(run_dir / "bolts.csv", index=False)

    mesh = bonds[bonds.kind == BOND_MESH]
    xy = nodes[["x", "y"]].to_numpy()

    def where(rows):
        """The stretch of each surface bond: its middle, or its node's place for an adhesion bond (j: the rock)."""
        if not len(rows):
            return np.zeros(0, int)
        i, j = rows.i.to_numpy() - n_rock, rows.j.to_numpy() - n_rock
        return stretch_of(np.where((j >= 0)[:, None], 0.5 * (xy[i] + xy[np.maximum(j, 0)]), xy[i]))

    mesh_stretch = where(mesh)
    meshed = np.bincount(mesh_stretch, minlength=n_str) * (spec["mesh_segment"] or 0.0)     # m of mesh as laid
    layer = bonds[bonds.kind.isin([BOND_SHOTCRETE, BOND_ADHESION])]
    layer_stretch = where(layer)
    length = stretches.s_end.iloc[0] - stretches.s_start.iloc[0]        # m of wall per stretch (x T: its area)
    share = tributary(s_line[tree.query(bolts[["x", "y"]].to_numpy())[1]], spec["spacing"], length, n_str, perimeter)
    out = stretches.copy()
    cols = {c: [] for c in ("bolts", "bolts_yielded", "bolts_ruptured", "bolt_displacement_max", "mesh_broken",
                            "shotcrete_cracked", "shotcrete_detached", "support_energy", "support_energy_dynamic",
                            "capacity", "demand", "fs_energy", "fs_displacement", "verdict")}
    area = length * T
    for s in range(n_str):
        w = share[:, s]
        on = w > 0
        b = bolts[on]
        m = pd.concat([mesh[mesh_stretch == s], layer[layer_stretch == s]])
        adhesion = m[m.kind == BOND_ADHESION]
        absorbed = (w @ bolts.energy.to_numpy() * per * 1e3 + m.work.sum()) / area / 1e3            # kJ/m2
        static = (w @ bolts.energy_static.to_numpy() * per * 1e3 + m.work_static.sum()) / area / 1e3
        capacity = (w.sum() * cap["energy"] * per + spec["mesh_capacity"] * meshed[s] * T) / area / 1e3
        demand = absorbed - static + out.energy_demand.iloc[s]
        fs_e = (capacity - static) / demand if demand > 0 else np.inf
        fs_u = cap["displacement"] / b.displacement.max() if len(b) and b.displacement.max() > 0 else np.inf
        broken = bool(m[m.kind == BOND_MESH].state.any())
        if not len(b) and not meshed[s]:
            verdict, fs_e, fs_u = "unsupported", np.nan, np.nan
        elif (b.state == "ruptured").any() or broken or min(fs_e, fs_u) < 1:
            verdict = "fails"
        elif min(fs_e, fs_u) < spec["design_factor"]:
            verdict = "marginal"
        else:
            verdict = "holds"
        for c, v in (("bolts", float(w.sum())), ("bolts_yielded", int((b.state != "elastic").sum())),
                     ("bolts_ruptured", int((b.state == "ruptured").sum())),
                     ("bolt_displacement_max", float(b.displacement.max()) if len(b) else 0.0), ("mesh_broken", broken),
                     ("shotcrete_cracked", int(m[m.kind == BOND_SHOTCRETE].state.sum())),
                     ("shotcrete_detached", float(adhesion.state.mean()) if len(adhesion) else 0.0),
                     ("support_energy", absorbed), ("support_energy_dynamic", absorbed - static), ("capacity", capacity),
                     ("demand", demand), ("fs_energy", fs_e), ("fs_displacement", fs_u), ("verdict", verdict)):
            cols[c].append(v)
    for c, v in cols.items():
        out[c] = v
    out.to_csv(run_dir / "stretches.csv", index=False)

    frag, held = retained
    held_mass = float(final.mass.to_numpy()[np.isin(frag, held)].sum()) / T
    supported = out[out.verdict != "unsupported"]
    worst = max(supported.verdict, key=VERDICTS.index) if len(supported) else "unsupported"
    return {"support_energy_absorbed": float((bonds.work.sum()) / T / 1e3),
            "support_energy_static": float(bonds.work_static.sum() / T / 1e3),
            "bolts": len(bolts), "bolts_per_row": per,
            "bolts_yielded": int((bolts.state != "elastic").sum()), "bolts_ruptured": int((bolts.state == "ruptured").sum()),
            "bolt_load_max": float(bolts.peak_load.max()), "bolt_displacement_max": float(bolts.displacement.max()),
            "mesh_broken": bool(mesh.state.any()),
            "mesh_broken_at": sorted({int(s) for s in mesh_stretch[mesh.state.to_numpy() > 0]}),
            **_shotcrete(spec, layer, layer_stretch),
            "retained_mass": held_mass,
            "fs_energy_min": _finite_min(supported.fs_energy), "fs_displacement_min": _finite_min(supported.fs_displacement),
            "verdict": worst, "design_factor": spec["design_factor"]}


def _shotcrete(spec, layer: pd.DataFrame, at: np.ndarray) -> dict:
    """The layer's totals (none without shotcrete): segments cracked, share of its adhesion broken, where."""
    if not spec.get("has_shotcrete"):
        return {}
    cracked = (layer.kind == BOND_SHOTCRETE).to_numpy() & (layer.state.to_numpy() > 0)
    adhesion = layer[layer.kind == BOND_ADHESION]
    return {"shotcrete_cracked": int(cracked.sum()), "shotcrete_segments": int((layer.kind == BOND_SHOTCRETE).sum()),
            "shotcrete_detached": float(adhesion.state.mean()) if len(adhesion) else 0.0,
            "shotcrete_cracked_at": sorted({int(s) for s in at[cracked]})}


def tributary(arcs, spacing: float, length: float, n: int, perimeter: float) -> np.ndarray:
    """Share (bolts, stretches) of each bolt's tributary length of wall, spacing / 2 either side of its plate at
    arc length `arcs` (m), that falls on each stretch of `length` (m), over the spacing: a bolt's capacity and the
    energy it absorbed are spread so, and a row sums to 1."""
    out = np.zeros((len(arcs), n))
    for q, arc in enumerate(arcs):
        lo, hi = arc - spacing / 2, arc + spacing / 2
        for shift in (-perimeter, 0.0, perimeter):                # the outline closes
            for k in range(n):
                a, b = k * length + shift, (k + 1) * length + shift
                out[q, k] += max(0.0, min(hi, b) - max(lo, a)) / spacing
    return out


def _finite_min(values) -> float | None:
    """The smallest value, None when there is none (inf, no demand, is written as null)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(v.min()) if v.size else None
