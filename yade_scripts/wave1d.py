"""rockdyn 1D wave: a bonded particle chain with viscous ends (paper Sec. 5.1-5.2).

Rerun by hand in this folder: the line in command.txt (YADE imported by launch.py)
Reads params.json (written by rockdyn), writes histories.csv, final.csv and done.json.
"""
import math
import os
import sys

from yade import O, utils
from yade.wrapper import ForceResetter, NewtonIntegrator, PyRunner

sys.path.insert(0, os.getcwd())   # rdyade.py sits beside this script in the run directory
import rdyade  # noqa: E402

params = rdyade.load_params()
lat = params["lattice"]
dof = lat["dof"]                                   # 0: P wave (axial), 1: S wave (transverse)
blocked = "yzXYZ" if dof == 0 else "xzXYZ"
radius = lat["nodes"]["radius"]

# ------------------------------------------------------------------ bodies
bondMat = rdyade.bond_material(1e9, friction_angle=0.0, label="bond")
nodes = lat["nodes"]
rdyade.add_particles(list(zip(nodes["x"], nodes["y"])), [radius] * len(nodes["x"]), nodes["mass"],
                     [0.4 * m * radius * radius for m in nodes["mass"]], bondMat, blocked=blocked)   # spheres: I = 2/5 m r^2

# ------------------------------------------------------------------ engines
detect = 1.05 / math.cos(math.radians(lat["joint"]["angle"])) if lat["joint"] else 1.05
direction = (1.0, 0.0, 0.0) if dof == 0 else (0.0, 1.0, 0.0)
# avoidGranularRatcheting off: the default scales the relative velocity by (r1+r2)/(r1+r2-pen), which
# softens the shear of a bond across a gap (inclined or S-wave joint); rotations are blocked here, so
# the exact relative velocity is the right one.
O.engines = [ForceResetter()] + rdyade.bonded_interactions(detect, ratcheting=False) + [
    # stress input across the viscous boundary: F = 2 Z A v(t) (Eq. 7), zero after the pulse
    rdyade.pulse_input([lat["input"]["node"]], lat["input"]["times"], lat["input"]["forces"], direction),
] + rdyade.lysmer_dashpots([d["node"] for d in lat["dashpots"]], [d["impedance"] for d in lat["dashpots"]],
                           [radius] * len(lat["dashpots"])) + [
    NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
    PyRunner(iterPeriod=lat["record_every"], command="record()", label="recorder"),
    PyRunner(iterPeriod=200, command="progress()"),
]

# ------------------------------------------------------------------ bonds
# chain neighbours only (strict); a remote bond joins nodes laid apart on purpose (S-wave joint)
columns = ("i", "j", "kn", "ks", "tensile", "cohesion", "tan_friction", "fragile", "remote")
rdyade.bond_sample({c: [b.get(c, False) for b in lat["bonds"]] for c in columns}, strict=True)
O.dt = lat["dt"]

# ------------------------------------------------------------------ histories
area = lat["area"]
gauges = sorted(lat["gauges"].items())
joint = lat["joint"]
hist = {"t": []}
for name, _ in gauges:
    for q in ("v", "strain", "stress"):
        hist["%s_%s" % (name, q)] = []
block = []
if joint:
    for q in ("joint_normal_stress", "joint_shear_stress", "joint_broken", "joint_opening", "block_v"):
        hist[q] = []
    block = [b for b in O.bodies if b.id > joint["bond"]]        # the nodes beyond the joint
    block_mass = sum(b.state.mass for b in block)
hist["end_v"] = []


def bond_stress(i, j):
    """Stress (Pa) carried by bond i-j in the free direction, compression (P) / incident sense (S) positive."""
    inter = O.interactions[i, j] if O.interactions.has(i, j) else None
    if inter is None or not inter.isReal:
        return 0.0
    f = inter.phys.normalForce + inter.phys.shearForce   # force on id2
    sign = 1.0 if inter.id2 == j else -1.0
    return sign * f[dof] / area


def record():
    hist["t"].append(O.time)
    for name, g in gauges:
        node, k = g["node"], g["bond"]
        hist[name + "_v"].append(O.bodies[node].state.vel[dof])
        d0 = O.bodies[k].state.displ()[dof]
        d1 = O.bodies[k + 1].state.displ()[dof]
        hist[name + "_strain"].append((d0 - d1) / lat["spacing"])
        hist[name + "_stress"].append(bond_stress(k, k + 1))
    if joint:
        k = joint["bond"]
        n = joint["normal"]
        inter = O.interactions[k, k + 1] if O.interactions.has(k, k + 1) else None
        alive = inter is not None and inter.isReal
        fn = inter.phys.normalForce.dot(inter.geom.normal) if alive else 0.0   # compression positive
        fs = inter.phys.shearForce.norm() if alive else 0.0
        hist["joint_normal_stress"].append(fn / joint["area"])
        hist["joint_shear_stress"].append(fs / joint["area"])
        hist["joint_broken"].append(0.0 if alive and not inter.phys.cohesionBroken else 1.0)
        du = O.bodies[k + 1].state.displ() - O.bodies[k].state.displ()
        hist["joint_opening"].append(du[0] * n[0] + du[1] * n[1])
        hist["block_v"].append(sum(b.state.mass * b.state.vel[dof] for b in block) / block_mass)
    hist["end_v"].append(O.bodies[len(O.bodies) - 1].state.vel[dof])
    rdyade.check_finite([hist["end_v"][-1]] + [hist[name + "_v"][-1] for name, _ in gauges], "gauge velocity")
    energy_guard(utils.kineticEnergy())


energy_guard = rdyade.EnergyGuard(lat["input"]["times"][-1])
progress = rdyade.Progress(lat["steps"])

O.run(lat["steps"], True)

rdyade.save_table("histories.csv", hist)
final = {"x": [], "displacement": [], "velocity": []}
for b in O.bodies:
    final["x"].append(b.state.refPos[0])
    final["displacement"].append(b.state.displ()[dof])
    final["velocity"].append(b.state.vel[dof])
rdyade.save_table("final.csv", final)
intact = []
for bond in lat["bonds"]:
    i, j = bond["i"], bond["j"]
    ok = O.interactions.has(i, j) and O.interactions[i, j].isReal and not O.interactions[i, j].phys.cohesionBroken
    intact.append(1.0 if ok else 0.0)
rdyade.save_table("bonds.csv", {"bond": list(range(len(intact))), "intact": intact})
rdyade.finish({"bonds_broken": int(len(intact) - sum(intact))})
