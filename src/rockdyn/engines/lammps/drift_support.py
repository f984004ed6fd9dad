"""A supported drift on LAMMPS (issue 23): the bolts, grout and mesh (or shotcrete) of
rockdyn.cases._drift_support.layout, as yade_scripts/drift2d.py installs them (rdyade.Support), in the plugin's bond
law.

- The nodes are atoms after the rock's (type 2 a bolt node, 3 a plate, mesh or shotcrete node), in data.lmp from
  the start at their planned places (layout: plates and mesh cleared off the rock), inert: no time integration, no
  contact (neigh_modify exclude), no bond.
- Installation, at the excavation's equilibrium: each node moves with the rock particle it follows (`set atom`:
  its planned place + that particle's displacement since the start), the plates and mesh touch the rock (type 3;
  bolt nodes never do, type 2: the grout holds them), the bonds are made (create_bonds) force-free at the
  positions of that moment (the plugin's first computation), the nodes are integrated in the plane without spin
  (fix nve; YADE blocks their rotations), and the static stage settles again with them ("support").
- The law: bars, mesh and shotcrete segments and the shotcrete's adhesion are rockdyn/cohfrict bonds, kn = E A / d
  at the planned length d (YADE: at the installed length; they differ by the rock's static strain), ks d / (r1 + r2)
  as YADE's (the anti-ratcheting scale); grout is the plugin's `grout` link (rdyade.Grout's vector spring that slips at its strength).
- Recorded: the bolts' largest bar tension (compute bond/local over each bolt's nodes) and their plate's and
  toe's positions, the mesh's largest tension, with the histories; every bond's peak tension, plastic
  elongation, forces and slip work in the bonds.txt files (rockdyn_write_bonds), read into support_bonds.csv,
  support_nodes.csv, support_histories.csv and the frames' support files as YADE's Support.save writes them.
- Pretension: a free length's bar is made pulling it (the plugin's bond_coeff `pretension`: d0 = d - P / kn), as
  YADE sets its unp.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ...support import BOND_GROUT, NODE_BOLT
from . import template
from .reader import atom_dump, leapfrog_velocity
from .template import num

NODE_TYPE = {True: 2, False: 3}             # LAMMPS atom type of a node: bolt node or not
ROWS = ["tag1", "tag2", "state", "time", "peak", "plastic", "fn", "fs", "work"]   # rockdyn_write_bonds' columns
BIG = 1e19                                  # compute reduce min of no value reads 1e20


def nodes(model) -> dict:
    """The support's nodes as write_data's `nodes` (atom types 2, 3)."""
    N = model.extra["support"]["nodes"]
    return {"positions": N["positions"], "radius": np.asarray(N["radius"], float), "mass": np.asarray(N["mass"], float),
            "type": [NODE_TYPE[k == NODE_BOLT] for k in N["kind"]]}


def law(model) -> dict:
    """The support bonds' law columns as LAMMPS runs them (see the module docstring)."""
    spec = model.extra["support"]
    B, N = spec["bonds"], spec["nodes"]
    pos = np.vstack([model.particles.positions, np.asarray(N["positions"], float)])
    radius = np.concatenate([model.particles.radius, N["radius"]])
    i, j = np.asarray(B["i"], int), np.asarray(B["j"], int)
    d = np.linalg.norm(pos[j] - pos[i], axis=1)
    kind, ea = np.asarray(B["kind"], int), np.asarray(B["ea"], float)
    grout = kind == BOND_GROUT
    kn = np.where(ea > 0, ea / d, np.asarray(B["kn"], float))
    ks = np.where(grout, 0.0, np.asarray(B["ks"], float) * d / (radius[i] + radius[j]))
    return {"kn": kn, "ks": ks, **{k: np.asarray(B[k], float) for k in ("tensile", "cohesion", "tan_friction", "rupture")},
            "fragile": np.asarray(B["fragile"], bool), "grout": grout, "pretension": np.asarray(B["pretension"], float)}


def contacts(model) -> list[str]:
    """pair_coeff lines of the nodes' contacts (type 2 bolt nodes, 3 plates and mesh): the support's contact
    material (the layout's contact_young, ks/kn and friction of the rock's), mixed with the rock's pair by pair
    as YADE does (pair_style rockdyn/contact)."""
    _, ratio, mu = template.contact_law(model)
    law = " ".join(num(v) for v in (model.extra["support"]["contact_young"], ratio, mu))
    lines = ["# the support's contact material (young, ks/kn, tan(friction)); a pair mixes as YADE's Ip2 does"]
    lines += [f"pair_coeff      {t} {t} {law}" for t in (2, 3)]
    return lines + ["# inert until installed: no contact of a node; a bolt node never touches the rock (the grout holds it)",
                    "neigh_modify    exclude type 1 2 exclude type 1 3 exclude type 2 2 exclude type 2 3 exclude type 3 3",
                    "group           support type 2 3",
                    "group           meshnet type 3"]


