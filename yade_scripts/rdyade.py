"""Helpers shared by rockdyn's YADE scripts. Runs inside YADE's Python: yade, numpy, stdlib only.

The run directory holds params.json (read here), the case script, this file, histories and,
written last, done.json. A run that dies leaves no done.json, so it never looks complete.
The pieces a script assembles (from params.json's "model", rockdyn.model): bond_material, add_particles
(add_model_particles), bond_columns, records, bonded_interactions, pulse_input,
lysmer_dashpots, bond_sample; BondLedger (which bonds broke, how and when); recorders particle_state,
slab_velocity, love_stress, particle_moments, save_table; guards check_finite, EnergyGuard; Progress; stop_after_step;
finish.
"""
import json
import math
import os
import sys
import time

from yade import O, utils
from yade.wrapper import (CohFrictMat, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Wall_Aabb, InteractionLoop,
                          Ig2_Sphere_Sphere_ScGeom6D, Ig2_Wall_Sphere_ScGeom, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                          Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom6D_CohFrictPhys_CohesionMoment,
                          Law2_ScGeom_FrictPhys_CundallStrack, InterpolatingDirectedForceEngine, LinearDragEngine)
import yade.config

START = time.time()


def run_dir():
    """The run directory: argv[1] if given, else the current directory."""
    return os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.getcwd()


def load_params():
    with open(os.path.join(run_dir(), "params.json")) as fh:
        return json.load(fh)


def write_atomic(name, text):
    """Write a file in the run directory via a temporary name, so it is whole or absent."""
    path = os.path.join(run_dir(), name)
    with open(path + ".part", "w") as fh:
        fh.write(text)
    os.replace(path + ".part", path)


def save_table(name, columns):
    """Save equal-length columns {name: list} as CSV with a header line."""
    keys = list(columns)
    n = len(columns[keys[0]]) if keys else 0
    uneven = {k: len(columns[k]) for k in keys if len(columns[k]) != n}
    if uneven:
        raise RuntimeError("%s: columns of unequal length (%s has %d rows, %s)" % (name, keys[0], n, uneven))
    lines = [",".join(keys)]
    for r in range(n):
        lines.append(",".join(repr(float(columns[k][r])) for k in keys))
    write_atomic(name, "\n".join(lines) + "\n")


def stop_after_step():
    """Stop the loop at the end of the present step, from an engine inside it (a PyRunner).

    Pausing there (O.pause) clears YADE's looping flag at once, so O.run(..., True) returns to the script while the
    loop thread still runs the step's remaining engines (a recorder among them): the script and the loop then
    record at the same time. YADE's stopAtIter is tested after the whole step (SimulationFlow::singleAction),
    and the flag is cleared only then."""
    O.stopAtIter = O.iter + 1


class Progress:
    """Prints iteration, simulated time, percent and ETA every `period` seconds of wall time."""

    def __init__(self, total_steps, period=5.0):
        self.total = max(1, int(total_steps))
        self.period = period
        self.last = 0.0
        self.first_iter = O.iter

    def __call__(self):
        now = time.time()
        if now - self.last < self.period and O.iter < self.total:
            return
        self.last = now
        done = max(0, O.iter - self.first_iter)
        frac = min(1.0, done / self.total)
        wall = now - START
        eta = wall * (1 - frac) / frac if frac > 0 else float("nan")
        print("rockdyn-progress iter=%d time=%.6g s done=%.1f%% eta=%.0f s" % (O.iter, O.time, 100 * frac, eta), flush=True)


def check_finite(values, what):
    """Stop the run (no done.json) when a recorded value is NaN or infinite: a numerical blow-up."""
    for v in values:
        if not math.isfinite(v):
            raise RuntimeError("numerical blow-up: %s is %r at iter %d, time %g s" % (what, v, O.iter, O.time))


