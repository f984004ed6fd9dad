"""rockdyn 2D drift: an opening in the Voronoi rock under in-situ stress, struck by a plane seismic wave.

Stages: (1) in-situ: boundary forces ramped to the in-situ stress (or, from the affine start, on at once after one
step of the in-situ strains' velocity field), local damping, to equilibrium; (2) excavation:
the opening's particles erased, their forces on the wall relaxed to zero over relax_steps, to equilibrium;
(2b) support, if the case has bolts: installed force-free at the rock's present state, then to equilibrium again;
(3) dynamic: free-field viscous boundaries (Lysmer dashpots, normal and shear, holding the static forces; the
plane wave's stress input on the source side, Eq. 7, and its free field along the sides; with far-field springs,
a viscous-spring boundary), damping pi D.
Rerun by hand in this folder: the line in command.txt (YADE imported by launch.py)
Reads params.json, writes static.csv, histories.csv, frames_raw/*.csv, final.csv, bonds.csv, with support
support_bonds.csv, support_nodes.csv and support_histories.csv, and, last, done.json.
"""
import math
import os
import sys
import time

import numpy as np

from yade import O, utils
from yade.wrapper import ForceResetter, NewtonIntegrator, PyRunner

sys.path.insert(0, os.getcwd())   # rdyade.py sits beside this script in the run directory
import rdyade  # noqa: E402

M = rdyade.load_params()["model"]      # rockdyn.model.Model as plain lists
N = len(M["particles"]["radius"])
radius = M["particles"]["radius"]
G = M["groups"]
E = M["extra"]
S = E["stages"]                          # ramp_steps, relax_steps, damping, tolerance, max_steps, prestrain, center
T = M["thickness"]
volume = [math.pi * r * r * T / (1 - E["porosity"]) for r in radius]   # each particle's share of the bulk (m^3)
(FF,) = rdyade.records(M, "boundaries", "FreeFieldBoundary")
waves = rdyade.records(M, "loads", "PlaneWave")
WAVE = waves[0] if waves else None
gauge_rec, frame_rec = rdyade.records(M, "recorders", "Recorder")

# ------------------------------------------------------------------ bodies, engines, bonds
rock = rdyade.bond_material(M["bonds"]["contact_young"], M["bonds"]["contact_friction_angle"])
rdyade.add_model_particles(M, rock)    # plane strain monolayer: in-plane motion and spin only
SUPPORT_EVERY = 10                       # steps between the support's energy and peak-tension samples
support = rdyade.Support(E["support"], N, M["bonds"]["contact_friction_angle"], park=3 * M["size"][0]) \
    if E.get("support") else None
O.engines = [ForceResetter()] + rdyade.bonded_interactions(M["bonds"]["reach"]) + [
    PyRunner(iterPeriod=1, command="boundary()", label="dynamicBoundary", dead=True),   # dashpots and free field, before the integrator
    PyRunner(iterPeriod=1, command="support.grout.apply()", label="groutForces", dead=True),   # once installed
    NewtonIntegrator(damping=S["damping"], gravity=(0, 0, 0), label="newton"),
    PyRunner(iterPeriod=SUPPORT_EVERY, command="support.sample()", label="supportSampler", dead=True),
    PyRunner(iterPeriod=100, command="control()"),
    PyRunner(iterPeriod=gauge_rec["every"], command="record()", label="recorder", dead=True),
    PyRunner(iterPeriod=200, command="progress()"),
]
B = rdyade.bond_columns(M)
rdyade.bond_sample(B)
O.dt = M["run"]["dt"]
ledger = rdyade.BondLedger(B, law)

# ------------------------------------------------------------------ boundary: static forces, dashpots, free field
entries = list(zip(FF["ids"], FF["normal"], FF["length"], FF["static"], FF["impedance_n"], FF["impedance_s"]))
x0 = [tuple(p) for p in M["particles"]["positions"]]
state = {"stage": "insitu", "stage_iter": 0, "t0": 0.0, "relax": [], "log": {}, "record_wall": 0.0}


