"""A drift: an opening in the Voronoi rock under in-situ stress, struck by a plane seismic wave (beyond the paper).

The purpose the paper was written for (its Sec. 2 and 7): a rectangular domain of the Voronoi-clustered
bonded rock with a circular or horseshoe opening at its centre. Three stages in one YADE run:
1. in-situ: the intact domain is brought to (sxx, syy) by boundary forces (each boundary particle its share
   of the side's traction) with local damping, to equilibrium; the mean stress is checked. By default the
   packing is first strained affinely by the in-situ strains of its own network (insitu.start = "affine":
   the load need not travel in from the boundary, 4-5 times fewer steps, the same state: test_drift_start);
   "rest" ramps the forces from the unstrained packing;
2. excavation: the opening's particles are removed and the forces they exerted on the wall are relaxed to
   zero gradually (as UDEC's zone relaxation), then the model steps to equilibrium again;
3. dynamic: the boundaries become viscous (Lysmer, normal and shear) holding the static reactions; a plane P
   or S wave enters across the boundary facing the source (Eq. 7) and the side boundaries carry its free
   field, so the wave stays plane where the opening does not scatter it (FreeFieldBoundary).
"""
import math
import sys

import numpy as np

from .. import materials, pulse
from ..analysis.drift_metrics import METRICS  # noqa: F401  (the kind's metrics.json keys: `rockdyn metrics drift`)
from ..config import Field, number
from ..errors import ConfigError
from ..model import FreeFieldBoundary, Model, PlaneWave, Recorder, Run
from ..samples import make_sample
from . import _bonded, _drift_support, register
from ._bonded import MATERIAL, SAMPLE_FIELDS, check_sample, critical_dt, model_bonds, model_particles, particle_mass

KIND = "drift"
SOURCES = (_bonded.SOURCES + tuple(f"src/rockdyn/{m}.py" for m in ("cases/drift", "analysis/drift", "samples/network", "pulse",
                                                                     "cases/_drift_support", "analysis/drift_support",
                                                                     "analysis/outline", "support"))
           + ("workflows/materials/drift.toml", "workflows/materials/drift-paper.toml"))     # drift.toml's rock, both fidelities

STRESS = number(lo=0, hi=200e6, unit="Pa", doc="in-situ stress, compression positive")

