"""The wave1d kind on LAMMPS: a bonded chain with viscous ends (paper Sec. 5.1-5.2), as yade_scripts/wave1d.py.

in.lmp drives the chain as YADE does: the Eq. 7 force table on the first node (fix addforce of a
piecewise-linear time function), Lysmer dashpots on the end nodes (fix viscous: -c v, exact at normal
incidence), motion along the wave's direction only (fix setforce), no spins (fix nve). It prints the
gauges' node positions and velocities every `every` steps (gauges.txt) and dumps the forces of the
gauge and joint bonds (bonds.dump); `read` turns these into the histories.csv, final.csv and
bonds.csv the YADE script writes, with the same columns and sign conventions.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import template
from .reader import atom_dump, bond_state, check_finite, leapfrog_velocity, local_dump, print_table


def check(model, params) -> None:
    template.check_damping(model)


def _gauges(model):
    """(name, node, bond k joining nodes k and k+1) of each recorded gauge."""
    E = model.extra
    (rec,) = [r for r in model.recorders]
    return [(name, int(model.groups[name][0]), int(E["gauge_bonds"][name])) for name in rec.groups], rec.every


def write(model, params, run_dir) -> None:
    E = model.extra
    dof = E["dof"]
    axis = "xy"[dof]
    coeffs = template.write_data(model, run_dir / "data.lmp", params["case"].get("name", "wave1d"))
    (source,) = model.loads
    gauges, every = _gauges(model)
    n = len(model.particles.radius)
    lines = [template.header(model, coeffs, ratchet=False), template.integrator(model), ""]   # as yade_scripts/wave1d.py

    # stress input across the viscous boundary: F = 2 Z A v(t) along the wave (Eq. 7), zero after the pulse
    lines += template.force_input(source, model.dim, "Eq. 7: 2 Z A v(t)")
    lines.append("")
    lines += template.dashpots(model.boundaries) + [""]     # Lysmer dashpots on the end nodes: -c v

    # histories: positions and velocities along the wave of the gauge nodes, the joint's nodes, the block
    watched = sorted({i for _, node, k in gauges for i in (node, k, k + 1)} | {n - 1})
    joint = E["joint"]
    if joint:
        watched = sorted(set(watched) | {joint["bond"], joint["bond"] + 1})
        lines.append(template.group("block", model.groups["block"]))
        lines.append(template.group_velocity("block_v", "block", axis))
    columns = ["step", "time"] + [f"x{i}" for i in watched] + [f"y{i}" for i in watched] + [f"v{i}" for i in watched]
    # recorded as YADE's recorders see a step: its forces, the leapfrog velocity half a step later and the
    # positions one step later (v + dt/2 f/m, x + dt (v + dt/2 f/m)); LAMMPS's own v and x are at the step
    values = ["$(step)", "$(time)"] + [f"$({c}[{i + 1}]+dt*v_{c}half{i + 1})" for c in "xy" for i in watched] \
        + [f"$(v_{axis}half{i + 1})" for i in watched]
    for i in watched:
        for c in "xy":
            lines.append(f"variable        {c}half{i + 1} equal v{c}[{i + 1}]+0.5*dt*f{c}[{i + 1}]/mass[{i + 1}]")
    if joint:
        columns.append("block_v")
        values.append("$(v_block_v)")
    (run_dir / "gauges.columns").write_text(" ".join(columns) + "\n")
    lines.append(f'fix             gauges all print {every} "{" ".join(values)}" file gauges.txt screen no')
    bonded = sorted({i for _, _, k in gauges for i in (k, k + 1)} | ({joint["bond"], joint["bond"] + 1} if joint else set()))
    lines.append(template.group("gauged", bonded))
    lines.append("compute         gauge_pairs gauged property/local batom1 batom2")
    lines.append("compute         gauge_forces gauged bond/local b1 b2 b3 b4   # force on the lower-id particle (N), state")
    lines.append(f"dump            gauge_bonds gauged local {every} bonds.dump index c_gauge_pairs[1] c_gauge_pairs[2] "
                 "c_gauge_forces[1] c_gauge_forces[2] c_gauge_forces[3] c_gauge_forces[4]")
    lines.append("dump_modify     gauge_bonds format float %.17g")
    if joint:
        lines.append(template.group("joint", [joint["bond"], joint["bond"] + 1]))
        lines.append("compute         joint_contact joint pair/local fx fy fz  # after the joint breaks: its contact force")
        lines.append("compute         joint_contact_pairs joint property/local patom1 patom2")
        lines.append(f"dump            joint_contact joint local {every} contact.dump index c_joint_contact_pairs[1] "
                     "c_joint_contact_pairs[2] c_joint_contact[1] c_joint_contact[2] c_joint_contact[3]")
        lines.append("dump_modify     joint_contact format float %.17g")
    lines += [template.progress(model.run.steps), "", f"run             {model.run.steps}", "",
              template.final_state()]
    (run_dir / "in.lmp").write_text("\n".join(lines) + "\n")


def read(model, params, run_dir) -> dict:
    """gauges.txt, bonds.dump, contact.dump and the final state -> histories.csv, final.csv, bonds.csv;
    returns what done.json records (steps, simulated time, broken bonds)."""
    E = model.extra
    dof = E["dof"]
    area = E["area"]
    ref = model.particles.positions
    g = print_table(run_dir / "gauges.txt", (run_dir / "gauges.columns").read_text().split())
    forces = local_dump(run_dir / "bonds.dump")
    gauges, _ = _gauges(model)
    hist = {"t": g["time"].to_numpy()}

    def bond_force(i, j, intact_only=False):
        """(steps, 3) force of bond i-j on i (N) at the recorded steps; NaN where the bond is gone (`intact_only`:
        or broken in shear, a frictional contact)."""
        rows = forces[(forces["c2"] == i + 1) & (forces["c3"] == j + 1)].set_index("step").reindex(g["step"])
        f = rows[["c4", "c5", "c6"]].to_numpy()
        return np.where((rows[["c7"]].to_numpy() == 0) | (not intact_only), f, np.nan)

    def disp(i):
        return g[f"{'xy'[dof]}{i}"].to_numpy() - ref[i, dof]

    for name, node, k in gauges:
        hist[f"{name}_v"] = g[f"v{node}"].to_numpy()
        hist[f"{name}_strain"] = (disp(k) - disp(k + 1)) / E["spacing"]
        f_on_j = -bond_force(k, k + 1)                     # the bond's force on the node beyond it
        hist[f"{name}_stress"] = np.nan_to_num(f_on_j[:, dof]) / area
    joint = E["joint"]
    if joint:
        k = joint["bond"]
        normal = np.asarray(joint["normal"][:2])
        f = -bond_force(k, k + 1)[:, :2]
        alive = np.isfinite(-bond_force(k, k + 1, intact_only=True)[:, 0])
        present = np.isfinite(f[:, 0])
        contact = local_dump(run_dir / "contact.dump")
        if len(contact):
            c = contact[((contact["c2"] == k + 1) & (contact["c3"] == k + 2)) | ((contact["c2"] == k + 2) & (contact["c3"] == k + 1))]
            sign = np.where(c["c2"] == k + 1, -1.0, 1.0)   # pair/local's force is on the first atom
            cf = pd.DataFrame({"step": c["step"], "fx": sign * c["c4"], "fy": sign * c["c5"]}).groupby("step").sum()
            cf = cf.reindex(g["step"]).to_numpy()
            f = np.where(present[:, None], f, np.nan_to_num(cf))
        else:
            f = np.nan_to_num(f)
        fn = f @ normal                                        # compression positive
        fs = np.linalg.norm(f - fn[:, None] * normal[None, :], axis=1)
        hist["joint_normal_stress"] = fn / joint["area"]
        hist["joint_shear_stress"] = fs / joint["area"]
        hist["joint_broken"] = np.where(alive, 0.0, 1.0)
        du = np.column_stack([g[f"x{k + 1}"] - g[f"x{k}"], g[f"y{k + 1}"] - g[f"y{k}"]]) - (ref[k + 1, :2] - ref[k, :2])
        hist["joint_opening"] = du @ normal
        hist["block_v"] = g["block_v"].to_numpy()
    n = len(model.particles.radius)
    hist["end_v"] = g[f"v{n - 1}"].to_numpy()
    hist = pd.DataFrame(hist)
    check_finite(hist)
    hist.to_csv(run_dir / "histories.csv", index=False)

    atoms = leapfrog_velocity(atom_dump(run_dir / "final.dump"), model.run.dt)
    pd.DataFrame({"x": ref[:, 0], "displacement": atoms["xyz"[dof]].to_numpy() - ref[:, dof],
                  "velocity": atoms[f"v{'xyz'[dof]}"].to_numpy()}).to_csv(run_dir / "final.csv", index=False)
    intact = bond_state(run_dir / "final_bonds.txt", model.bonds.pairs)[0] == 0
    pd.DataFrame({"bond": np.arange(len(intact)), "intact": intact.astype(float)}).to_csv(run_dir / "bonds.csv", index=False)
    last = g.iloc[-1]
    return {"steps": model.run.steps, "simulated_time": model.run.steps * model.run.dt,
            "recorded_until": float(last["time"]), "bonds_broken": int(len(intact) - intact.sum())}