def incident(tau):
    """The wave's particle velocity (m/s) at delay tau (s): Eq. 10's pulse, or `cycles` sine cycles."""
    f, ppv, n = WAVE["frequency"], WAVE["ppv"], WAVE["cycles"]
    if n == 0:
        return 0.5 * ppv * (1 - math.cos(2 * math.pi * f * tau)) if 0 <= tau <= 1 / f else 0.0
    return ppv * math.sin(2 * math.pi * f * tau) if 0 <= tau <= n / f else 0.0


def incident_displacement(tau):
    """The wave's particle displacement (m) at delay tau (s), the integral of incident(): Eq. 10's pulse leaves the
    rock 0.5 PPV / f on; whole sine cycles leave it where it was."""
    f, ppv, n = WAVE["frequency"], WAVE["ppv"], WAVE["cycles"]
    w = 2 * math.pi * f
    tau = min(max(tau, 0.0), max(1, n) / f)
    if n == 0:
        return 0.5 * ppv * (tau - math.sin(w * tau) / w)
    return ppv * (1 - math.cos(w * tau)) / w


def wave_matrix():
    """A of the free field's stress sigma = rho c v A (compression positive) for the incident velocity v: P,
    lateral ratio l: l I + (1 - l) k k; S: k pol + pol k."""
    k, pol = WAVE["direction"], WAVE["polarisation"]
    if WAVE["wave"] == "P":
        lat = WAVE["lateral"]
        return [[lat * (a == b) + (1 - lat) * k[a] * k[b] for b in range(2)] for a in range(2)]
    return [[k[a] * pol[b] + pol[a] * k[b] for b in range(2)] for a in range(2)]


def add_tensor(t, n, a, b):
    """t (xx, xy, yy) += a n n + b s s, s = (-ny, nx): a normal and a shear coefficient along a side of normal n."""
    s = (-n[1], n[0])
    t[0] += a * n[0] * n[0] + b * s[0] * s[0]
    t[1] += a * n[0] * n[1] + b * s[0] * s[1]
    t[2] += a * n[1] * n[1] + b * s[1] * s[1]


def boundary_rows():
    """Per boundary particle (a corner's two sides summed): its id, dashpot tensor C = sum cn n n + cs s s
    (N s/m), h = C pol - rho c T A (sum L n) (N per m/s of the incident velocity: the dashpots on the free
    field's velocity and its traction -sigma n L T) and the delay (s) of the wave's arrival at its initial place."""
    A = wave_matrix() if WAVE is not None else [[0, 0], [0, 0]]
    pol = WAVE["polarisation"] if WAVE is not None else (0.0, 0.0)
    zT = WAVE["density"] * WAVE["speed"] * T if WAVE is not None else 0.0
    rows = {}
    for p, n, length, f0, cn, cs in entries:
        c = rows.setdefault(p, [0.0] * 5)           # cxx, cxy, cyy, sum L nx, sum L ny
        add_tensor(c, n, cn, cs)
        c[3] += length * n[0]
        c[4] += length * n[1]
    out = []
    for p in sorted(rows):
        cxx, cxy, cyy, lx, ly = rows[p]
        hx = cxx * pol[0] + cxy * pol[1] - zT * (A[0][0] * lx + A[0][1] * ly)
        hy = cxy * pol[0] + cyy * pol[1] - zT * (A[1][0] * lx + A[1][1] * ly)
        delay = ((x0[p][0] * WAVE["direction"][0] + x0[p][1] * WAVE["direction"][1]) - WAVE["origin"]) / WAVE["speed"] \
            if WAVE is not None else 0.0
        out.append((p, cxx, cxy, cyy, hx, hy, delay))
    return out


rows = boundary_rows()