class EnergyGuard:
    """Stop the run (no done.json) when the kinetic energy grows without input: once the input is over
    (time > input_end, s) the energy of an undamped or viscous-bounded body can only stay or fall, so
    more than `factor` times the largest energy seen while the input lasted is a numerical blow-up."""

    def __init__(self, input_end, factor=10.0):
        self.input_end, self.factor, self.peak = input_end, factor, 0.0

    def __call__(self, ke):
        if O.time <= self.input_end:
            self.peak = max(self.peak, ke)
        elif self.peak > 0 and ke > self.factor * self.peak:
            raise RuntimeError("numerical blow-up: kinetic energy %.4g J at time %g s is %.1f times its peak while the "
                               "input lasted (%.4g J), with no input since %g s" % (ke, O.time, ke / self.peak, self.peak, self.input_end))


def finish(extra=None):
    """Write done.json last: YADE version, steps, simulated time, wall time."""
    info = {"yade_version": yade.config.version, "steps": O.iter, "simulated_time": O.time,
            "wall_time": time.time() - START, "threads": int(os.environ.get("OMP_NUM_THREADS", "0") or 0)}
    info.update(extra or {})
    write_atomic("done.json", json.dumps(info, indent=2))
    print("rockdyn-done steps=%d time=%.6g s wall=%.2f s" % (O.iter, O.time, info["wall_time"]), flush=True)


# ------------------------------------------------------------------ pieces a rockdyn YADE script assembles
def bond_material(young, friction_angle=30.0, label="rock"):
    """The material every bonded particle shares (Pa, degrees): each bond's stiffness and strengths are set
    after the bonds form (bond_sample), so it only has to let every neighbour pair bond on the first step
    (huge cohesion); its friction acts in contacts that were never bonded. Returns its id."""
    return O.materials.append(CohFrictMat(young=young, poisson=0.25, density=1000.0, frictionAngle=math.radians(friction_angle),
                                          isCohesive=True, normalCohesion=1e30, shearCohesion=1e30,
                                          momentRotationLaw=False, label=label))


def add_particles(positions, radius, mass, inertia, material, blocked="zXY", z=0.0):
    """Spheres at `positions` ((x, y) at height z, or (x, y, z); m) of radii (m), masses (kg) and moments of
    inertia (kg m^2, the same on every axis) set by hand. blockedDOFs 'zXY': in-plane motion and spin only.
    Returns their ids."""
    ids = []
    for p, ri, mi, ii in zip(positions, radius, mass, inertia):
        b = utils.sphere((p[0], p[1], p[2] if len(p) > 2 else z), radius=ri, material=material)
        b.state.blockedDOFs = blocked
        b.state.mass = mi
        b.state.inertia = (ii,) * 3
        ids.append(O.bodies.append(b))
    return ids


def add_model_particles(model, material, z=0.0):
    """The model's particles (params.json "model"), at height z when 2D. Returns their ids."""
    P = model["particles"]
    return add_particles(P["positions"], P["radius"], P["mass"], P["inertia"], material, blocked=P["blocked"], z=z)


def records(model, part, type_):
    """The model's records of a type (e.g. "Dashpot") among its loads, boundaries or recorders (`part`)."""
    return [r for r in model[part] if r["type"] == type_]


def bond_columns(model):
    """The model's bonds as the columns bond_sample reads: i, j, joint and the bond law's parameters."""
    Bm = model["bonds"]
    B = {"i": [p[0] for p in Bm["pairs"]], "j": [p[1] for p in Bm["pairs"]], "joint": Bm["joint"]}
    B.update(Bm["law"])
    return B


def bonded_interactions(detect, ratcheting=True, walls=False):
    """Collider and interaction loop of a bonded assembly (CohFrictMat bonds, frictional contacts after
    they break), with the labels bond_sample needs (aabb, ig2, ip2) and `law`. `detect`: the enlarged
    detection factor of the bonding step; `walls`: frictionless walls too."""
    bounds = [Bo1_Sphere_Aabb(aabbEnlargeFactor=detect, label="aabb")]
    geoms = [Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=detect, avoidGranularRatcheting=ratcheting, label="ig2")]
    physs = [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, label="ip2")]
    laws = [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(label="law")]
    if walls:
        bounds.append(Bo1_Wall_Aabb())
        geoms.append(Ig2_Wall_Sphere_ScGeom())
        physs.append(Ip2_FrictMat_FrictMat_FrictPhys())
        laws.append(Law2_ScGeom_FrictPhys_CundallStrack())
    return [InsertionSortCollider(bounds), InteractionLoop(geoms, physs, laws)]


