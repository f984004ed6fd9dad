"""1D wave cases (paper Sec. 5.1-5.2): a bonded particle chain with viscous ends.

The bar is a chain of nodes at spacing dx. Bond k joins nodes k and k+1 and carries the
material of the segment it lies in: axial stiffness M A/dx, shear stiffness G A/dx, so the
chain's long-wave speeds are exactly Cp = sqrt(M/rho) and Cs = sqrt(G/rho). Node masses are
lumped: half of each adjacent bond's rho A dx (end nodes carry half a bond).

A joint lies inside one bond: that bond is the rock half-springs in series with the joint,
k = 1/(dx/(E* A) + 1/(k_j A_j/cos a)). For an inclined joint (angle a between its normal and
the axis) the bond is laid along the joint normal (the nodes beyond it are offset laterally by
dx tan a) and carries normal and shear springs in the joint's kn:ks ratio, scaled so that its
stiffness in the free direction equals the series value above; YADE then splits the motion
into normal and shear parts itself. Strengths are joint stresses times the joint area A/cos a.

The left end carries the input across a viscous boundary, F(t) = 2 Z A v(t) (Eq. 7), and a
Lysmer dashpot -Z A v; the right end a dashpot or nothing (free).
"""
import math
import sys

import numpy as np

from .. import materials, pulse
from ..config import MAX_PARTICLES, THREADS, Field, check_size, number
from ..errors import ConfigError
from ..model import Bonds, Dashpot, ForceTable, Model, Particles, Recorder, Run
from . import register


KIND = "wave1d"
SOURCES = tuple(f"src/rockdyn/{m}.py" for m in ("cases/wave1d", "analysis/waves", "analysis/signals", "materials", "pulse", "model"))

JOINT_FIELDS = {
    "position": number(lo=0, lo_open=True, unit="m", doc="distance of the joint from the left end; must lie inside a bond"),
    "angle": number(0.0, lo=0, hi=50, unit="deg", doc="angle between the joint normal and the bar axis"),
    "properties": Field("joint", "voronoi", doc="named joint (paper Table 3: 'voronoi') or 'none' to give all values below"),
    "kn": number(None, lo=0, lo_open=True, unit="Pa/m", doc="normal stiffness (overrides the named joint)"),
    "ks": number(None, lo=0, lo_open=True, unit="Pa/m", doc="shear stiffness (overrides the named joint)"),
    "tensile_strength": number(None, lo=0, inf_ok=True, unit="Pa", doc="tensile strength, inf allowed (overrides)"),
    "cohesion": number(None, lo=0, inf_ok=True, unit="Pa", doc="cohesion, inf allowed (overrides)"),
    "friction_angle": number(None, lo=0, hi=90, hi_open=True, unit="deg", doc="friction angle (overrides)"),
    "behaviour": Field("str", "brittle", choices=("brittle", "plastic"),
                       doc="at strength: 'brittle' breaks the bond (no residual cohesion or tension), "
                           "'plastic' caps the force (perfectly plastic, Sec. 5.2 shear failure)"),
}