def far_field_rows():
    """Per boundary particle with far-field springs (a corner's two sides summed): K = sum kn n n + ks s s (N/m)."""
    out = {}
    for (p, n, *_), kn, ks in zip(entries, FF.get("stiffness_n", []), FF.get("stiffness_s", [])):
        add_tensor(out.setdefault(p, [0.0] * 3), n, kn, ks)        # kxx, kxy, kyy
    return out


far_field = far_field_rows()
POL = WAVE["polarisation"] if WAVE is not None else (0.0, 0.0)   # the free field's displacement direction
far_field_start = {}                     # the spring particles' positions (m) when the dynamic stage began


class Column:
    """The damped free field (as FLAC's free-field columns): with material damping (dynamic.damping > 0) the plane
    wave decays as it crosses the rock, so the side boundaries take their free field from a 1D column of the rock
    along the wave's direction, stepped with the model: nodes `spacing` apart per unit area (mass rho h, springs
    rho c^2 / h), the incident wave's stress input at its base (Eq. 7: 2 rho c v_in - rho c v), a dashpot at its top,
    and YADE's local damping on its nodes (NewtonIntegrator's f (1 - alpha sign(f (v + dt f / 2m)))). Its velocity
    and stress (compression positive, -rho c^2 du/ds) at a boundary particle's place along the wave replace the
    undamped plane wave's v_in(t - delay) and rho c v_in there."""

    def __init__(self, spacing, length, rho, c, alpha):
        n = max(2, int(math.ceil(length / spacing)))
        self.h, self.n = length / n, n
        self.m = np.full(n + 1, rho * self.h)
        self.m[[0, -1]] /= 2
        self.k, self.z, self.alpha, self.modulus = rho * c * c / self.h, rho * c, alpha, rho * c * c
        self.u, self.v = np.zeros(n + 1), np.zeros(n + 1)

    def step(self, vin, dt):
        tension = self.k * np.diff(self.u)
        f = np.zeros(self.n + 1)
        f[:-1] += tension
        f[1:] -= tension
        f[0] += 2 * self.z * vin - self.z * self.v[0]
        f[-1] -= self.z * self.v[-1]
        f *= 1 - self.alpha * np.sign(f * (self.v + 0.5 * dt * f / self.m))
        self.v += f / self.m * dt
        self.u += self.v * dt

    def place(self, s):
        """Node j and weight w of place s (m along the wave from the base), and its element e."""
        x = min(max(s / self.h, 0.0), self.n - 1e-9)
        j = int(x)
        return j, x - j, min(j, self.n - 1)

    def at(self, where):
        j, w, e = where
        return (1 - w) * self.v[j] + w * self.v[j + 1], -self.modulus * (self.u[e + 1] - self.u[e]) / self.h

    def displacement(self, where):
        j, w, _ = where
        return (1 - w) * self.u[j] + w * self.u[j + 1]


COLUMN = None
center_place = None
if WAVE is not None and M["run"]["damping"] > 0:
    FFC = E["free_field_column"]
    COLUMN = Column(FFC["spacing"], FFC["length"], WAVE["density"], WAVE["speed"], M["run"]["damping"])
    _A = wave_matrix()
    # per row: C pol (N s/m) and T A (sum L n) (m^2): F = C pol v_ff - T A (sum L n) sigma_ff - C v
    column_rows = {}
    for p, n, length, f0, cn, cs in entries:
        row = column_rows.setdefault(p, [0.0, 0.0, 0.0, 0.0])
        sv = (-n[1], n[0])
        pol = WAVE["polarisation"]
        for a in range(2):
            row[a] += (cn * n[a] * (n[0] * pol[0] + n[1] * pol[1]) + cs * sv[a] * (sv[0] * pol[0] + sv[1] * pol[1]))
            row[2 + a] += T * length * (_A[a][0] * n[0] + _A[a][1] * n[1])
    delays = {row[0]: row[-1] for row in rows}
    column_rows = {p: (r, COLUMN.place(WAVE["speed"] * delays[p])) for p, r in column_rows.items()}
    _c = S["center"]
    center_place = COLUMN.place(_c[0] * WAVE["direction"][0] + _c[1] * WAVE["direction"][1] - WAVE["origin"])


