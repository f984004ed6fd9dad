"""A bare YADE script of the same model as rockdyn's static2d run: same spheres, bonds and engines,
nothing else (no recorders, servo or progress). Used by benchmarks/run.py for the overhead ratio.
Run in a rockdyn run directory:  python3 launch.py /usr/bin/yade -j THREADS bare_static.py STEPS
"""
import json
import math
import sys
import time

from yade import O, utils
from yade.wrapper import (CohFrictMat, ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, InteractionLoop,
                          Ig2_Sphere_Sphere_ScGeom6D, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                          Law2_ScGeom6D_CohFrictPhys_CohesionMoment, NewtonIntegrator)

steps = int(sys.argv[1])
S = json.load(open("params.json"))["setup"]
mat = O.materials.append(CohFrictMat(young=S["contact_young"], poisson=0.25, density=1000.0, frictionAngle=math.radians(30),
                                     isCohesive=True, normalCohesion=1e30, shearCohesion=1e30))
for x, y, r, m in zip(S["x"], S["y"], S["r"], S["mass"]):
    b = utils.sphere((x, y, 0), radius=r, material=mat)
    b.state.blockedDOFs = "zXY"
    b.state.mass = m
    b.state.inertia = (0.5 * m * r * r,) * 3     # a disc, as rockdyn's: without it the sample spins apart
    O.bodies.append(b)
for i in S["top_grip"] + S["bottom_grip"]:
    O.bodies[i].state.blockedDOFs = "xyzXYZ"
for i in S["top_grip"]:
    O.bodies[i].state.vel = (0, 0.5 * S["grip_velocity"], 0)
for i in S["bottom_grip"]:
    O.bodies[i].state.vel = (0, -0.5 * S["grip_velocity"], 0)
O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=S["detect"], label="aabb")]),
             InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=S["detect"], label="ig2")],
                             [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, label="ip2")],
                             [Law2_ScGeom6D_CohFrictPhys_CohesionMoment()]),
             NewtonIntegrator(damping=S["damping"])]
O.dt = 1e-12
O.step()
B = S["bonds"]
index = {(i, j): k for k, (i, j) in enumerate(zip(B["i"], B["j"]))}
for inter in O.interactions:
    k = index.get((min(inter.id1, inter.id2), max(inter.id1, inter.id2)))
    if k is None:
        O.interactions.erase(inter.id1, inter.id2)
        continue
    ph = inter.phys
    ph.kn, ph.ks, ph.normalAdhesion, ph.shearAdhesion = B["kn"][k], B["ks"][k], B["tensile"][k], B["cohesion"][k]
    ph.tangensOfFrictionAngle, ph.fragile, ph.unpMax, ph.unp = B["tan_friction"][k], True, -1.0, inter.geom.penetrationDepth
ip2.setCohesionNow = False
ig2.interactionDetectionFactor = 1.0
aabb.aabbEnlargeFactor = 1.0
O.dt = S["dt"]
start = time.time()
O.run(steps, True)
wall = time.time() - start
print("BARE steps=%d particles=%d wall=%.4f" % (steps, len(S["x"]), wall))
