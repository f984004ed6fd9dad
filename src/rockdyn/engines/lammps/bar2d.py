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
from .reader import atom_dump, bond_state, check_finite, frames, full_state, print_table, write_bonds


def check(model, params) -> None:
    template.check_damping(model)
    if "faces" in model.extra:
        raise ConfigError("bar.joint_criterion", "LAMMPS breaks bonds one by one: 'face' (a Voronoi face opening as a "
                                                 "whole) is YADE's; use 'bond'")


def _recorders(model):
    slabs = [r for r in model.recorders if r.what == "slab_velocity"][0]
    shots = [r for r in model.recorders if r.what == "frames"]
    return slabs, (list(shots[0].times) if shots else [])


def write(model, params, run_dir) -> None:
    coeffs = template.write_data(model, run_dir / "data.lmp", params["case"].get("name", "bar2d"))
    (run_dir / "frames_raw").mkdir(exist_ok=True)
    lines = [template.header(model, coeffs), template.integrator(model), ""]
    (source,) = model.of_type("loads", ForceTable)
    lines += template.force_input(source, model.dim, "Eq. 7: 2 Z A v(t), shared by the band")
    lines += template.dashpots(model.of_type("boundaries", Dashpot))
    slabs, shots = _recorders(model)
    names = list(slabs.groups) + ["right_band"]
    values = ["$(step)", "$(time)"]
    for name in names:
        lines.append(template.group(f"g_{name}", model.groups[name]))
        for c in "xy":
            lines.append(template.group_velocity(f"{name}_v{c}", f"g_{name}", c))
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
    check_finite(hist)
    hist.to_csv(run_dir / "histories.csv", index=False)
    p = model.particles
    final = full_state(atom_dump(run_dir / "final.dump"), model)
    final[["x", "y", "vx", "vy"]].assign(r=p.radius, cell=p.cell, mass=p.mass).to_csv(run_dir / "final.csv", index=False)
    state, when = bond_state(run_dir / "final_bonds.txt", model.bonds.pairs)
    write_bonds(run_dir, model, state, time=when)
    if shots:
        frames(run_dir, model, shots)
    return {"steps": model.run.steps, "simulated_time": model.run.steps * model.run.dt,
            "bonds_broken": int((state > 0).sum())}

