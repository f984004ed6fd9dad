"""rockdyn 1D wave: a bonded particle chain with viscous ends (paper Sec. 5.1-5.2).

Rerun by hand in this folder: the line in command.txt (YADE imported by launch.py)
Reads params.json's model (written by rockdyn), writes histories.csv, final.csv and done.json.
"""
import os
import sys

from yade import O, utils
from yade.wrapper import ForceResetter, NewtonIntegrator, PyRunner

sys.path.insert(0, os.getcwd())   # rdyade.py sits beside this script in the run directory
import rdyade  # noqa: E402

M = rdyade.load_params()["model"]      # rockdyn.model.Model as plain lists
E = M["extra"]                          # dof, spacing, area, gauge_bonds, joint, remote: see rockdyn.cases.wave1d
dof = E["dof"]                          # 0: P wave (axial), 1: S wave (transverse)
radius = M["particles"]["radius"]

# ------------------------------------------------------------------ bodies
bondMat = rdyade.bond_material(M["bonds"]["contact_young"], M["bonds"]["contact_friction_angle"], label="bond")
rdyade.add_model_particles(M, bondMat)   # spheres, I = 2/5 m r^2, moving in the wave's direction only

# ------------------------------------------------------------------ engines
detect = M["bonds"]["reach"]
(source,) = rdyade.records(M, "loads", "ForceTable")
direction = tuple(source["direction"]) + (0.0,)
(recorder,) = rdyade.records(M, "recorders", "Recorder")
dashpots = []
for d in rdyade.records(M, "boundaries", "Dashpot"):
    dashpots += rdyade.lysmer_dashpots(d["ids"], d["coefficient"], [radius[i] for i in d["ids"]])
# avoidGranularRatcheting off: the default scales the relative velocity by (r1+r2)/(r1+r2-pen), which
# softens the shear of a bond across a gap (inclined or S-wave joint); rotations are blocked here, so
# the exact relative velocity is the right one.
O.engines = [ForceResetter()] + rdyade.bonded_interactions(detect, ratcheting=False) + [
    # stress input across the viscous boundary: F = 2 Z A v(t) (Eq. 7), zero after the pulse
    rdyade.pulse_input(source["ids"], source["times"], source["forces"], direction),
] + dashpots + [
    NewtonIntegrator(damping=M["run"]["damping"], gravity=(0, 0, 0)),
    PyRunner(iterPeriod=recorder["every"], command="record()", label="recorder"),
    PyRunner(iterPeriod=200, command="progress()"),
]

# ------------------------------------------------------------------ bonds
# chain neighbours only (strict); a remote bond joins nodes laid apart on purpose (S-wave joint)
B = rdyade.bond_columns(M)
B["remote"] = [k in E["remote"] for k in range(len(B["i"]))]
rdyade.bond_sample(B, strict=True)
O.dt = M["run"]["dt"]

# ------------------------------------------------------------------ histories
area = E["area"]
gauges = [(name, {"node": M["groups"][name][0], "bond": E["gauge_bonds"][name]}) for name in recorder["groups"]]
joint = E["joint"]
hist = {"t": []}
for name, _ in gauges:
    for q in ("v", "strain", "stress"):
        hist["%s_%s" % (name, q)] = []
block = []
if joint:
    for q in ("joint_normal_stress", "joint_shear_stress", "joint_broken", "joint_opening", "block_v"):
        hist[q] = []
    block = [O.bodies[i] for i in M["groups"]["block"]]        # the nodes beyond the joint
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
        hist[name + "_strain"].append((d0 - d1) / E["spacing"])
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


energy_guard = rdyade.EnergyGuard(source["times"][-1])
progress = rdyade.Progress(M["run"]["steps"])

O.run(M["run"]["steps"], True)

rdyade.save_table("histories.csv", hist)
final = {"x": [], "displacement": [], "velocity": []}
for b in O.bodies:
    final["x"].append(b.state.refPos[0])
    final["displacement"].append(b.state.displ()[dof])
    final["velocity"].append(b.state.vel[dof])
rdyade.save_table("final.csv", final)
intact = []
for i, j in zip(B["i"], B["j"]):
    ok = O.interactions.has(i, j) and O.interactions[i, j].isReal and not O.interactions[i, j].phys.cohesionBroken
    intact.append(1.0 if ok else 0.0)
rdyade.save_table("bonds.csv", {"bond": list(range(len(intact))), "intact": intact})
rdyade.finish({"bonds_broken": int(len(intact) - sum(intact))})