def pulse_input(ids, times, forces, direction, label="source"):
    """The stress input across a viscous boundary, F = 2 Z A v(t) (Eq. 7), tabulated (times s, forces N per
    particle of `ids`) and held at its last value (zero) after the table ends."""
    return InterpolatingDirectedForceEngine(ids=list(ids), times=list(times), magnitudes=list(forces),
                                            direction=direction, label=label)


def lysmer_dashpots(ids, impedance, radii):
    """Lysmer dashpots, one per particle: LinearDragEngine's force is -6 pi nu r v, so nu = c / (6 pi r)
    gives particle i the damping coefficient c_i = impedance[i] (N s/m, its share of Z A)."""
    return [LinearDragEngine(ids=[i], nu=c / (6 * math.pi * r)) for i, c, r in zip(ids, impedance, radii)]


def bond_sample(B, skip=(), strict=False):
    """Make the bonds of a bonded-particle model in one step at a tiny time step, then set each bond's
    stiffness and strengths (B: lists i, j, kn, ks, tensile, cohesion, tan_friction; optional fragile
    (default brittle), rupture (m of plastic elongation at which a plastic bond parts; default never) and
    remote: pairs laid apart on purpose, bonded by hand first).

    Needs labelled engines ip2 (setCohesionNow=True), ig2 and aabb with equal, enlarged detection
    factors; pairs that touched but are not in B are erased (`strict`: refused); bonds start force-free
    (unp = pen). Resets the factors to 1 and returns the number of bonds made.
    """
    import builtins
    index = {(i, j): k for k, (i, j) in enumerate(zip(B["i"], B["j"]))}
    for k in [k for k, remote in enumerate(B.get("remote", ())) if remote]:
        utils.createInteraction(B["i"][k], B["j"][k])
    O.dt = 1e-12
    O.step()
    made = 0
    for inter in O.interactions:
        if inter.id1 in skip or inter.id2 in skip:
            continue
        k = index.get((min(inter.id1, inter.id2), max(inter.id1, inter.id2)))
        if k is None:                  # a neighbour pair beyond the bond gap: no bond
            if strict:
                raise RuntimeError("unexpected interaction %s: only the listed pairs may bond" % ((inter.id1, inter.id2),))
            O.interactions.erase(inter.id1, inter.id2)
            continue
        ph = inter.phys
        ph.kn, ph.ks = B["kn"][k], B["ks"][k]
        ph.normalAdhesion, ph.shearAdhesion = B["tensile"][k], B["cohesion"][k]
        ph.tangensOfFrictionAngle = B["tan_friction"][k]
        ph.fragile = B["fragile"][k] if "fragile" in B else True   # brittle: cohesion and tension lost at strength
        ph.unp = inter.geom.penetrationDepth
        # a plastic bond parts when its plastic elongation p passes B["rupture"] (m; inf or absent: never). The law
        # erases it when -unp > unpMax, and unp = unp0 - p: so unpMax = rupture - unp0 (-1: no limit)
        rupture = B["rupture"][k] if "rupture" in B else math.inf
        ph.unpMax = -1.0 if math.isinf(rupture) else max(0.0, rupture - ph.unp)
        made += 1
    if made != len(B["i"]):
        raise RuntimeError("made %d bonds, expected %d (raise the detection factor)" % (made, len(B["i"])))
    builtins.ip2.setCohesionNow = False
    builtins.ig2.interactionDetectionFactor = 1.0
    builtins.aabb.aabbEnlargeFactor = 1.0
    return made


def particle_state(ids):
    """Positions (m) and velocities (m/s) of the bodies `ids`, as columns x, y, vx, vy."""
    states = [O.bodies[k].state for k in ids]
    return {"x": [st.pos[0] for st in states], "y": [st.pos[1] for st in states],
            "vx": [st.vel[0] for st in states], "vy": [st.vel[1] for st in states]}


