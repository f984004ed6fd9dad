"""Static tests on the Voronoi rock (paper Sec. 4): direct tension, UCS and triaxial (biaxial in 2D).

The sample is built host-side (rockdyn.samples); the bonds get the micro-parameters of the
case's material (rockdyn.materials.bond_table). Grips are bands of particles moved at the
prescribed strain rate; lateral stress is held by two frictionless walls under servo control.
Quasi-static: YADE local damping and optional density scaling, both recorded in metrics.json.
"""
import math

import numpy as np

from .. import materials
from ..samples import make_sample
from ._bonded import bond_lists, critical_dt, particle_mass

SCRIPT = "static2d.py"


def spec(case) -> dict:
    p = case.params
    sp, test, run = p["sample"], p["test"], p["run"]
    sample = make_sample(sp)
    micro = materials.micro(p["material"]["micro"], p["material"]["override"])
    rock = materials.elastic(p["material"]["rock"], "material.rock")
    T = sp["thickness"]
    bonds = materials.bond_table(sample, micro, T)
    mass = particle_mass(sample, rock["density"], T, test["density_scale"])
    grip = test["grip_depth"] or 2.5 * sp["mean_radius"]
    bottom = np.nonzero(sample.y - sample.r < grip)[0]
    top = np.nonzero(sample.y + sample.r > sp["height"] - grip)[0]
    mid = np.abs(sample.y - 0.5 * sp["height"]) < sp["height"] / 6
    edge = 2.5 * sp["mean_radius"]
    left = np.nonzero(mid & (sample.x - sample.r < edge))[0]
    right = np.nonzero(mid & (sample.x + sample.r > sp["width"] - edge))[0]
    dt_crit = critical_dt(sample, bonds, mass)
    dt = run["dt_safety"] * dt_crit
    rate = test["strain_rate"]
    sign = 1.0 if test["type"] == "tension" else -1.0
    duration = test["max_strain"] / rate
    consolidation = 0.0
    if test["type"] == "compression" and test["confinement"] > 0:
        # the grips load from the start: allow the strain to reach the confinement (E' ~ 0.5 E_b) and the ramp
        consolidation = max(2000 * dt, 2 * test["confinement"] / (0.5 * micro["bond_modulus"]) / rate)
    max_steps = int(math.ceil((duration + consolidation) / dt))
    setup = {
        "test": test["type"], "confinement": test["confinement"], "thickness": T,
        "width": sp["width"], "height": sp["height"],
        "x": sample.x.tolist(), "y": sample.y.tolist(), "r": sample.r.tolist(), "mass": mass.tolist(),
        "cell": sample.cell.tolist(),
        "bonds": bond_lists(sample, bonds),
        "bottom_grip": bottom.tolist(), "top_grip": top.tolist(), "left_edge": left.tolist(), "right_edge": right.tolist(),
        "x_min": float(np.min(sample.x - sample.r)), "x_max": float(np.max(sample.x + sample.r)),
        "detect": 1.0 + sp["bond_gap"] + 0.05,
        "contact_young": micro["bond_modulus"],
        "servo_gain": 0.2, "servo_every": 10, "ramp_steps": 2000,
        "servo_vmax": 20 * rate * sp["height"],
        "grip_velocity": sign * rate * sp["height"], "max_strain": test["max_strain"], "stop_drop": test["stop_drop"],
        "damping": test["damping"], "density_scale": test["density_scale"],
        "dt": dt, "dt_critical": dt_crit, "dt_safety": run["dt_safety"], "max_steps": max_steps,
        "record_every": max(1, int(max_steps / run["records"])),
    }
    return {"case": case.params, "setup": setup, "micro": micro, "sample_stats": sample.stats, "_sample": sample}


def metrics(run_dir, params: dict) -> dict:
    import pandas as pd

    from ..analysis import static

    hist = pd.read_csv(f"{run_dir}/histories.csv")
    bonds = pd.read_csv(f"{run_dir}/bonds.csv")
    s = params["setup"]
    m = static.metrics(hist, bonds, s["test"], s["confinement"])
    from ..frames import fragments, static_final_frame

    static_final_frame(run_dir)            # ParaView: frames.pvd -> frames/final.vtu
    m["fragments"] = int(fragments(len(s["x"]), bonds[["i", "j"]].to_numpy(int), bonds.state.to_numpy() == 0).max() + 1)
    m.update(sample=params["sample_stats"], micro=params["micro"], damping=s["damping"], density_scale=s["density_scale"],
             strain_rate=params["case"]["test"]["strain_rate"], dt=s["dt"], dt_critical=s["dt_critical"],
             dt_safety=s["dt_safety"], particles=len(s["x"]), bonds=len(s["bonds"]["i"]))
    return m