SCHEMA = {
    "kind": Field("str", choices=("drift",), doc="case kind"),
    "name": Field("str", doc="case name"),
    "description": Field("str", "", doc="free text"),
    "sample": Field("table", table=SAMPLE_FIELDS, doc="the domain: width (x) by height (y), the opening at its centre"),
    "material": MATERIAL,
    "bonds": Field("table", {}, table={
        "breakable": Field("bool", True, doc="false: no bond ever breaks (elastic checks: Kirsch, the checker)"),
    }),
    "opening": Field("table", {}, table={
        "shape": Field("str", "circle", choices=("circle", "horseshoe", "none"),
                       doc="circle (radius), horseshoe (width, wall_height, semicircular back) or none (the free field)"),
        "radius": number(1.75, lo=0, lo_open=True, unit="m", doc="circle radius"),
        "width": number(3.5, lo=0, lo_open=True, unit="m", doc="horseshoe span"),
        "wall_height": number(1.75, lo=0, unit="m", doc="horseshoe wall height, floor to springline (the back adds width/2)"),
    }),
    "insitu": Field("table", {}, table={
        "sxx": STRESS, "syy": STRESS,
        "start": Field("str", "affine", choices=("affine", "rest"),
                       doc="affine: the packing first strained to the in-situ stress by the domain network's own moduli "
                           "(plane strain, about the centre) and the boundary forces applied at once; rest: the forces "
                           "ramped over ramp_steps from the unstrained packing (the same equilibrium, several times the steps)"),
        "ramp_steps": Field("int", 3000, lo=1, hi=10 ** 7, doc="steps over which the boundary forces reach the in-situ stress (start = rest)"),
        "relax_transits": number(8.0, lo=0.1, hi=10 ** 4,
                                 doc="the excavated particles' forces on the wall relax to zero over this many P-wave "
                                     "crossings of the opening's width (a time, so that a finer model relaxes as slowly)"),
        "relax_steps": Field("int", None, lo=1, hi=10 ** 7, doc="steps of that relaxation, instead of relax_transits"),
        "damping": number(0.7, lo=0, hi=1, hi_open=True, doc="YADE local damping of the static stages"),
        "tolerance": number(0.001, lo=0, hi=1, lo_open=True, doc="equilibrium: YADE's unbalanced force (mean resultant / mean contact force) below this"),
        "max_steps": Field("int", 100000, lo=1, hi=10 ** 8, doc="most steps of each static stage; not reaching equilibrium in them fails the run"),
    }),
    "input": Field("table", {}, table={
        "wave": Field("str", "P", choices=("P", "S", "none"), doc="P, S or none (the dynamic stage without a wave)"),
        "source": Field("str", "below", choices=("below", "left"), doc="the side the wave enters from"),
        "frequency": number(40.0, lo=0, lo_open=True, unit="Hz", doc="f of the pulse (Sec. 5.4's grid: 20, 40, 60 Hz)"),
        "ppv": number(1.0, lo=0, lo_open=True, unit="m/s", doc="peak particle velocity of the incident wave"),
        "cycles": Field("int", 0, lo=0, hi=20, doc="0: Eq. 10's single pulse; n: n sine cycles"),
    }),
    "dynamic": Field("table", {}, table={
        "duration": number(None, lo=0, lo_open=True, unit="s",
                           doc="simulated time of the dynamic stage (default: 1.5 times the wave's crossing of the domain plus its length)"),
        "damping": number(0.0, lo=0, hi=0.3, doc="material damping, fraction of critical D, applied as local damping alpha = pi D (0: none, as the paper's wave tests)"),
        "ejection_velocity": number(0.5, lo=0, unit="m/s", doc="a detached fragment moving into the opening faster than this is ejected (above the rock mass's own residual motion after the wave, ~0.3 m/s median at PPV 2 m/s)"),
        "stretches": Field("int", 24, lo=4, hi=1000, doc="wall stretches the perimeter is cut into for the energy demand"),
        "band": number(None, lo=0, lo_open=True, unit="m", doc="depth of the boundary bands (default 2.5 mean radii)"),
        "boundary": Field("str", "dead", choices=("dead", "spring"),
                          doc="dead: the boundary holds the static forces whatever it moves (the paper's UDEC boundary, "
                              "a loading system of no stiffness); spring: viscous-spring, the rock mass beyond resists "
                              "the model's closure with Lame's stiffness 2 G / r of the exterior of a circle of radius r "
                              "(r: the boundary particle's distance from the opening's centre)"),
        "exterior_stiffness": number(1.0, lo=0, lo_open=True, hi=1,
                                     doc="the far-field springs (boundary = spring) as a share of the intact rock mass's "
                                         "2 G / r: 1, an intact exterior; below 1, a damaged one (a run's side_rock.shear "
                                         "is the share of its stiffness the rock beside the sides kept)"),
    }),
    "support": _drift_support.SCHEMA,
    "run": Field("table", {}, table={
        "dt_safety": number(0.3, lo=0.01, hi=1, doc="time step / critical time step"),
        "records": Field("int", 400, lo=10, hi=100000, doc="history samples over the dynamic stage"),
        "frames": Field("int", 8, lo=0, hi=1000, doc="ParaView frames over the dynamic stage (and one after each static stage)"),
        **_bonded.DYNAMIC_RUN,
    }),
}

# Host memory per particle of building a run: bar2d's (a sample plus a network solve of it), not measured apart.
BYTES_PER_PARTICLE = 17036
BONDS_PER_PARTICLE = 2.7
RING_CELLS = 2      # Kirsch's comparison starts two Voronoi cells from the wall

def particles(p: dict) -> float:
    """Particles of the model (the sample's estimate) and the support's nodes."""
    return _bonded.particles(p) + _drift_support.count(p)