def install(model, support_law: dict, rock_types: int) -> list[str]:
    """The installation (see the module docstring); `support_law`: law(model), whose bond types follow the rock's
    `rock_types` (as write_data numbers them)."""
    spec, n_rock = model.extra["support"], len(model.particles.radius)
    N, B = spec["nodes"], spec["bonds"]
    x0 = model.particles.positions
    types = template.bond_types(support_law)[0] + rock_types
    lines = ["", "# ---- stage 2b: ground support installed at the rock's present state, then to equilibrium with it",
             "# each node moves with the rock particle it follows (its planned place + that particle's displacement)"]
    for k, (xy, f) in enumerate(zip(N["positions"], N["follows"])):
        dx, dy = xy[0] - x0[f, 0], xy[1] - x0[f, 1]
        lines.append(f"set             atom {n_rock + k + 1} x $(x[{f + 1}]+{num(dx)}:%.17g) y $(y[{f + 1}]+{num(dy)}:%.17g)")
    lines += ["neigh_modify    exclude none",
              "neigh_modify    exclude type 1 2",
              "run             0 post no      # the moved nodes to their ranks, their neighbours found"]
    last = len(B["i"]) - 1
    for k, (i, j, t) in enumerate(zip(B["i"], B["j"], types)):
        lines.append(f"create_bonds    single/bond {t} {i + 1} {j + 1} special {'yes' if k == last else 'no'}")
    lines += ["group           balance type 2 3",
              "fix             integrate_support support nve      # in the plane, no spin (YADE blocks it)"]
    for k, bolt in enumerate(spec["bolts"]):
        lines.append(f'print           "rockdyn-support-along {k} $({_along(bolt)}:%.17g)" append stages.txt screen no')
    return lines


def _along(bolt) -> str:
    """Plate-to-toe distance (m) along the bolt's axis, an equal-style expression."""
    h, t = bolt["head"] + 1, bolt["toe"] + 1
    ax, ay = bolt["axis"]
    return f"(x[{t}]-x[{h}])*{num(ax)}+(y[{t}]-y[{h}])*{num(ay)}"


def recorders(model) -> tuple[list[str], list[str], list[str]]:
    """Lines, print values and column names of the support's histories: each bolt's largest bar tension (the
    most negative normal force of its bars; compute bond/local over its nodes) and its plate's travel from the
    toe, the mesh's largest tension."""
    spec = model.extra["support"]
    lines, values, columns = [], [], []
    owner = np.asarray(spec["nodes"]["bolt"])            # a bolt's plate and nodes (the mesh's: -1)
    n_rock = len(model.particles.radius)
    for k, bolt in enumerate(spec["bolts"]):
        ids = n_rock + np.nonzero(owner == k)[0]
        lines += [template.group(f"bolt{k}", ids),
                  f"compute         bolt{k}_bonds bolt{k} bond/local force",
                  f"compute         bolt{k}_fn bolt{k} reduce min c_bolt{k}_bonds inputs local"]
        values += [f"$(c_bolt{k}_fn)", f"$({_along(bolt)}:%.17g)"]
        columns += [f"bolt{k}_fn", f"bolt{k}_along"]
    if spec["has_mesh"]:
        lines += ["compute         mesh_bonds meshnet bond/local force",
                  "compute         mesh_fn meshnet reduce min c_mesh_bonds inputs local"]
        values.append("$(c_mesh_fn)")
        columns.append("mesh_fn")
    return lines, values, columns


def _rows(path, model) -> pd.DataFrame:
    """The support bonds' rows of a rockdyn_write_bonds file, in the layout's order (NaN: not made yet)."""
    B = model.extra["support"]["bonds"]
    table = pd.read_csv(path, sep=r"\s+", comment="#", header=None, names=ROWS)
    table = table.drop_duplicates(["tag1", "tag2"], keep="last").set_index(["tag1", "tag2"])
    i, j = np.asarray(B["i"]) + 1, np.asarray(B["j"]) + 1
    keys = list(zip(np.minimum(i, j), np.maximum(i, j)))
    return table.reindex(keys).reset_index(drop=True)