work = {"boundary": 0.0, "last": {}}     # the boundary's work (J) on the rock over the dynamic stage


def boundary():
    """Every step of the dynamic stage, per boundary particle: the dashpots on its velocity relative to the free
    field and the free field's traction, F = v_in h - C v (the static forces stay on as permanent forces), and the
    far-field springs, if any, on its displacement since the stage began less the free field's, - K d. The
    work of the last step's whole boundary force (these and the static force) over the step's displacement is
    added up first (leapfrog: the force of step n moves x_n to x_n+1)."""
    t = O.time - state["t0"]
    last = work["last"]
    if COLUMN is not None:
        COLUMN.step(incident(t), O.dt)
    for p, cxx, cxy, cyy, hx, hy, delay in rows:
        st = O.bodies[p].state
        v, x = st.vel, st.pos
        if p in last:
            fx, fy, x0_, y0_ = last[p]
            work["boundary"] += fx * (x[0] - x0_) + fy * (x[1] - y0_)
        if COLUMN is not None:                     # the damped free field
            (cpx, cpy, ax, ay), where = column_rows[p]
            vff, sff = COLUMN.at(where)
            fx, fy = cpx * vff - ax * sff - cxx * v[0] - cxy * v[1], cpy * vff - ay * sff - cxy * v[0] - cyy * v[1]
        else:
            vi = incident(t - delay) if WAVE is not None else 0.0
            fx, fy = vi * hx - cxx * v[0] - cxy * v[1], vi * hy - cxy * v[0] - cyy * v[1]
        if p in far_field:
            kxx, kxy, kyy = far_field[p]
            if COLUMN is not None:
                u_ff = COLUMN.displacement(column_rows[p][1])
            else:
                u_ff = incident_displacement(t - delay) if WAVE is not None else 0.0
            x_s = far_field_start[p]
            dx, dy = x[0] - x_s[0] - POL[0] * u_ff, x[1] - x_s[1] - POL[1] * u_ff
            fx, fy = fx - (kxx * dx + kxy * dy), fy - (kxy * dx + kyy * dy)
        O.forces.addF(p, (fx, fy, 0.0))
        fs = static_force.get(p, (0.0, 0.0))
        last[p] = (fx + fs[0], fy + fs[1], x[0], x[1])


def boundary_work():
    """The boundary's work (J) so far, the last step's displacement included."""
    done = work["boundary"]
    for p, (fx, fy, x0_, y0_) in work["last"].items():
        x = O.bodies[p].state.pos
        done += fx * (x[0] - x0_) + fy * (x[1] - y0_)
    return done


static_force = {}                        # per boundary particle the sum of its sides' in-situ forces (N)
for p, n, length, f0, cn, cs in entries:
    fx, fy = static_force.get(p, (0.0, 0.0))
    static_force[p] = (fx + f0[0], fy + f0[1])


def hold_forces():
    """The static stages' forces as YADE permanent forces, updated every 100 steps by control(): the in-situ
    forces ramped over ramp_steps, and the excavated particles' forces on the wall relaxing over relax_steps."""
    stage = state["stage"]
    ramp = S["ramp_steps"]                       # 0: the affine start, the forces at once
    scale = min(1.0, (O.iter - state["stage_iter"]) / float(ramp)) if stage == "insitu" and ramp > 0 else 1.0
    for p, (fx, fy) in static_force.items():
        O.forces.setPermF(p, (scale * fx, scale * fy, 0.0))
    left = max(0.0, 1.0 - (O.iter - state["stage_iter"]) / float(S["relax_steps"])) if stage == "relax" else 0.0
    for p, fx, fy, tz in state["relax"]:
        fb = static_force.get(p, (0.0, 0.0))
        O.forces.setPermF(p, (fb[0] + left * fx, fb[1] + left * fy, 0.0))
        O.forces.setPermT(p, (0.0, 0.0, left * tz))