SCHEMA = {
    "kind": Field("str", choices=("wave1d",), doc="case kind"),
    "name": Field("str", doc="case name, lower case letters, digits and '-'"),
    "description": Field("str", "", doc="free text"),
    "bar": Field("table", table={
        "wave": Field("str", "P", choices=("P", "S"), doc="P: axial motion only; S: transverse motion only"),
        "spacing": number(lo=0, lo_open=True, unit="m", doc="particle (node) spacing; segment lengths must be multiples of it"),
        "area": number(1.0, lo=0, lo_open=True, unit="m2", doc="cross-section (plane strain: bar height x 1 m)"),
        "segments": Field("segments", doc="list of {material, length}, left to right; material is a name "
                                          "from references/paper.toml (viscomax350, al7075t6, rock) or an inline "
                                          "table {density, young, poisson} or {density, bulk, shear}"),
        "right_end": Field("str", "viscous", choices=("viscous", "free"), doc="right boundary"),
    }),
    "joint": Field("table", None, table=JOINT_FIELDS, doc="optional single joint"),
    "input": Field("table", table={
        "frequency": number(lo=0, lo_open=True, unit="Hz", doc="frequency f of the single pulse v = 0.5 PPV (1 - cos 2 pi f t), 0 <= t <= 1/f (Eq. 10)"),
        "ppv": number(None, lo=0, lo_open=True, unit="m/s", doc="peak particle velocity; give exactly one of ppv, strain, stress"),
        "strain": number(None, lo=0, lo_open=True, hi=0.1, doc="peak strain amplitude, v = C eps (Eq. 6)"),
        "stress": number(None, lo=0, lo_open=True, unit="Pa", doc="peak stress amplitude of the incident wave, v = sigma / (rho C)"),
        "polarity": Field("str", "compression", choices=("compression", "tension"), doc="sign of a P pulse (S: ignored)"),
    }),
    "gauges": Field("gauges", doc="name = position (m); 'incident' and 'transmitted' are the ones analysed"),
    "run": Field("table", {}, table={
        "duration": number(lo=0, lo_open=True, unit="s", doc="simulated time"),
        "dt_safety": number(0.5, lo=0.01, hi=1, doc="time step / critical time step of the lattice (a smaller one only lengthens the run; 5e-324 gave dt = 0)"),
        "samples_per_period": Field("int", 200, lo=10, hi=10000, doc="history samples per input period"),
        "threads": THREADS,
        "max_particles": MAX_PARTICLES,
        "timeout": number(1800.0, lo=0, lo_open=True, unit="s", doc="wall-clock limit of the YADE run"),
        "spectrum_threshold": number(0.01, lo=0, hi=1, lo_open=True, hi_open=True,
                                 doc="highest significant frequency: last frequency where the input's amplitude spectrum exceeds this fraction of its peak"),
        "allow_coarse": Field("bool", False, doc="run even if spacing > lambda/10 (Eq. 1); recorded in metrics.json"),
    }),
}

# Host memory (bytes) per particle of building a run (the sample, its bonds, the run spec and params.json), for
# the size budget. Measured: peak RSS (getrusage) of load_case + spec + params.json text in a fresh process at two
# sizes of a case, the difference over the difference in particles: table5 at spacing 0.05 and 0.01 m (4001 and 20001 nodes: 47.0
# and 89.3 MB).
BYTES_PER_PARTICLE = 2644


def particles(p: dict) -> float:
    """The lattice's node count from validated params (bar length / spacing + 1), without building it."""
    return math.fsum(seg["length"] for seg in p["bar"]["segments"]) / p["bar"]["spacing"] + 1


def check(p: dict) -> None:
    """Checks across fields, done before any run: size, materials, geometry, input amplitude."""
    bar = p["bar"]
    length = math.fsum(seg["length"] for seg in bar["segments"])
    check_size(particles(p), BYTES_PER_PARTICLE, 1.0, "bar.spacing",
               f"spacing {bar['spacing']:g} m over the {length:g} m bar", p["run"]["max_particles"])
    length = 0.0
    mats = [materials.elastic(seg["material"], f"bar.segments.{i}.material") for i, seg in enumerate(bar["segments"])]
    for i, seg in enumerate(bar["segments"]):
        n = seg["length"] / bar["spacing"]
        if abs(n - round(n)) > 1e-6 * max(1.0, n):
            raise ConfigError(f"bar.segments.{i}.length", f"must be a multiple of bar.spacing = {bar['spacing']} m, got {seg['length']}")
        length += seg["length"]
    if round(length / bar["spacing"]) < 4:
        raise ConfigError("bar.spacing", f"gives fewer than 4 bonds over the bar length {length} m")
    given = [k for k in ("ppv", "strain", "stress") if p["input"][k] is not None]
    if len(given) != 1:
        raise ConfigError("input", f"give exactly one of ppv, strain, stress (got {', '.join(given) or 'none'})")
    for g, x in p["gauges"].items():
        if not x <= length:
            raise ConfigError(f"gauges.{g}", f"must be in [0, {length:g}] m (the bar), got {x}")
    for key in ("incident", "transmitted"):
        if key not in p["gauges"]:
            raise ConfigError(f"gauges.{key}", "missing; the analysis reads the incident and transmitted gauges")
    j = p["joint"]
    if j is not None:
        if not 0 < j["position"] < length:
            raise ConfigError("joint.position", f"must be in (0, {length:g}) m, got {j['position']}")
        _check_inside_a_bond(j["position"], bar["spacing"], length)
        spec = None if j["properties"] == "none" else j["properties"]
        props = materials.joint(spec, j, "joint")
        if bar["wave"] == "S" and j["angle"] != 0:
            raise ConfigError("joint.angle", "must be 0 for an S wave (inclined joints are modelled for P waves)")
        _check_record_holds_the_tail(p, props, mats)