def check(p: dict) -> None:
    check_sample(p, BYTES_PER_PARTICLE, BONDS_PER_PARTICLE)
    _drift_support.check(p)
    s, op = p["sample"], p["opening"]
    half_w, half_h = opening_extent(op)
    margin = 2 * s["edge_length"]
    for side, half, size in (("width", half_w, s["width"]), ("height", half_h, s["height"])):
        if 2 * (half + margin) > size:
            raise ConfigError(f"sample.{side}", f"must leave two Voronoi cells ({margin:g} m) of rock on each side of the "
                                                f"opening ({2 * half:g} m across): at least {2 * (half + margin):g} m, got {size}")
    if op["shape"] != "none" and min(half_w, half_h) < 2 * s["mean_radius"]:
        raise ConfigError("opening.radius" if op["shape"] == "circle" else "opening.width",
                          f"the opening must be at least two particles across (> {4 * s['mean_radius']:g} m)")
    band = p["dynamic"]["band"]
    if band is not None and not band < min(s["width"], s["height"]) / 6:
        raise ConfigError("dynamic.band", f"must be below a sixth of the domain ({min(s['width'], s['height']) / 6:g} m), got {band}")
    if p["dynamic"]["exterior_stiffness"] != 1 and p["dynamic"]["boundary"] != "spring":
        raise ConfigError("dynamic.exterior_stiffness", "scales the far-field springs: set it with dynamic.boundary = "
                                                        f"'spring' (got boundary '{p['dynamic']['boundary']}')")


def opening_extent(op: dict) -> tuple[float, float]:
    """Half width and half height (m) of the opening (0, 0 for none)."""
    if op["shape"] == "circle":
        return op["radius"], op["radius"]
    if op["shape"] == "horseshoe":
        return op["width"] / 2, (op["wall_height"] + op["width"] / 2) / 2
    return 0.0, 0.0


def outline(op: dict, center, points: int = 720) -> np.ndarray:
    """Points (points, 2) along the opening's outline, anticlockwise from the right springline (m)."""
    cx, cy = center
    if op["shape"] == "circle":
        a = op["radius"]
        th = np.linspace(0, 2 * np.pi, points, endpoint=False)
        return np.column_stack([cx + a * np.cos(th), cy + a * np.sin(th)])
    w, h = op["width"], op["wall_height"]
    floor = cy - (h + w / 2) / 2
    spring = floor + h
    lengths = np.array([h, np.pi * w / 2, h, w])          # right wall up, back, left wall down, floor
    n = np.maximum(2, np.round(points * lengths / lengths.sum()).astype(int))
    right = np.column_stack([np.full(n[0], cx + w / 2), np.linspace(floor, spring, n[0], endpoint=False)])
    th = np.linspace(0, np.pi, n[1], endpoint=False)
    back = np.column_stack([cx + w / 2 * np.cos(th), spring + w / 2 * np.sin(th)])
    left = np.column_stack([np.full(n[2], cx - w / 2), np.linspace(spring, floor, n[2], endpoint=False)])
    base = np.column_stack([np.linspace(cx - w / 2, cx + w / 2, n[3], endpoint=False), np.full(n[3], floor)])
    return np.concatenate([right, back, left, base])


def inside(op: dict, center, xy: np.ndarray) -> np.ndarray:
    """Whether points (n, 2) lie inside the opening."""
    dx, dy = xy[:, 0] - center[0], xy[:, 1] - center[1]
    if op["shape"] == "circle":
        return np.hypot(dx, dy) < op["radius"]
    if op["shape"] == "none":
        return np.zeros(len(xy), bool)
    w, h = op["width"], op["wall_height"]
    floor = -(h + w / 2) / 2
    spring = floor + h
    walls = (np.abs(dx) < w / 2) & (dy > floor) & (dy <= spring)
    back = (dy > spring) & (np.hypot(dx, dy - spring) < w / 2)
    return walls | back


SCRIPT = "drift2d.py"


def build(case) -> Model:
    """The code-neutral model of a drift (see `spec`)."""
    return _build(case)["model"]


def spec(case) -> dict:
    """The run spec: the case, its model and what the metrics need (the network's wave speeds, Eq. 1, the
    opening's outline, the sample)."""
    return _build(case)