group_volume = {}                        # summed bulk volume (m^3) of a group, computed once


def region_stress(name):
    """Mean stress (sxx, syy, sxy; Pa, compression positive) of a group of particles."""
    if name not in group_volume:
        group_volume[name] = sum(volume[i] for i in G[name])
    return rdyade.love_stress(G[name], group_volume[name])


def excavate():
    """Erase the opening's particles; keep the forces and torques they exerted on the wall, to relax."""
    gone = set(G["opening"])
    held = {}                            # wall particle -> summed force (N) and torque (N m) from the opening
    for o in G["opening"]:
        for inter in O.interactions.withBody(o):
            if not inter.isReal:
                continue
            other = inter.id2 if inter.id1 == o else inter.id1
            if other in gone:
                continue
            f = inter.phys.normalForce + inter.phys.shearForce          # on id2
            if inter.id1 == other:
                f = -f
            arm = inter.geom.contactPoint - O.bodies[other].state.pos
            fx, fy, tz = held.get(other, (0.0, 0.0, 0.0))
            held[other] = (fx + f[0], fy + f[1], tz + arm[0] * f[1] - arm[1] * f[0])
    state["relax"] = [(p,) + held[p] for p in sorted(held)]
    ledger.scan()
    ledger.retire(gone)
    for o in G["opening"]:
        O.bodies.erase(o)


def settled():
    """Equilibrium: YADE's unbalanced force below the tolerance (no force at all, 0/0: nothing to balance)."""
    unbalanced = utils.unbalancedForce()
    return not math.isfinite(unbalanced) or unbalanced < S["tolerance"]


def insitu_reached():
    """The intact domain's mean stress (Love-Weber over the stress region) within 2 % of the request (of the larger
    component); a slowly creeping, over-damped domain can pass the unbalanced-force test before it is loaded."""
    state["insitu_stress"] = region_stress("stress_region")
    sxx, syy = E["insitu"]
    scale = max(sxx, syy)
    return scale == 0 or max(abs(state["insitu_stress"][0] - sxx), abs(state["insitu_stress"][1] - syy)) < 0.02 * scale


def next_stage(name):
    state["log"][state["stage"] + "_steps"] = O.iter - state["stage_iter"]
    state["log"][state["stage"] + "_unbalanced"] = utils.unbalancedForce()
    print("rockdyn-stage %s steps=%d unbalanced=%.3g" % (state["stage"], O.iter - state["stage_iter"],
                                                          utils.unbalancedForce()), flush=True)
    state["stage"], state["stage_iter"] = name, O.iter


def control():
    """Every 100 steps: the static forces; move on when a static stage is in equilibrium; stop at the end of
    the dynamic stage."""
    stage, done = state["stage"], O.iter - state["stage_iter"]
    if stage != "dynamic":
        hold_forces()
    if stage in ("insitu", "relax", "support") and done > S["max_steps"]:
        raise RuntimeError("stage %s did not reach equilibrium (unbalanced force %.3g > tolerance %g) in %d steps: raise "
                           "insitu.max_steps or insitu.damping" % (stage, utils.unbalancedForce(), S["tolerance"], S["max_steps"]))
    if stage == "insitu" and done >= S["ramp_steps"] and settled() and insitu_reached():
        ledger.scan()
        state["insitu_broken"] = sum(ledger.broken.values())
        write_frame("s_insitu", time_=0.0)
        state["excavated_pos"] = [tuple(O.bodies[p].state.pos) for p in range(N)]
        if G["opening"]:
            excavate()
            ledger.current_stage = 1
            next_stage("relax")
        else:
            start_dynamic()
    elif stage == "relax" and done >= S["relax_steps"] and settled():
        if support is not None:
            install_support()
        else:
            start_dynamic()
    elif stage == "support" and done >= 1000 and settled():
        start_dynamic()
    elif stage == "dynamic" and done >= M["run"]["steps"]:
        rdyade.stop_after_step()


