"""The bar2d kind on LAMMPS: a plane P or S wave through a periodic bar of the Voronoi rock (paper Sec. 5.3
and 5.5), as yade_scripts/dyn2d.py.

The periodic cell is YADE's (boundary p p p, the same cell lengths); the left band takes the Eq. 7 force
(fix addforce of the table, the same force on each band particle) and, like the right band when it is
viscous, Lysmer dashpots (fix viscous, -c v per particle); discs spin (fix nve/bpm/sphere disc), no
damping. in.lmp prints the gauge slabs' and the right band's mass-weighted velocities every `every` steps,
as YADE's leapfrog velocity (vcm + dt/2 fcm / mass); `read` writes histories.csv, final.csv, bonds.csv
and the frames. Not carried: joint_criterion = "face" (YADE opens a Voronoi face as a whole from a
PyRunner; BPM breaks bond by bond).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from ...errors import ConfigError
from ...model import Dashpot, ForceTable
from . import template
from .reader import atom_dump, bond_state, frames, leapfrog_velocity, print_table
from .template import num


def check(model, params) -> None:
    template.check_law(model, "material.micro")
    if "faces" in model.extra:
        raise ConfigError("bar.joint_criterion", "LAMMPS breaks bonds one by one: 'face' (a Voronoi face opening as a "
                                                 "whole) is YADE's; use 'bond'")


def _recorders(model):
    slabs = [r for r in model.recorders if r.what == "slab_velocity"][0]
    shots = [r for r in model.recorders if r.what == "frames"]
    return slabs, (list(shots[0].times) if shots else [])


def write(model, params, run_dir) -> None:
    template.write_data(model, run_dir / "data.lmp", params["case"].get("name", "bar2d"))
    (run_dir / "frames_raw").mkdir(exist_ok=True)
    _, coeffs = template.bond_types(model.bonds.law)
    lines = [template.header(model, template.bond_coeffs(coeffs)), template.integrator(model), ""]
    (source,) = model.of_type("loads", ForceTable)
    lines += template.force_input(source, model.dim, "Eq. 7: 2 Z A v(t), shared by the band")
    for k, d in enumerate(model.of_type("boundaries", Dashpot)):
        for j, c in enumerate(np.unique(d.coefficient)):
            lines.append(template.group(f"dashpot{k}_{j}", d.ids[d.coefficient == c]))
            lines.append(f"fix             dashpot{k}_{j} dashpot{k}_{j} viscous {num(c)}   # Lysmer: -c v (N s/m)")
    slabs, shots = _recorders(model)
    names = list(slabs.groups) + ["right_band"]
    values = ["$(step)", "$(time)"]
    for name in names:
        lines.append(template.group(f"g_{name}", model.groups[name]))
        for c in "xy":
            lines.append(f"variable        {name}_v{c} equal vcm(g_{name},{c})+0.5*dt*fcm(g_{name},{c})/mass(g_{name})")
            values.append(f"$(v_{name}_v{c})")
    (run_dir / "slabs.columns").write_text(" ".join(["step", "time"] + [f"{n}_v{c}" for n in names for c in "xy"]) + "\n")
    lines.append(f'fix             slabs all print {slabs.every} "{" ".join(values)}" file slabs.txt screen no')
    lines += [template.progress(model.run.steps), "", template.run_with_frames(model, shots), "", template.final_state()]
    (run_dir / "in.lmp").write_text("\n".join(lines) + "\n")


def read(model, params, run_dir) -> dict:
    columns = (run_dir / "slabs.columns").read_text().split()
    h = print_table(run_dir / "slabs.txt", columns)
    slabs, shots = _recorders(model)
    hist = {"t": h["time"]}
    for name in slabs.groups:
        hist[f"{name}_vx"], hist[f"{name}_vy"] = h[f"{name}_vx"], h[f"{name}_vy"]
    hist["end_vx"] = h["right_band_vx"]
    hist = pd.DataFrame(hist)
    if not np.all(np.isfinite(hist.to_numpy())):
        raise RuntimeError("numerical blow-up in the LAMMPS run: a slab velocity is not finite")
    hist.to_csv(run_dir / "histories.csv", index=False)
    p = model.particles
    atoms = leapfrog_velocity(atom_dump(run_dir / "final.dump"), model.run.dt)
    pd.DataFrame({"x": atoms["x"], "y": atoms["y"], "vx": atoms["vx"], "vy": atoms["vy"], "r": p.radius, "cell": p.cell,
                  "mass": p.mass}).to_csv(run_dir / "final.csv", index=False)
    intact = bond_state(run_dir / "final_bonds.dump", model.bonds.pairs)
    pairs = model.bonds.pairs
    pd.DataFrame({"i": pairs[:, 0], "j": pairs[:, 1], "joint": model.bonds.joint.astype(int),
                  "state": np.where(intact, 0, 1)}).to_csv(run_dir / "bonds.csv", index=False)
    if shots:
        frames(run_dir, model, shots)
    return {"steps": model.run.steps, "simulated_time": model.run.steps * model.run.dt,
            "bonds_broken": int((~intact).sum())}