def _check_inside_a_bond(position: float, dx: float, length: float) -> None:
    """A joint lies inside one bond: refuse a position on a node, naming the positions and blocks that work."""
    if abs(position / dx - round(position / dx)) >= 1e-6:
        return
    k = int(round(position / dx))
    lo, hi = (k - 0.5) * dx, (k + 0.5) * dx
    raise ConfigError("joint.position", f"must lie inside a bond, not on a node (a multiple of spacing {dx:g} m): try "
                                        f"{lo:g} or {hi:g} m, blocks of {length - lo:g} or {length - hi:g} m to the "
                                        f"{length:g} m bar's end. At this spacing a block (bar end - position) is "
                                        f"(n + 1/2) x {dx:g} m; for another block length choose bar.spacing so that "
                                        f"it is an odd multiple of half the spacing")


TAIL_DECAYS = math.log(100.0)   # time constants until a joint's transmitted tail is below 1 % of its step


def _check_record_holds_the_tail(p: dict, props: dict, mats: list[dict]) -> None:
    """Refuse a record that ends before the transmitted pulse has passed the transmitted gauge.

    A joint of stiffness k (Pa/m, per unit bar area in the direction of motion) between rock of impedance
    Z on both sides passes a wave as a first-order low-pass (displacement discontinuity, Pyrak-Nolte et al.
    1990): behind the pulse it leaves a tail decaying as exp(-t / tau), tau = Z / (2 k). A record cut before
    the tail has decayed gives transmission ratios (spectral_transmission) that are too low at low
    frequencies (40 % at 62.5 Hz for a 2 GPa/m joint at 250 Hz). When nothing reflects from beyond the
    transmitted gauge, its window is the record, so the record must last the travel to the gauge, the
    pulse (1/f) and ln(100) tau. `mats`: the segments' resolved materials (materials.elastic).
    """
    bar, x_t = p["bar"], p["gauges"]["transmitted"]
    edges = [math.fsum(s["length"] for s in bar["segments"][:i + 1]) for i in range(len(bar["segments"]) - 1)]
    if bar["right_end"] != "viscous" or any(e > x_t for e in edges) or p["joint"]["position"] > x_t:
        return                                   # the window ends at a reflection, not at the record's end
    at = mats[sum(e <= p["joint"]["position"] for e in edges)]          # the rock the joint lies in
    speed_key, z_key = ("cp", "zp") if bar["wave"] == "P" else ("cs", "zs")
    a = math.radians(p["joint"]["angle"])
    k = ((props["kn"] * math.cos(a) ** 2 + props["ks"] * math.sin(a) ** 2) / math.cos(a) if bar["wave"] == "P"
         else props["ks"])
    tau = at[z_key] / (2 * k)
    arrival, x0 = 0.0, 0.0
    for seg, mat in zip(bar["segments"], mats):         # travel time to the transmitted gauge
        x1 = min(x0 + seg["length"], x_t)
        arrival += max(0.0, x1 - x0) / mat[speed_key]
        x0 += seg["length"]
    needed = arrival + 1.0 / p["input"]["frequency"] + TAIL_DECAYS * tau
    if p["run"]["duration"] < needed:
        raise ConfigError("run.duration", f"must hold the transmitted pulse and the joint's tail: at least {needed:.4g} s "
                                          f"(arrival at the transmitted gauge {arrival:.4g} s + pulse {1 / p['input']['frequency']:.4g} s "
                                          f"+ {TAIL_DECAYS:.1f} x tau, tau = Z / 2k = {tau:.3g} s), got {p['run']['duration']:g} s")