def install_support():
    """Bolts and mesh installed at the rock's present state, force-free; the static stage settles with them."""
    support.install(x0)
    supportSampler.dead = groutForces.dead = False
    next_stage("support")


def start_dynamic():
    ledger.scan()
    save_static()
    write_frame("s_static", time_=0.0)
    next_stage("dynamic")
    state["t0"] = O.time
    ledger.current_stage = 2
    hold_forces()                                   # the in-situ forces alone (the relaxed ones are zero)
    dynamicBoundary.dead = False
    newton.damping = M["run"]["damping"]            # material damping, pi D (0: none)
    for b in O.bodies:
        b.state.vel = (0, 0, 0)                     # the static stages' residual creep is not the wave's
        b.state.angVel = (0, 0, 0)
    for p in far_field:
        far_field_start[p] = tuple(O.bodies[p].state.pos)
    recorder.dead = False
    if support is not None:
        support.snapshot()
    state["log"]["energy_start"] = {"strain_energy": law.normElastEnergy() + law.shearElastEnergy(),
                                    "friction_dissipation": law.plasticDissipation(),
                                    "support_dissipation": support.dissipated() if support is not None else 0.0}
    state["loop_start"] = time.time()


def save_static():
    """static.csv: per particle the position at excavation and at equilibrium (m) and the stress moment
    (N m; Love-Weber stress = moment / bulk volume), alive 0 for the excavated."""
    alive = [1 if O.bodies[p] is not None else 0 for p in range(N)]
    pos = [tuple(O.bodies[p].state.pos) if alive[p] else state["excavated_pos"][p] for p in range(N)]
    cols = {"x_excavated": [q[0] for q in state["excavated_pos"]], "y_excavated": [q[1] for q in state["excavated_pos"]],
            "x": [q[0] for q in pos], "y": [q[1] for q in pos], "alive": alive}
    cols.update(rdyade.particle_moments(N))
    rdyade.save_table("static.csv", cols)
    state["static_broken"] = {"%s_%s" % ({1: "tension", 2: "shear"}[m], "joint" if j else "intra"): c
                              for (m, j), c in ledger.broken.items()}


# ------------------------------------------------------------------ histories and frames
gauges = [g for g in gauge_rec["groups"] if G.get(g)]
springs = [g for g in gauges if g.startswith("spring_")]
velocity_gauges = [g for g in gauges if not g.startswith("spring_")]
hist = {"t": [], "kinetic_energy": [], "wall_speed_max": [], "broken": [], "boundary_work": [], "strain_energy": [],
        "friction_dissipation": [], "support_dissipation": []}
for g in velocity_gauges:
    hist[g + "_vx"], hist[g + "_vy"] = [], []
for g in springs:
    hist[g + "_syy"] = []
hist["monitor_sxx"], hist["monitor_syy"] = [], []
frame_times = list(frame_rec["times"])
os.makedirs("frames_raw", exist_ok=True)
frames_written = []
wall = G["wall"]


def alive_state():
    cols = {"x": [], "y": [], "vx": [], "vy": []}
    for p in range(N):
        b = O.bodies[p]
        st = b.state if b is not None else None
        cols["x"].append(st.pos[0] if st else x0[p][0])
        cols["y"].append(st.pos[1] if st else x0[p][1])
        cols["vx"].append(st.vel[0] if st else 0.0)
        cols["vy"].append(st.vel[1] if st else 0.0)
    return cols


def write_frame(tag, time_):
    rdyade.save_table("frames_raw/%s.csv" % tag, alive_state())
    rdyade.save_table("frames_raw/%s-bonds.csv" % tag, {"intact": ledger.intact()})
    if support is not None and support.installed:
        support.frame(tag)
    frames_written.append((time_, tag))