def slab_velocity(ids):
    """Mass-weighted mean velocity (vx, vy) of particles `ids` (m/s)."""
    m = sum(O.bodies[i].state.mass for i in ids)
    vx = sum(O.bodies[i].state.mass * O.bodies[i].state.vel[0] for i in ids) / m
    vy = sum(O.bodies[i].state.mass * O.bodies[i].state.vel[1] for i in ids) / m
    return vx, vy


class BondLedger:
    """Which bonds broke, when and how, kept as they break (B: bond_columns).

    Law2_ScGeom6D_CohFrictPhys_CohesionMoment erases a bond failing in tension; one failing in shear loses
    cohesion (cohesionBroken) and stays as a frictional contact until it is pulled apart, then it is erased
    too. So: in contact without cohesion, or erased but unable to fail in tension (infinite strength): shear;
    erased: tension. `scan` is skipped when the real-interaction count and the law's plastic dissipation
    (C++ sums; needs law.traceEnergy) are those of the last scan: no bond was erased or slipped since.
    `state` per bond: 0 intact, 1 broken in tension, 2 in shear; `time` (s) and `stage` of the break;
    `broken[mode, joint]` the running counts. Bodies in `gone` (erased on purpose) break no bond.
    """

    def __init__(self, B, law):
        self.B, self.law = B, law
        self.index = {(i, j): k for k, (i, j) in enumerate(zip(B["i"], B["j"]))}
        self.bond_iter = O.iter - 1              # the bonding step: a contact made real later is not a bond
        self.state = [0] * len(B["i"])
        self.time = [0.0] * len(B["i"])
        self.stage = [0] * len(B["i"])
        self.broken = {(mode, jt): 0 for mode in (1, 2) for jt in (0, 1)}
        self.seen = (-1, -1.0)
        self.current_stage = 0
        law.traceEnergy = True                   # the law sums its plastic slip (J) in C++; no other effect

    def retire(self, gone):
        """Mark the bonds of erased bodies `gone` (a set of ids) as removed (-1): not broken."""
        for k, (i, j) in enumerate(zip(self.B["i"], self.B["j"])):
            if i in gone or j in gone:
                self.state[k] = -1

    def scan(self):
        real, slip = O.interactions.countReal(), self.law.plasticDissipation()
        if (real, slip) == self.seen:
            return
        self.seen = (real, slip)
        found = [0] * len(self.state)            # 1: bonded, 2: lost cohesion, still in contact (0: erased)
        for inter in O.interactions:             # one pass over the real interactions: bonds, contacts, walls
            k = self.index.get((min(inter.id1, inter.id2), max(inter.id1, inter.id2)))
            if k is None or self.state[k] or inter.iterMadeReal > self.bond_iter:   # made later: a new contact
                continue
            found[k] = 2 if inter.phys.cohesionBroken else 1
        for k, f in enumerate(found):
            if f != 1 and not self.state[k]:
                self.state[k] = 2 if f == 2 or math.isinf(self.B["tensile"][k]) else 1
                self.time[k] = O.time
                self.stage[k] = self.current_stage
                self.broken[self.state[k], 1 if self.B["joint"][k] else 0] += 1

    def intact(self):
        """1 for each bond still intact, else 0 (for frames)."""
        return [1 if s == 0 else 0 for s in self.state]


def love_stress(ids, volume):
    """Mean stress (Pa, compression positive: sxx, syy, sxy) of particles `ids` of summed bulk `volume` (m^3),
    Love-Weber: -(1/V) sum over their contacts of f_p (x) (x_c - x_p), f_p the force on particle p."""
    sxx = syy = sxy = 0.0
    for p in ids:
        xp = O.bodies[p].state.pos
        for inter in O.interactions.withBody(p):
            if not inter.isReal:
                continue
            f = inter.phys.normalForce + inter.phys.shearForce       # on id2
            if inter.id1 == p:
                f = -f
            arm = inter.geom.contactPoint - xp
            sxx -= f[0] * arm[0]
            syy -= f[1] * arm[1]
            sxy -= 0.5 * (f[0] * arm[1] + f[1] * arm[0])
    return sxx / volume, syy / volume, sxy / volume


