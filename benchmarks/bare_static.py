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
M = json.load(open("params.json"))["model"]      # rockdyn.model.Model as plain lists
P, B, G = M["particles"], M["bonds"], M["groups"]
mat = O.materials.append(CohFrictMat(young=B["contact_young"], poisson=0.25, density=1000.0, frictionAngle=math.radians(30),
                                     isCohesive=True, normalCohesion=1e30, shearCohesion=1e30))
for (x, y), r, m, inertia in zip(P["positions"], P["radius"], P["mass"], P["inertia"]):
    b = utils.sphere((x, y, 0), radius=r, material=mat)
    b.state.blockedDOFs = P["blocked"]
    b.state.mass = m
    b.state.inertia = (inertia,) * 3     # a disc's: without it the sample spins apart
    O.bodies.append(b)
for grip in (load for load in M["loads"] if load["type"] == "Velocity"):
    for i in grip["ids"]:
        O.bodies[i].state.blockedDOFs = "xyzXYZ"
        O.bodies[i].state.vel = tuple(grip["velocity"]) + (0,)
O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=B["reach"], label="aabb")]),
             InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=B["reach"], label="ig2")],
                             [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, label="ip2")],
                             [Law2_ScGeom6D_CohFrictPhys_CohesionMoment()]),
             NewtonIntegrator(damping=M["run"]["damping"])]
O.dt = 1e-12
O.step()
law = B["law"]
index = {(i, j): k for k, (i, j) in enumerate(B["pairs"])}
for inter in O.interactions:
    k = index.get((min(inter.id1, inter.id2), max(inter.id1, inter.id2)))
    if k is None:
        O.interactions.erase(inter.id1, inter.id2)
        continue
    ph = inter.phys
    ph.kn, ph.ks, ph.normalAdhesion, ph.shearAdhesion = law["kn"][k], law["ks"][k], law["tensile"][k], law["cohesion"][k]
    ph.tangensOfFrictionAngle, ph.fragile, ph.unpMax, ph.unp = law["tan_friction"][k], True, -1.0, inter.geom.penetrationDepth
ip2.setCohesionNow = False
ig2.interactionDetectionFactor = 1.0
aabb.aabbEnlargeFactor = 1.0
O.dt = M["run"]["dt"]
start = time.time()
O.run(steps, True)
wall = time.time() - start
print("BARE steps=%d particles=%d wall=%.4f" % (steps, len(P["radius"]), wall))