def record():
    started = time.time()
    ledger.scan()
    hist["t"].append(O.time - state["t0"])
    for g in velocity_gauges:
        vx, vy = rdyade.slab_velocity(G[g])
        hist[g + "_vx"].append(vx)
        hist[g + "_vy"].append(vy)
    for g in springs:
        hist[g + "_syy"].append(region_stress(g)[1])
    sxx, syy, _ = region_stress("monitor")
    hist["monitor_sxx"].append(sxx)
    hist["monitor_syy"].append(syy)
    speeds = [O.bodies[p].state.vel.norm() for p in wall if O.bodies[p] is not None]
    hist["wall_speed_max"].append(max(speeds) if speeds else 0.0)
    ke = utils.kineticEnergy()
    hist["kinetic_energy"].append(ke)
    if COLUMN is not None:                       # the damped free field at the opening's centre (its place along k)
        hist.setdefault("column_center_v", []).append(COLUMN.at(center_place)[0])
    # the energy balance's terms (J): what the boundary did, what the bonds and contacts hold (YADE's law, the
    # support's bars and mesh included), what slip and friction dissipated, and what the support's plastic flow and
    # grout took (support.dissipated)
    hist["boundary_work"].append(boundary_work())
    hist["strain_energy"].append(law.normElastEnergy() + law.shearElastEnergy())
    hist["friction_dissipation"].append(law.plasticDissipation())
    hist["support_dissipation"].append(support.dissipated() if support is not None else 0.0)
    hist["broken"].append(sum(ledger.broken.values()))
    rdyade.check_finite([ke, syy], "kinetic energy / monitor stress")
    if support is not None:
        support.record(O.time - state["t0"])
    while frame_times and O.time - state["t0"] >= frame_times[0]:
        frame_times.pop(0)
        write_frame("f%03d" % len([f for f in frames_written if f[1].startswith("f")]), O.time - state["t0"])
    state["record_wall"] += time.time() - started


def strain_affinely():
    """The affine start: one step at the velocity field that strains the packing about the centre by the
    in-situ strains (prestrain, shortening positive), then all at rest. The bonds, made force-free at the
    unstrained distances, take the strain's normal part from the positions and its shear part from the
    relative velocities (YADE's shear force is incremental), as if strained slowly."""
    ex, ey = S["prestrain"]
    cx, cy = S["center"]
    for b in O.bodies:
        b.state.vel = (-ex * (b.state.pos[0] - cx) / O.dt, -ey * (b.state.pos[1] - cy) / O.dt, 0.0)
    O.step()
    for b in O.bodies:
        b.state.vel = (0, 0, 0)
        b.state.angVel = (0, 0, 0)


progress = rdyade.Progress(M["run"]["steps"] + 3 * max(S["ramp_steps"], 1000) + S["relax_steps"])
hold_forces()
if S["prestrain"] != [0.0, 0.0]:
    strain_affinely()
O.run(-1, True)
loop_wall = time.time() - state.get("loop_start", time.time())
record()

rdyade.save_table("histories.csv", hist)
dyn = [f for f in frames_written if f[1].startswith("f")]
rdyade.save_table("frames_raw/index.csv", {"time": [f[0] for f in dyn], "frame": list(range(len(dyn)))})
final = alive_state()
final.update(r=radius, cell=M["particles"]["cell"], mass=M["particles"]["mass"],
             alive=[1 if O.bodies[p] is not None else 0 for p in range(N)])
rdyade.save_table("final.csv", final)
rdyade.save_table("bonds.csv", {"i": B["i"], "j": B["j"], "joint": B["joint"], "state": ledger.state, "time": ledger.time,
                                "stage": ledger.stage})
if support is not None:
    support.save()
state["log"].update(insitu_stress=list(state["insitu_stress"]), insitu_broken=state["insitu_broken"],
                    static_broken=state["static_broken"], loop_wall_time=loop_wall, record_wall_time=state["record_wall"])
rdyade.finish(state["log"])