def _energy(rows: pd.DataFrame, model) -> np.ndarray:
    """Energy (J) each support bond holds and has dissipated, as rdyade.Support.sample: elastic 0.5 Fn^2 / kn +
    0.5 Fs^2 / ks plus the plastic work tensile x plastic elongation (a parted bond: the plastic work only);
    grout: 0.5 |F|^2 / k plus its slip work."""
    L = law(model)
    kind = np.asarray(model.extra["support"]["bonds"]["kind"])
    parted = rows.state.to_numpy() != 0
    fn, fs, plastic = (rows[c].fillna(0.0).to_numpy() for c in ("fn", "fs", "plastic"))
    tensile = np.where(np.isfinite(L["tensile"]), L["tensile"], 0.0)
    flow = np.where(plastic > 0, tensile * plastic, 0.0)
    elastic = 0.5 * fn * fn / L["kn"] + np.where(L["ks"] > 0, 0.5 * fs * fs / np.where(L["ks"] > 0, L["ks"], 1.0), 0.0)
    work = np.where(parted, flow, elastic + flow)
    return np.where(kind == BOND_GROUT, 0.5 * fn * fn / L["kn"] + rows.work.fillna(0.0).to_numpy(), work)


def _tension(rows: pd.DataFrame, model) -> np.ndarray:
    """Each support bond's tension now (N): a bar's or mesh segment's -Fn, a grout link's |F|; 0 once parted."""
    kind = np.asarray(model.extra["support"]["bonds"]["kind"])
    fn = rows.fn.fillna(0.0).to_numpy()
    return np.where(rows.state.to_numpy() != 0, 0.0, np.where(kind == BOND_GROUT, fn, -fn))


def _nodes(dump: pd.DataFrame, model) -> pd.DataFrame:
    """x, y, vx, vy (leapfrog velocities) of the support's nodes from a dump of all atoms."""
    n_rock = len(model.particles.radius)
    atoms = leapfrog_velocity(dump[dump["id"] > n_rock], model.run.dt)
    return atoms[["x", "y", "vx", "vy"]].reset_index(drop=True)


def frame(run_dir, model, tag: str) -> None:
    """frames_raw/<tag>-support.csv and <tag>-support-bonds.csv (state, tension, plastic), as YADE's Support.frame."""
    raw = run_dir / "frames_raw"
    _nodes(atom_dump(raw / f"{tag}.dump"), model).to_csv(raw / f"{tag}-support.csv", index=False)
    rows = _rows(raw / f"{tag}-bonds.txt", model)
    pd.DataFrame({"state": (rows.state.fillna(0) != 0).astype(int), "tension": _tension(rows, model),
                  "plastic": rows.plastic.fillna(0.0).clip(lower=0.0)}).to_csv(raw / f"{tag}-support-bonds.csv", index=False)


def save(run_dir, model, hist: pd.DataFrame, stages: str, frame_tags) -> None:
    """support_bonds.csv, support_nodes.csv, support_histories.csv and the frames' support files (as YADE's
    Support.save and frame write them) from the run's files; `hist` the histories with the support's columns."""
    import re

    spec = model.extra["support"]
    B, N = spec["bonds"], spec["nodes"]
    final, static = _rows(run_dir / "final_bonds.txt", model), _rows(run_dir / "frames_raw" / "s_static-bonds.txt", model)
    if final.state.isna().any():
        raise RuntimeError("the LAMMPS run made not every support bond (final_bonds.txt lacks some)")
    parted = (final.state.to_numpy() != 0).astype(int)
    pd.DataFrame({"i": B["i"], "j": B["j"], "kind": B["kind"], "bolt": B["bolt"], "state": parted,
                  "time": np.where(parted, final.time.to_numpy(), 0.0), "peak_tension": final.peak.to_numpy(),
                  "plastic": final.plastic.clip(lower=0.0).to_numpy(), "work": _energy(final, model),
                  "work_static": _energy(static, model)}).to_csv(run_dir / "support_bonds.csv", index=False)
    _nodes(atom_dump(run_dir / "final.dump"), model).assign(kind=N["kind"], bolt=N["bolt"], r=N["radius"]).to_csv(
        run_dir / "support_nodes.csv", index=False)
    along0 = {int(k): float(v) for k, v in re.findall(r"rockdyn-support-along (\d+) (\S+)", stages)}
    out = {"t": hist["t"].to_numpy()}
    for k in range(len(spec["bolts"])):
        fn = hist[f"bolt{k}_fn"].to_numpy()
        out[f"bolt{k}_force"] = np.where(fn > BIG, 0.0, np.maximum(0.0, -fn))
        out[f"bolt{k}_u"] = hist[f"bolt{k}_along"].to_numpy() - along0[k]
    fn = hist["mesh_fn"].to_numpy() if "mesh_fn" in hist else np.full(len(hist), BIG * 10)
    out["mesh_tension_max"] = np.where(fn > BIG, 0.0, np.maximum(0.0, -fn))
    pd.DataFrame(out).to_csv(run_dir / "support_histories.csv", index=False)
    for tag in frame_tags:
        frame(run_dir, model, tag)