def _build(case) -> dict:
    p = case.params
    sp, op, ins, inp, dyn, run = (p[k] for k in ("sample", "opening", "insitu", "input", "dynamic", "run"))
    micro = materials.micro(p["material"]["micro"], p["material"]["override"])
    rock = materials.elastic(p["material"]["rock"], "material.rock")
    sample = make_sample(sp)
    T, W, H = sp["thickness"], sp["width"], sp["height"]
    bonds = materials.bond_table(sample, micro, T)
    if not p["bonds"]["breakable"]:
        bonds = dict(bonds, tensile=np.full(len(sample.bonds), np.inf), cohesion=np.full(len(sample.bonds), np.inf))
    mass = particle_mass(sample, rock["density"], T)
    center = np.array([W / 2, H / 2])
    xy = sample.positions
    opening = np.nonzero(inside(op, center, xy))[0]
    gone = np.zeros(len(xy), bool)
    gone[opening] = True
    i, j = sample.bonds[:, 0], sample.bonds[:, 1]
    cut = gone[i] != gone[j]
    wall = np.unique(np.where(gone[i[cut]], j[cut], i[cut]))       # the rock particles bonded to the opening's
    band = dyn["band"] or 2.5 * sp["mean_radius"]
    boundary, normal, length = boundary_shares(sample, band)
    speeds = network_speeds(sample, bonds, mass, T, band)
    sxx, syy = ins["sxx"], ins["syy"]
    static = -length[:, None] * T * (normal * np.array([sxx, syy]))   # in-situ traction, compression positive: inwards
    z_p, z_s = rock["density"] * speeds["cp"], rock["density"] * speeds["cs"]
    springs = (far_field_springs(xy[boundary], center, length, T, speeds, dyn["exterior_stiffness"])
               if dyn["boundary"] == "spring" else ())
    boundaries = [FreeFieldBoundary(boundary, normal, length, static, z_p * length * T, z_s * length * T, *springs)]
    loads, adequacy = [], None
    k = np.array([0.0, 1.0]) if inp["source"] == "below" else np.array([1.0, 0.0])
    if inp["wave"] != "none":
        c = speeds["cp"] if inp["wave"] == "P" else speeds["cs"]
        pol = k if inp["wave"] == "P" else k[::-1].copy()          # S: from below x-polarised, from the left y
        origin = float(np.min(_along(xy, k) - sample.r))
        loads.append(PlaneWave(inp["wave"], k, pol, c, rock["density"], speeds["lateral"], origin, inp["ppv"],
                               inp["frequency"], inp["cycles"]))
        # Eq. 1: the particle diameter is the element size; the slowest wave of the rock is S
        adequacy = pulse.adequacy(2 * sp["mean_radius"], speeds["cs"], inp["frequency"], run["spectrum_threshold"],
                                  run["allow_coarse"], inp["cycles"], "sample.mean_radius")
    length_t = max(1, inp["cycles"]) / inp["frequency"]
    crossing = (H if inp["source"] == "below" else W) / speeds["cp"]
    duration = dyn["duration"] or 1.5 * (crossing + length_t)
    line = outline(op, center) if op["shape"] != "none" else np.zeros((0, 2))
    supported = _drift_support.layout(p, sample, gone, line, center, micro["bond_modulus"])
    dt_crit = critical_dt(sample, bonds, mass, supported["rock_stiffness"] if supported else None)
    if supported:
        dt_crit = min(dt_crit, supported.pop("dt_critical"))
    dt = run["dt_safety"] * dt_crit
    steps = int(math.ceil(duration / dt))
    r0 = 2.5 * sp["mean_radius"]
    ff_point = free_field_point(op, center, W, H, inp["source"])
    groups = {"opening": opening, "wall": wall, "boundary": boundary,
              "free_field": np.nonzero(np.hypot(*(xy - ff_point).T) < r0)[0],
              "center": np.nonzero((np.hypot(*(xy - center).T) < r0) & ~gone)[0],
              "stress_region": np.nonzero(stress_region(xy, W, H, band, sp["edge_length"]))[0],
              # the stress history of the dynamic stage: two Voronoi cells around the free-field gauge
              "monitor": np.nonzero((np.hypot(*(xy - ff_point).T) < 2 * sp["edge_length"]) & ~gone)[0]}
    groups.update(springline_bins(op, center, xy, sp["mean_radius"], gone))
    frame_times = (np.arange(run["frames"]) + 0.5) * duration / max(1, run["frames"])
    affine = ins["start"] == "affine"
    relax_steps = ins["relax_steps"] or max(1, int(math.ceil(ins["relax_transits"] * 2 * opening_extent(op)[0]
                                                                / speeds["cp"] / dt)))
    extra = {"stages": {"ramp_steps": 0 if affine else ins["ramp_steps"], "relax_steps": relax_steps,
                        "damping": ins["damping"], "tolerance": ins["tolerance"], "max_steps": ins["max_steps"],
                        "prestrain": insitu_strain(speeds, sxx, syy) if affine else [0.0, 0.0], "center": center.tolist()},
             "insitu": [sxx, syy], "porosity": sample.stats["porosity"]}
    if supported:
        supported.pop("rock_stiffness")
        extra["support"] = supported
    if loads and dyn["damping"] > 0:
        # the damped free field's 1D column (yade_scripts/drift2d.py, Column): a node per particle diameter, as long as
        # the domain along the wave
        extra["free_field_column"] = {"spacing": 2 * sp["mean_radius"], "length": float(np.ptp(_along(xy, k)) + 2 * np.max(sample.r))}
    model = Model(
        particles=model_particles(sample, mass), bonds=model_bonds(sample, bonds, sp["bond_gap"], micro["bond_modulus"]),
        groups=groups, loads=loads, boundaries=boundaries,
        recorders=[Recorder("gauges", ["free_field", "center"] + [g for g in groups if g.startswith("spring_")],
                            every=max(1, steps // run["records"])),
                   Recorder("frames", times=frame_times)],
        # material damping D as Itasca's local damping alpha = pi D (the static stages use insitu.damping)
        run=Run(dt=dt, dt_critical=dt_crit, dt_safety=run["dt_safety"], steps=steps, damping=math.pi * dyn["damping"]),
        size=np.array([W, H]), thickness=T, extra=extra)
    return {"case": p, "model": model, "micro": micro, "network": speeds, "adequacy": adequacy, "center": center.tolist(),
            "opening_half_width": opening_extent(op)[0],
            "outline": line.tolist(), "free_field_point": ff_point.tolist(),
            "sample_stats": sample.stats, "_sample": sample}


def far_field_springs(xy, center, length, thickness: float, speeds: dict, share: float = 1.0):
    """The springs (N/m, normal and shear, per boundary particle at `xy` of share `length`) of the rock mass beyond
    the boundary: Lame's exterior of a circle of radius r under a uniform radial displacement u, sigma_rr = 2 G u / r,
    and under a uniform rotation (u_theta = phi r^2 / rho outside), tau = 2 G u_theta / r; G the domain network's
    shear modulus times `share` (dynamic.exterior_stiffness: 1 for an intact exterior), r the particle's distance
    from the opening's centre."""
    k = 2 * share * speeds["shear"] / np.hypot(*(np.asarray(xy) - center).T) * length * thickness
    return k, k.copy()


def boundary_shares(sample, band: float):
    """The particles of the four boundary bands, their outward normals (n, 2) and shares (m) of the side: along
    each side the band's particles, sorted, split its length half-way between neighbours. A corner particle in
    two bands gets the sum of both sides' forces (its normal and share are per side: it is listed twice). A
    particle held by fewer than two bonds is left out (a force on it would swing it about its one bond)."""
    xy, r = sample.positions, sample.r
    W, H = sample.width, sample.height
    held = np.bincount(sample.bonds.ravel(), minlength=len(r)) >= 2
    ids, normals, shares = [], [], []
    for axis, lo_side, size, along in ((0, True, W, H), (0, False, W, H), (1, True, H, W), (1, False, H, W)):
        c = xy[:, axis]
        members = np.nonzero((c - r < band if lo_side else c + r > size - band) & held)[0]
        s = xy[members, 1 - axis]
        order = np.argsort(s)
        members, s = members[order], s[order]
        edges = np.concatenate([[0.0], 0.5 * (s[1:] + s[:-1]), [along]])
        n = np.zeros(2)
        n[axis] = -1.0 if lo_side else 1.0
        ids.append(members)
        normals.append(np.tile(n, (len(members), 1)))
        shares.append(np.diff(edges))
    return np.concatenate(ids), np.concatenate(normals), np.concatenate(shares)


def _along(xy: np.ndarray, k) -> np.ndarray:
    """Each point's coordinate (m) along the direction k: x kx + y ky by elementwise numpy, not a BLAS product,
    whose last digits follow the processor's kernel."""
    return xy[:, 0] * k[0] + xy[:, 1] * k[1]


def network_speeds(sample, bonds: dict, mass, thickness: float, band: float) -> dict:
    """The domain network's static moduli (rockdyn.samples.network: uniaxial strain and simple shear with the
    boundary bands, `band` (m) deep, held affine, and with them the particles of fewer than two bonds, which no
    static solve can hold) and the P and S speeds (m/s) and lateral ratio nu/(1 - nu) = (M - 2G)/M they imply."""
    from ..samples import network

    x, y, r = sample.x, sample.y, sample.r
    held = ((x - r < band) | (x + r > sample.width - band) | (y - r < band) | (y + r > sample.height - band)
            | (np.bincount(sample.bonds.ravel(), minlength=len(r)) < 2))
    vol = sample.width * sample.height * thickness
    mod = network.for_runs(network.block_moduli(x, y, r, sample.bonds, bonds["kn"], bonds["ks"], np.nonzero(held)[0], vol))
    rho = float(np.sum(mass)) / vol
    m, g = mod["constrained"], mod["shear"]
    return {"constrained": m, "shear": g, "density": rho, "cp": math.sqrt(m / rho), "cs": math.sqrt(g / rho),
            "lateral": (m - 2 * g) / m, "poisson": (m - 2 * g) / (2 * (m - g)),
            "source": "rockdyn.samples.network (static solve of the domain's own network)"}


def insitu_strain(speeds: dict, sxx: float, syy: float) -> list[float]:
    """The plane-strain strains (exx, eyy; shortening positive) of the in-situ stress (Pa, compression positive)
    in the domain network of constrained modulus M and shear modulus G (network_speeds): sxx = M exx + l eyy,
    syy = l exx + M eyy with l = M - 2 G. The affine start strains the packing by them before the first step."""
    m, lam = speeds["constrained"], speeds["constrained"] - 2 * speeds["shear"]
    det = m * m - lam * lam
    return [(m * sxx - lam * syy) / det, (m * syy - lam * sxx) / det]


def free_field_point(op: dict, center, W: float, H: float, source: str) -> np.ndarray:
    """Where the free-field gauge sits (m): on the source side, half-way between the boundary and the opening,
    level with the opening's centre on the side (wave from below: a quarter of the width in from the left)."""
    if op["shape"] == "none":
        return np.asarray(center, float)
    return np.array([W / 4, H / 2]) if source == "below" else np.array([W / 2, H / 4])


def stress_region(xy, W: float, H: float, band: float, cell: float) -> np.ndarray:
    """The particles of the in-situ check: the intact domain (before excavation) without its boundary bands
    and a Voronoi cell beside them."""
    margin = band + cell
    return (xy[:, 0] > margin) & (xy[:, 0] < W - margin) & (xy[:, 1] > margin) & (xy[:, 1] < H - margin)


def springline_bins(op: dict, center, xy, radius: float, gone) -> dict:
    """Radial bins of rock on both springlines (within 15 degrees of the x axis through the opening's centre),
    one particle diameter deep, out to two opening half-widths: groups spring_<k> whose hoop stress (syy there)
    the run records through the dynamic stage (the dynamic stress concentration)."""
    if op["shape"] == "none":
        return {}
    half, _ = opening_extent(op)
    dx, dy = xy[:, 0] - center[0], xy[:, 1] - center[1]
    near = (np.abs(dy) < np.tan(np.radians(15)) * np.abs(dx)) & ~gone
    depth = np.abs(dx) - half
    width = 2 * radius
    out = {}
    for k in range(int(half / width)):
        members = np.nonzero(near & (depth >= k * width) & (depth < (k + 1) * width))[0]
        if members.size:
            out[f"spring_{k:02d}"] = members
    return out


def metrics(run_dir, params: dict) -> dict:
    from ..analysis import drift

    return drift.metrics(run_dir, params)


register(sys.modules[__name__])