S_JOINT_GAP = 2.0   # m, see lattice(): keeps an S-joint bond within ~1 degree of the axis at 4 cm slip


def lattice(case) -> dict:
    """Resolve a wave1d case into the lattice the YADE script builds (SI units)."""
    p = case.params
    bar, inp = p["bar"], p["input"]
    wave = bar["wave"]
    dx, area = bar["spacing"], bar["area"]
    mats = [materials.elastic(s["material"], f"bar.segments.{i}.material") for i, s in enumerate(bar["segments"])]
    nb = [int(round(s["length"] / dx)) for s in bar["segments"]]
    bond_mat = [m for m, n in zip(mats, nb) for _ in range(n)]
    n_bonds = len(bond_mat)
    n_nodes = n_bonds + 1
    speed_key, z_key = ("cp", "zp") if wave == "P" else ("cs", "zs")
    free_modulus = "constrained" if wave == "P" else "shear"

    mass = np.zeros(n_nodes)
    for k, m in enumerate(bond_mat):
        mass[k] += 0.5 * m["density"] * area * dx
        mass[k + 1] += 0.5 * m["density"] * area * dx
    bonds = [{"i": k, "j": k + 1, "kind": "rock",
              "kn": m["constrained"] * area / dx, "ks": m["shear"] * area / dx,
              "tensile": math.inf, "cohesion": math.inf, "tan_friction": 0.0, "fragile": False}
             for k, m in enumerate(bond_mat)]
    x = np.arange(n_nodes) * dx
    y = np.zeros(n_nodes)

    joint = None
    if p["joint"] is not None:
        jp = p["joint"]
        spec = None if jp["properties"] == "none" else jp["properties"]
        props = materials.joint(spec, jp, "joint")
        k = int(math.floor(jp["position"] / dx))
        a = math.radians(jp["angle"])
        c, s = math.cos(a), math.sin(a)
        rock = bond_mat[k][free_modulus] * area / dx
        # joint stiffness per unit bar cross-section in the free direction (P: axial, S: transverse)
        kj = (props["kn"] * c * c + props["ks"] * s * s) / c if wave == "P" else (props["kn"] * s * s + props["ks"] * c * c) / c
        k_free = 1.0 / (1.0 / rock + 1.0 / (kj * area))
        proj = props["kn"] * c * c + props["ks"] * s * s if wave == "P" else props["kn"] * s * s + props["ks"] * c * c
        scale = k_free / proj
        joint_area = area / c
        bonds[k].update(kind="joint", kn=scale * props["kn"], ks=scale * props["ks"],
                        tensile=props["tensile_strength"] * joint_area,
                        cohesion=props["cohesion"] * joint_area,
                        tan_friction=math.tan(math.radians(props["friction_angle"])),
                        fragile=jp["behaviour"] == "brittle")
        y[k + 1:] = dx * math.tan(a)
        if wave == "S":
            # A DEM bond's normal follows the line of centres, so joint slip comparable to dx would
            # rotate it and add a spurious normal force. A plane joint keeps its normal: lay the
            # far node S_JOINT_GAP beyond (geometry only; masses and stiffnesses are explicit) and
            # drop the normal spring, which a pure S wave (axial motion blocked) never loads.
            x[k + 1:] += S_JOINT_GAP
            bonds[k].update(kn=0.0, remote=True)
        joint = {"bond": k, "area": joint_area, "normal": [c, s, 0.0], **props,
                 "block_mass": float(mass[k + 1:].sum()), "block_length": n_bonds * dx - jp["position"],
                 "behaviour": jp["behaviour"], "angle": jp["angle"], "position": jp["position"]}

    left, right = bond_mat[0], bond_mat[-1]
    c_in = left[speed_key]
    if inp["ppv"] is not None:
        ppv = inp["ppv"]
    elif inp["strain"] is not None:
        ppv = c_in * inp["strain"]                      # Eq. 6
    else:
        ppv = inp["stress"] / left[z_key]
    sign = -1.0 if (wave == "P" and inp["polarity"] == "tension") else 1.0
    f = inp["frequency"]
    t_tab, force = pulse.force_table(f, ppv, sign * 2.0 * left[z_key] * area)   # Eq. 7

    slowest = min(m[speed_key] for m in mats)
    adequacy = pulse.adequacy(dx, slowest, f, p["run"]["spectrum_threshold"], p["run"]["allow_coarse"])

    dof_k = np.array([b["kn"] if wave == "P" else b["ks"] for b in bonds])
    if joint is not None:  # the inclined bond's stiffness in the free direction
        b = bonds[joint["bond"]]
        c, s = joint["normal"][0], joint["normal"][1]
        dof_k[joint["bond"]] = b["kn"] * c * c + b["ks"] * s * s if wave == "P" else b["kn"] * s * s + b["ks"] * c * c
    row = np.zeros(n_nodes)
    np.add.at(row, np.arange(n_bonds), dof_k)
    np.add.at(row, np.arange(n_bonds) + 1, dof_k)
    omega_max = math.sqrt(float(np.max(2.0 * row / mass)))      # Gershgorin bound
    dt_crit = 2.0 / omega_max
    dt = p["run"]["dt_safety"] * dt_crit
    steps = int(math.ceil(p["run"]["duration"] / dt))
    record_every = max(1, int((1.0 / f) / p["run"]["samples_per_period"] / dt))

    dashpots = [{"node": 0, "impedance": left[z_key] * area}]
    if bar["right_end"] == "viscous":
        dashpots.append({"node": n_nodes - 1, "impedance": right[z_key] * area})

    gauges = {}
    for name, pos in p["gauges"].items():
        node = int(round(pos / dx))
        bond = min(int(math.floor(pos / dx)), n_bonds - 1)
        if joint is not None and bond == joint["bond"]:
            raise ConfigError(f"gauges.{name}", f"lies on the joint bond; move it off [{bond * dx:g}, {(bond + 1) * dx:g}] m")
        gauges[name] = {"position": pos, "node": node, "bond": bond}

    reflectors = _reflectors(bar, nb, dx, joint, n_bonds)
    return {
        "wave": wave, "dof": 0 if wave == "P" else 1, "spacing": dx, "area": area, "right_end": bar["right_end"],
        "nodes": {"x": x.tolist(), "y": y.tolist(), "mass": mass.tolist(), "radius": 0.5 * dx},
        "bonds": bonds, "joint": joint, "dashpots": dashpots, "gauges": gauges,
        "input": {"node": 0, "times": t_tab.tolist(), "forces": force.tolist(),
                  "ppv": ppv, "frequency": f, "sign": sign, "impedance": left[z_key], "speed": c_in},
        "materials": {"left": left, "right": right, "segments": mats},
        "bond_speed": [m[speed_key] for m in bond_mat],
        "reflectors": reflectors,
        "dt": dt, "dt_critical": dt_crit, "dt_safety": p["run"]["dt_safety"],
        "steps": steps, "record_every": record_every, "duration": steps * dt,
        "adequacy": adequacy,
    }