def particle_moments(n):
    """Per particle 0..n-1 (erased: 0) the stress moment S_p = -sum f_p (x) (x_c - x_p) (N m), columns
    mxx, myy, mxy: the Love-Weber stress of particle p is S_p over its bulk volume."""
    out = {"mxx": [0.0] * n, "myy": [0.0] * n, "mxy": [0.0] * n}
    for inter in O.interactions:
        if not inter.isReal:
            continue
        f = inter.phys.normalForce + inter.phys.shearForce          # on id2; -f on id1
        c = inter.geom.contactPoint
        for p, sign in ((inter.id1, -1.0), (inter.id2, 1.0)):
            if p >= n:
                continue
            arm = c - O.bodies[p].state.pos
            out["mxx"][p] -= sign * f[0] * arm[0]
            out["myy"][p] -= sign * f[1] * arm[1]
            out["mxy"][p] -= sign * 0.5 * (f[0] * arm[1] + f[1] * arm[0])
    return out


# ------------------------------------------------------------------ ground support in a drift (issue 23)
class Grout:
    """Grout (or a friction anchor) between bolt nodes and rock particles, a force element: per link a spring k (N/m)
    from the node to the particle's centre that slips at `strength` (N), in the plane and in any direction (kinematic
    slip, return mapping), forces at the centres (no torque). Not a bond: YADE 2023.02a's CohFrictPhys law cancels a
    bond's tension while it slides in shear, so a grout link slipping at an angle to its own axis would have its pull
    switched off and on from step to step. `apply` every step between the interaction loop and the integrator."""

    def __init__(self, nodes, rocks, stiffness, strength):
        self.nodes, self.rocks, self.k, self.strength = list(nodes), list(rocks), list(stiffness), list(strength)
        n = len(self.nodes)
        self.rest = [(0.0, 0.0)] * n          # node - rock at installation (m)
        self.slip = [[0.0, 0.0] for _ in range(n)]
        self.force = [(0.0, 0.0)] * n         # on the node (N)
        self.dissipated = [0.0] * n           # J

    @classmethod
    def of(cls, B, links):
        """The grout links `links` (indices) of bond columns B: node i, rock j, stiffness kn, slip strength cohesion."""
        return cls([B["i"][k] for k in links], [B["j"][k] for k in links], [B["kn"][k] for k in links],
                   [B["cohesion"][k] for k in links])

    def start(self):
        """The links made at the present positions, force-free."""
        for q, (i, j) in enumerate(zip(self.nodes, self.rocks)):
            a, b = O.bodies[i].state.pos, O.bodies[j].state.pos
            self.rest[q] = (a[0] - b[0], a[1] - b[1])

    def apply(self):
        forces = O.forces
        for q, (i, j) in enumerate(zip(self.nodes, self.rocks)):
            a, b = O.bodies[i].state.pos, O.bodies[j].state.pos
            r0, up, k = self.rest[q], self.slip[q], self.k[q]
            ex, ey = a[0] - b[0] - r0[0] - up[0], a[1] - b[1] - r0[1] - up[1]     # elastic part of the relative move
            f = k * math.sqrt(ex * ex + ey * ey)
            if f > self.strength[q]:                                             # slip: back onto the strength
                scale = self.strength[q] / f
                dx, dy = (1 - scale) * ex, (1 - scale) * ey
                up[0] += dx
                up[1] += dy
                self.dissipated[q] += self.strength[q] * math.sqrt(dx * dx + dy * dy)
                ex, ey = scale * ex, scale * ey
            fx, fy = -k * ex, -k * ey
            self.force[q] = (fx, fy)
            forces.addF(i, (fx, fy, 0.0))
            forces.addF(j, (-fx, -fy, 0.0))

    def energy(self, q):
        """Energy (J) link q holds and has dissipated."""
        fx, fy = self.force[q]
        return 0.5 * (fx * fx + fy * fy) / self.k[q] + self.dissipated[q]