def _reflectors(bar, nb, dx, joint, n_bonds):
    """Positions (m) where part of a right-going wave reflects: interfaces, the joint, a free end."""
    out = []
    edge = 0
    for n in nb[:-1]:
        edge += n
        out.append(edge * dx)
    if joint is not None:
        out.append((joint["bond"] + 0.5) * dx)
    if bar["right_end"] == "free":
        out.append(n_bonds * dx)
    return sorted(out)


SCRIPT = "wave1d.py"


def build(case) -> Model:
    """The code-neutral model of the chain (see `chain_model`)."""
    return chain_model(lattice(case))


def spec(case) -> dict:
    """params.json content: the resolved case, the lattice (what the metrics read) and its model (what YADE runs)."""
    lat = lattice(case)
    return {"case": case.params, "lattice": lat, "model": chain_model(lat)}


def chain_model(lat: dict) -> Model:
    """The lattice as a model: nodes are spheres (I = 2/5 m r^2) moving in the wave's direction only, bonded to
    their chain neighbours (a remote bond joins nodes laid apart on purpose: S-wave joint), the input force on
    node 0, dashpots on the viscous ends, gauges at nodes."""
    n = len(lat["nodes"]["x"])
    mass = np.asarray(lat["nodes"]["mass"])
    radius = np.full(n, lat["nodes"]["radius"])
    dof = lat["dof"]
    B = lat["bonds"]
    joint = lat["joint"]
    law = {k: np.array([b[k] for b in B]) for k in ("kn", "ks", "tensile", "cohesion", "tan_friction", "fragile")}
    gauges = sorted(lat["gauges"])
    groups = {name: np.array([lat["gauges"][name]["node"]]) for name in gauges}
    if joint:
        groups["block"] = np.arange(joint["bond"] + 1, n)          # the nodes beyond the joint
    direction = np.array([1.0, 0.0]) if dof == 0 else np.array([0.0, 1.0])
    return Model(
        particles=Particles(np.column_stack([lat["nodes"]["x"], lat["nodes"]["y"]]), radius, mass,
                            0.4 * mass * radius * radius, np.full(n, -1), blocked="yzXYZ" if dof == 0 else "xzXYZ"),
        # a joint inclined at angle a lays its far node dx tan(a) off the axis: the bonding reach grows as 1/cos(a)
        bonds=Bonds(np.array([[b["i"], b["j"]] for b in B]), np.array([b["kind"] == "joint" for b in B]), law,
                    reach=1.05 / math.cos(math.radians(joint["angle"])) if joint else 1.05, contact_young=1e9,
                    contact_friction_angle=0.0),
        groups=groups,
        loads=[ForceTable(np.array([lat["input"]["node"]]), np.asarray(lat["input"]["times"]),
                          np.asarray(lat["input"]["forces"]), direction)],
        boundaries=[Dashpot(np.array([d["node"] for d in lat["dashpots"]]), np.array([d["impedance"] for d in lat["dashpots"]]))],
        recorders=[Recorder("gauges", gauges, every=lat["record_every"])],
        run=Run(dt=lat["dt"], dt_critical=lat["dt_critical"], dt_safety=lat["dt_safety"], steps=lat["steps"]),
        size=np.array([(n - 1) * lat["spacing"], 0.0]), thickness=None,
        # the chain's own: the free degree of freedom (0: x, P; 1: y, S), node spacing (m) and area (m2) for
        # strain and stress, the bond of each gauge, the joint bond (its area m2 and unit normal), remote bonds
        extra={"dof": dof, "spacing": lat["spacing"], "area": lat["area"],
               "gauge_bonds": {name: lat["gauges"][name]["bond"] for name in gauges},
               "joint": {k: joint[k] for k in ("bond", "area", "normal")} if joint else None,
               "remote": [k for k, b in enumerate(B) if b.get("remote")]})


def metrics(run_dir, params: dict) -> dict:
    """Post-process a finished run directory into metrics."""
    import pandas as pd

    from ..analysis import waves

    hist = pd.read_csv(f"{run_dir}/histories.csv")
    bonds = pd.read_csv(f"{run_dir}/bonds.csv")
    lat = params["lattice"]
    m = waves.metrics(lat, hist, bonds)
    m["adequacy"] = lat["adequacy"]
    m["dt"], m["dt_critical"], m["dt_safety"] = lat["dt"], lat["dt_critical"], lat["dt_safety"]
    m["particles"], m["bonds"] = len(lat["nodes"]["x"]), len(lat["bonds"])
    return m


register(sys.modules[__name__])