class Support:
    """Bolts and mesh (or shotcrete) of a drift (params.json model.extra.support: rockdyn.cases._drift_support.layout), in YADE's
    CohFrictPhys law like the rock. The nodes are added after the rock (ids n_rock..) inert: parked beside the
    domain, no contact (mask 0), fixed. `install` moves each with the rock particle it follows since the start,
    clears the heads and mesh nodes off the rock along the wall's inward normal, frees them in the plane (no spin),
    lets the heads and mesh touch the rock (mask 3; bolt nodes mask 2: they touch no rock, the grout holds them) and
    makes the bonds (force-free, or at the bolt's pretension) and the grout (Grout, applied every step from then on)
    there. `sample` (every few steps) keeps each element's energy (elastic held plus plastic work, exact for its law)
    and peak tension."""

    BOLT_NODE = 0
    BAR, GROUT, MESH = 0, 1, 2              # bond kinds (3 shotcrete, 4 its adhesion to the rock: bonds like the mesh's)

    def __init__(self, spec, n_rock, friction_angle, park):
        self.spec, self.n_rock = spec, n_rock
        nodes = spec["nodes"]
        mat = bond_material(spec["contact_young"], friction_angle, label="support")
        inertia = [0.5 * m * r * r for m, r in zip(nodes["mass"], nodes["radius"])]
        # parked `park` metres along -x until installed: YADE's collider makes a contact only when two bounds come to
        # overlap, so a node switched on where it already overlaps the rock would never touch it; moved in, it does
        parked = [(x - park, y) for x, y in nodes["positions"]]
        self.ids = add_particles(parked, nodes["radius"], nodes["mass"], inertia, mat, blocked="xyzXYZ")
        if self.ids[0] != n_rock:
            raise RuntimeError("support nodes start at id %d, expected %d" % (self.ids[0], n_rock))
        for i in self.ids:
            O.bodies[i].mask = 0
        B = spec["bonds"]
        self.pairs = list(zip(B["i"], B["j"]))
        n = len(self.pairs)
        self.grouted = [k for k in range(n) if B["kind"][k] == self.GROUT]       # force elements, not bonds
        self.grout = Grout.of(B, self.grouted)
        self.work, self.peak, self.plastic = [0.0] * n, [0.0] * n, [0.0] * n      # energy (J), N, m
        self.state, self.time = [0] * n, [0.0] * n
        self.unp0 = [0.0] * n
        self.installed = False
        self.hist = {"t": []}
        for k in range(len(spec["bolts"])):
            self.hist["bolt%d_force" % k], self.hist["bolt%d_u" % k] = [], []
        self.hist["mesh_tension_max"] = []

    def _clear(self, pos, normal, radius, rock):
        """pos moved along `normal` until the disc of `radius` overlaps no rock particle (x, y, r of `rock`)."""
        for _ in range(20):
            t_max = 0.0
            for x, y, r in rock:
                dx, dy = pos[0] - x, pos[1] - y
                gap = r + radius
                if dx * dx + dy * dy >= gap * gap:
                    continue
                b = dx * normal[0] + dy * normal[1]            # |d + t n| = gap: t = -b + sqrt(b^2 - |d|^2 + gap^2)
                t_max = max(t_max, -b + math.sqrt(b * b - (dx * dx + dy * dy) + gap * gap))
            if t_max <= 0.0:
                return pos
            pos = (pos[0] + (t_max + 1e-6 * radius) * normal[0], pos[1] + (t_max + 1e-6 * radius) * normal[1])
        return pos

    def install(self, x0):
        """Install at the present state (x0: the rock's initial positions)."""
        nodes, B = self.spec["nodes"], self.spec["bonds"]
        reach = 2 * max(nodes["radius"]) + 0.5
        planned = []
        for k, i in enumerate(self.ids):
            f = nodes["follows"][k]
            fp = O.bodies[f].state.pos
            planned.append((nodes["positions"][k][0] + fp[0] - x0[f][0], nodes["positions"][k][1] + fp[1] - x0[f][1]))
        touching = [k for k in range(len(self.ids)) if nodes["kind"][k] != self.BOLT_NODE]
        lo_x = min(planned[k][0] for k in touching) - reach
        hi_x = max(planned[k][0] for k in touching) + reach
        lo_y = min(planned[k][1] for k in touching) - reach
        hi_y = max(planned[k][1] for k in touching) + reach
        rock = [(b.state.pos[0], b.state.pos[1], b.shape.radius) for b in O.bodies
                if b is not None and b.id < self.n_rock and lo_x < b.state.pos[0] < hi_x and lo_y < b.state.pos[1] < hi_y]
        for k, i in enumerate(self.ids):
            pos = planned[k]
            if nodes["kind"][k] != self.BOLT_NODE:
                near = [q for q in rock if abs(q[0] - pos[0]) < reach and abs(q[1] - pos[1]) < reach]
                pos = self._clear(pos, nodes["normal"][k], nodes["radius"][k], near)
            b = O.bodies[i]
            b.state.pos = (pos[0], pos[1], b.state.pos[2])
            b.state.vel, b.state.angVel = (0, 0, 0), (0, 0, 0)
            b.state.blockedDOFs = "zXYZ"
            b.mask = 2 if nodes["kind"][k] == self.BOLT_NODE else 3
        for k, (i, j) in enumerate(self.pairs):
            if B["kind"][k] == self.GROUT:
                continue
            inter = utils.createInteraction(i, j)
            ph, d = inter.phys, (O.bodies[j].state.pos - O.bodies[i].state.pos).norm()
            rsum = O.bodies[i].shape.radius + O.bodies[j].shape.radius
            ph.cohesionBroken = False
            ph.kn = B["ea"][k] / d if B["ea"][k] > 0 else B["kn"][k]
            # Ig2's anti-ratcheting scales a bond's shear increment by (r1 + r2) / d: a bar segment (its nodes never
            # spin) gets ks d / (r1 + r2) to act as ks
            ph.ks = B["ks"][k] * d / rsum
            ph.normalAdhesion, ph.shearAdhesion = B["tensile"][k], B["cohesion"][k]
            ph.tangensOfFrictionAngle = B["tan_friction"][k]
            ph.fragile = bool(B["fragile"][k])
            # force-free at installation, or pulling `pretension` (N): Fn = kn (pen - unp) = -pretension
            ph.unp = inter.geom.penetrationDepth + B["pretension"][k] / ph.kn
            ph.unpMax = -1.0 if math.isinf(B["rupture"][k]) else max(0.0, B["rupture"][k] - ph.unp)
            self.unp0[k] = ph.unp
        self.grout.start()
        for bolt in self.spec["bolts"]:
            bolt["along0"] = self._along(bolt)
        self.installed = True

    def _along(self, bolt):
        """Distance (m) from the plate to the toe along the bolt's axis."""
        h, toe, ax = O.bodies[bolt["head"]].state.pos, O.bodies[bolt["toe"]].state.pos, bolt["axis"]
        return (toe[0] - h[0]) * ax[0] + (toe[1] - h[1]) * ax[1]

    def _tension(self, inter):
        return -inter.phys.normalForce.dot(inter.geom.normal)

    def sample(self):
        """Every few steps once installed: each bond's energy, peak tension, plastic elongation and state. The energy
        is the bond's state, exact for its law: 0.5 Fn^2 / kn + 0.5 Fs^2 / ks held, plus the plastic work tensile x
        plastic elongation (its pull is the tensile strength while it flows); a bond that parted keeps the plastic
        work and gives its elastic energy back. Grout: Grout.energy."""
        if not self.installed:
            return
        B = self.spec["bonds"]
        for q, k in enumerate(self.grouted):
            fx, fy = self.grout.force[q]
            self.peak[k] = max(self.peak[k], math.sqrt(fx * fx + fy * fy))
            self.work[k] = self.grout.energy(q)
        for k, (i, j) in enumerate(self.pairs):
            if self.state[k] or B["kind"][k] == self.GROUT:
                continue
            inter = O.interactions[i, j] if O.interactions.has(i, j) else None
            if inter is None or not inter.isReal:
                self.work[k] = B["tensile"][k] * self.plastic[k] if self.plastic[k] > 0 else 0.0
                self.state[k], self.time[k] = 1, O.time
                continue
            ph = inter.phys
            fn, fs = ph.normalForce.dot(inter.geom.normal), ph.shearForce.norm()
            self.plastic[k] = max(0.0, self.unp0[k] - ph.unp)
            self.peak[k] = max(self.peak[k], -fn)
            self.work[k] = 0.5 * fn * fn / ph.kn + (0.5 * fs * fs / ph.ks if ph.ks > 0 else 0.0) + \
                (B["tensile"][k] * self.plastic[k] if self.plastic[k] > 0 else 0.0)

    def dissipated(self):
        """Energy (J) the support's plastic flow took (bars, sliders: tensile x plastic elongation) and its grout holds
        and slipped away (Grout.energy): what the law's elastic energy leaves out."""
        if not self.installed:
            return 0.0
        self.sample()
        B = self.spec["bonds"]
        flow = sum(B["tensile"][k] * self.plastic[k] for k in range(len(self.pairs))
                   if B["kind"][k] != self.GROUT and self.plastic[k] > 0)
        return flow + sum(self.grout.energy(q) for q in range(len(self.grouted)))

    def snapshot(self):
        """The work tallies as the static stage leaves them (what the wave then adds is its demand)."""
        self.sample()
        self.work_static = list(self.work)

    def record(self, t):
        """The load-displacement of every bolt (its largest bar tension, N; the plate's travel from the toe along
        the bolt, m) and the mesh's largest tension (N)."""
        if not self.installed:
            return
        B = self.spec["bonds"]
        force = [0.0] * len(self.spec["bolts"])
        mesh = 0.0
        for k, (i, j) in enumerate(self.pairs):
            if B["kind"][k] == self.GROUT or self.state[k] or not O.interactions.has(i, j):
                continue
            inter = O.interactions[i, j]
            if not inter.isReal:
                continue
            if B["kind"][k] == self.BAR:
                force[B["bolt"][k]] = max(force[B["bolt"][k]], self._tension(inter))
            elif B["kind"][k] == self.MESH:
                mesh = max(mesh, self._tension(inter))
        self.hist["t"].append(t)
        for q, bolt in enumerate(self.spec["bolts"]):
            self.hist["bolt%d_force" % q].append(force[q])
            self.hist["bolt%d_u" % q].append(self._along(bolt) - bolt["along0"])
        self.hist["mesh_tension_max"].append(mesh)

    def frame(self, tag):
        """frames_raw/<tag>-support.csv (nodes: x, y, vx, vy) and <tag>-support-bonds.csv (state, tension, plastic
        elongation per support bond) for ParaView."""
        self.sample()
        save_table("frames_raw/%s-support.csv" % tag, particle_state(self.ids))
        tension = []
        for k, (i, j) in enumerate(self.pairs):
            inter = O.interactions[i, j] if not self.state[k] and O.interactions.has(i, j) else None
            if self.spec["bonds"]["kind"][k] == self.GROUT:
                q = self.grouted.index(k)
                tension.append(math.sqrt(self.grout.force[q][0] ** 2 + self.grout.force[q][1] ** 2))
            else:
                tension.append(self._tension(inter) if inter is not None and inter.isReal else 0.0)
        save_table("frames_raw/%s-support-bonds.csv" % tag, {"state": self.state, "tension": tension, "plastic": self.plastic})

    def save(self):
        """support_bonds.csv, support_nodes.csv and support_histories.csv."""
        B = self.spec["bonds"]
        save_table("support_bonds.csv", {"i": B["i"], "j": B["j"], "kind": B["kind"], "bolt": B["bolt"],
                                         "state": self.state, "time": self.time, "peak_tension": self.peak,
                                         "plastic": self.plastic, "work": self.work,
                                         "work_static": getattr(self, "work_static", self.work)})
        cols = particle_state(self.ids)
        cols.update(kind=self.spec["nodes"]["kind"], bolt=self.spec["nodes"]["bolt"], r=self.spec["nodes"]["radius"])
        save_table("support_nodes.csv", cols)
        save_table("support_histories.csv", self.hist)
