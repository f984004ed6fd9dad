"""Drift metrics: in-situ check, static and dynamic damage, convergence, PPV, ejection and support energy demand.

Reads a drift run's static.csv, histories.csv, final.csv, bonds.csv and done.json; writes stretches.csv (the
energy demand around the perimeter), ejection.csv (one row per ejected fragment), profiles.csv (ring- and
sector-averaged stresses around the opening at static equilibrium) and the ParaView frames. SI units; energy
demand in kJ/m2 as support is designed for.

Rules (stated in metrics.json too):
- failure depth: the largest distance from the opening's outline of the midpoint of a broken bond (positions
  at excavation), over the bonds nearer the opening than the domain's boundary;
- ejected: a fragment (connected component over intact bonds) that holds no boundary particle (detached from
  the rock mass), whose mass-weighted velocity at the end of the run has a component into the opening (the
  inward normal of the outline point nearest its position at excavation) above dynamic.ejection_velocity, and
  that has a way out: it holds a particle of the excavated wall, or touched such an ejected fragment (a chain);
- energy demand of a stretch: the kinetic energy of the rock ejected from it (by that nearest outline point)
  over the stretch's wall area, length x thickness.

Every key of metrics.json, with its unit and meaning, is declared in rockdyn.analysis.drift_metrics (METRICS).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from ..frames import fragments, write_frame, write_pvd
from . import drift_support
from .outline import outline_arcs, stretch_index
from .drift_metrics import BREAKS

SECTOR = np.radians(15.0)     # half-angle of the springline / crown sectors


def metrics(run_dir, params: dict) -> dict:
    run_dir = Path(run_dir)
    p, model = params["case"], params["model"]
    done = json.loads((run_dir / "done.json").read_text())
    static = pd.read_csv(run_dir / "static.csv")
    final = pd.read_csv(run_dir / "final.csv")
    bonds = pd.read_csv(run_dir / "bonds.csv")
    hist = pd.read_csv(run_dir / "histories.csv")
    T = model.thickness
    center = np.asarray(params["center"])
    line = np.asarray(params["outline"]).reshape(-1, 2)
    sxx, syy = p["insitu"]["sxx"], p["insitu"]["syy"]
    measured = done["insitu_stress"]
    scale = max(sxx, syy)
    m = {"insitu_stress_measured": {"sxx": measured[0], "syy": measured[1], "sxy": measured[2]},
         "insitu_stress_error": (max(abs(measured[0] - sxx), abs(measured[1] - syy), abs(measured[2])) / scale
                                 if scale > 0 else max(abs(v) for v in measured)),
         "insitu_broken_bonds": done["insitu_broken"],
         "static_steps": {k: done[k] for k in done if k.endswith("_steps") and k != "steps"},
         "unbalanced_force": {k: done[k] for k in done if k.endswith("_unbalanced")}}
    xy0 = static[["x_excavated", "y_excavated"]].to_numpy()
    state, stage = bonds.state.to_numpy(int), bonds.stage.to_numpy(int)
    pairs = bonds[["i", "j"]].to_numpy(int)
    mid = 0.5 * (xy0[pairs[:, 0]] + xy0[pairs[:, 1]])
    depth = wall_distance(line, mid) if len(line) else np.full(len(mid), np.inf)
    near = depth < boundary_distance(mid, model.size)
    static_broken = (state > 0) & (stage <= 1)
    dynamic_broken = (state > 0) & (stage == 2)
    m.update(static_broken_bonds=int(static_broken.sum()), static_broken=_by_kind(bonds, static_broken),
             static_failure_depth=_depth(depth, static_broken & near),
             dynamic_broken_bonds=int(dynamic_broken.sum()), dynamic_broken=_by_kind(bonds, dynamic_broken),
             dynamic_broken_far_field=int((dynamic_broken & ~near).sum()),
             dynamic_break_front=break_front(bonds.time.to_numpy(float), depth, near, dynamic_broken),
             dynamic_failure_depth=_depth(depth, (state > 0) & near),
             failure_depth_rule="largest distance (m) from the outline of a broken bond's midpoint nearer the opening "
                                "than the boundary; dynamic: all bonds broken by the end of the run")
    m["side_rock"] = side_rock(model, *intact_at_wave_and_end(bonds))
    alive = static.alive.to_numpy(bool)
    wall = model.groups["wall"]
    m.update(convergence(xy0, static[["x", "y"]].to_numpy(), wall, center, "convergence"))
    m.update(convergence(xy0, final[["x", "y"]].to_numpy(), wall, center, "final_convergence"))
    ff = hist.filter(like="free_field_v").to_numpy()
    m["ppv_free_field"] = float(np.max(np.hypot(ff[:, 0], ff[:, 1]))) if ff.size else None
    ctr = hist.filter(like="center_v").to_numpy()
    m["ppv_center"] = float(np.max(np.hypot(ctr[:, 0], ctr[:, 1]))) if ctr.size else None
    m["ppv_wall_max"] = float(hist.wall_speed_max.max())
    if "column_center_v" in hist:
        m["ppv_column_center"] = float(np.max(np.abs(hist.column_center_v)))
    m["monitor_stress_change"] = _drift(hist)
    m["energy_balance"] = None                 # a record: null where the run kept no terms
    if "boundary_work" in hist and "energy_start" in done:
        m["energy_balance"] = energy_balance(hist, done["energy_start"], model, bonds, T)
        m["energy_balance"]["static_work"] = static_work(model, static, final)
        m["energy_balance"]["incident"] = incident_energy(p, params["network"], model.size)
    m.update(dynamic_hoop(hist, params, model))
    if len(line):
        support = drift_support.tables(run_dir) if "support" in model.extra else None
        ejected, table, loose = ejection(run_dir, p, model, final, bonds, xy0, alive, line, T, support)
        m.update(ejected)
        if support is not None:
            m.update(drift_support.metrics(run_dir, model, line, table, final, loose, support))
        profiles(static, model, center, p, params).to_csv(run_dir / "profiles.csv", index=False)
    frames(run_dir, model, alive)
    m.update(network=params["network"], adequacy=params["adequacy"], sample=params["sample_stats"], micro=params["micro"],
             dt=model.run.dt, dt_critical=model.run.dt_critical, dt_safety=model.run.dt_safety,
             particles=len(model.particles.radius), bonds=len(model.bonds.pairs), excavated=int((~alive).sum()))
    return m


FRONT_BINS = 8       # break_front: the dynamic breaks in eighths, in the order they broke


def break_front(time: np.ndarray, depth: np.ndarray, near: np.ndarray, mask: np.ndarray) -> dict:
    """Where the dynamic breaks (`mask`) lie as they happen: the breaks in FRONT_BINS equal shares in the order
    they broke, each share's last break time (s from the stage's start), the median distance (m) of its breaks
    from the opening's outline, and the share of them nearer the boundary than the opening (`near` false).
    Damage that spreads from the opening shows the median distance growing share by share and the far field
    breaking only in the last shares; an incident wave that breaks the rock mass by itself breaks the far field
    from the first. Empty lists when fewer than FRONT_BINS bonds broke."""
    order = np.flatnonzero(mask)[np.argsort(time[mask], kind="stable")]
    if len(order) < FRONT_BINS:
        return {"time": [], "depth_median": [], "far_field_share": []}
    shares = np.array_split(order, FRONT_BINS)
    return {"time": [float(time[k[-1]]) for k in shares],
            "depth_median": [float(np.median(depth[k][near[k]])) if near[k].any() else None for k in shares],
            "far_field_share": [float(np.mean(~near[k])) for k in shares]}


def _by_kind(bonds, mask) -> dict:
    joint = bonds.joint.to_numpy(bool)
    state = bonds.state.to_numpy(int)
    return {name: int(np.sum(mask & (state == mode) & (joint == jt))) for name, (mode, jt) in BREAKS.items()}


def _depth(depth, mask) -> float:
    return float(depth[mask].max()) if mask.any() else 0.0


def wall_distance(line: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Distance (m) of points from the opening's outline (its points, spaced finely)."""
    return cKDTree(line).query(xy)[0]


def boundary_distance(xy: np.ndarray, size) -> np.ndarray:
    """Distance (m) of points from the domain's boundary."""
    return np.minimum.reduce([xy[:, 0], size[0] - xy[:, 0], xy[:, 1], size[1] - xy[:, 1]])


SIDE_DEPTH = 1 / 8     # side_rock: the strips beside the square's sides, this share of the side deep
SIDE_HELD = 1          # side_rock: the strip's outline held affine this many mean particle diameters deep


def intact_at_wave_and_end(bonds: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Per bond of bonds.csv: intact when the wave came (not broken in the static stages, not excavated: state -1)
    and intact at the end of the run."""
    state, stage = bonds.state.to_numpy(int), bonds.stage.to_numpy(int)
    return ~((state > 0) & (stage <= 1)) & (state >= 0), state == 0


def side_rock(model, intact_before, intact_after) -> dict:
    """The rock beside the domain's four sides, in strips SIDE_DEPTH of the side deep along the side's middle (the
    corners' squares left out), whose secant moduli at the end of the run over those before the wave tell how much
    of its stiffness it kept: each strip's bonded network (bonds intact before, `intact_before`, and at the end,
    `intact_after`; broken bonds left out: at the end of a fracturing run most of them are open) solved statically
    (rockdyn.samples.network.block_moduli) with its outline, SIDE_HELD mean diameters deep, held affine: uniaxial
    strain normal to the side (M) and simple shear (G), on the particles' places before the in-situ stage.
    The far-field springs (dynamic.boundary = spring, 2 G / r) stand for an intact exterior; an exterior as
    damaged as this rock would keep about `shear` of it (dynamic.exterior_stiffness)."""
    from ..samples import network

    xy, r = model.particles.positions, model.particles.radius
    pairs, kn, ks = model.bonds.pairs, np.asarray(model.bonds.law["kn"]), np.asarray(model.bonds.law["ks"])
    W, H = model.size[:2]
    held_depth = SIDE_HELD * 2 * float(np.mean(r))
    ratios = {"constrained": [], "shear": [], "broken": []}
    for normal_axis, far in ((0, False), (0, True), (1, False), (1, True)):
        side, along = (W, H) if normal_axis == 0 else (H, W)
        depth = SIDE_DEPTH * side
        n = side - xy[:, normal_axis] if far else xy[:, normal_axis]    # depth from the side (m)
        t = xy[:, 1 - normal_axis]
        inside = (n < depth) & (t > depth) & (t < along - depth)
        ids = np.nonzero(inside)[0]
        local = np.full(len(r), -1)
        local[ids] = np.arange(len(ids))
        ns, ts = n[ids], t[ids]
        outline = (ns < held_depth) | (ns > depth - held_depth) | (ts < depth + held_depth) | (ts > along - depth - held_depth)
        both = inside[pairs[:, 0]] & inside[pairs[:, 1]]
        moduli = []
        for intact in (intact_before, intact_after):
            keep = intact & both
            strip = local[pairs[keep]]
            loose = np.bincount(strip.ravel(), minlength=len(ids)) < 2
            moduli.append(network.block_moduli(ts, ns, r[ids], strip, kn[keep], ks[keep], np.nonzero(outline | loose)[0],
                                               depth * (along - 2 * depth) * model.thickness, ground=1e-9))
        for k in ("constrained", "shear"):
            ratios[k].append(moduli[1][k] / moduli[0][k])
        ratios["broken"].append(1 - (intact_after & both).sum() / max(1, (intact_before & both).sum()))
    return {"constrained": float(np.mean(ratios["constrained"])), "shear": float(np.mean(ratios["shear"])),
            "shear_min": float(np.min(ratios["shear"])), "broken_share": float(np.mean(ratios["broken"]))}


def inward_normals(line: np.ndarray) -> np.ndarray:
    """Unit normals pointing into the opening at the outline's points (anticlockwise: the tangent turned left)."""
    tangent = np.roll(line, -1, axis=0) - np.roll(line, 1, axis=0)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    return normal / np.linalg.norm(normal, axis=1)[:, None]


def convergence(xy0, xy, wall, center, prefix: str) -> dict:
    """Closure (m, positive inwards) of the opening between its springlines (horizontal) and its back and floor
    (vertical): the change of the distance between the mean positions of the wall particles within 15 degrees
    of each axis through the opening's centre, from excavation to `xy`."""
    if len(wall) == 0:
        return {f"{prefix}_horizontal": None, f"{prefix}_vertical": None}
    d = xy0[wall] - center
    ang = np.arctan2(d[:, 1], d[:, 0])
    out = {}
    for name, a, b in (("horizontal", 0.0, np.pi), ("vertical", np.pi / 2, -np.pi / 2)):
        sides = []
        for direction in (a, b):
            sel = wall[np.abs(np.angle(np.exp(1j * (ang - direction)))) < SECTOR]
            sides.append((xy0[sel].mean(axis=0), xy[sel].mean(axis=0)))
        axis = 0 if name == "horizontal" else 1
        before = sides[0][0][axis] - sides[1][0][axis]
        after = sides[0][1][axis] - sides[1][1][axis]
        out[f"{prefix}_{name}"] = float(before - after)
    return out


def energy_balance(hist, start: dict, model, bonds, T: float) -> dict:
    """The dynamic stage's energy balance (J per m of drift): the work the boundary did on the rock (static forces,
    the wave's traction and the dashpots together) against what it became: kinetic energy, elastic energy held by
    the bonds and contacts (and the support's bars and mesh), friction and slip, and the support's plastic flow and
    grout. The rest is the elastic energy the bonds held when they broke (a brittle bond's vanishes with it) and the
    integration's error: at least 0.5 T^2 / kn per bond the wave broke in tension (at its strength T)."""
    end = hist.iloc[-1]
    terms = {"boundary_work": float(end.boundary_work), "kinetic": float(end.kinetic_energy),
             "strain": float(end.strain_energy - start["strain_energy"]),
             "friction": float(end.friction_dissipation - start["friction_dissipation"]),
             "support": float(end.support_dissipation - start["support_dissipation"])}
    terms = {k: v / T for k, v in terms.items()}
    terms["residual"] = terms["boundary_work"] - sum(v for k, v in terms.items() if k != "boundary_work")
    law = model.bonds.law
    tension = np.nonzero((bonds.state.to_numpy(int) == 1) & (bonds.stage.to_numpy(int) == 2))[0]
    kn, strength = np.asarray(law["kn"])[tension], np.asarray(law["tensile"])[tension]
    terms["broken_tension_min"] = float(np.sum(0.5 * strength ** 2 / kn)) / T
    return terms


def static_work(model, static, final) -> float:
    """The work (J per m of drift) the boundary's static forces (the in-situ reactions, held constant) did over the
    dynamic stage: their sum over each boundary particle's displacement from equilibrium (static.csv) to the end."""
    (ff,) = [b for b in model.boundaries if type(b).__name__ == "FreeFieldBoundary"]
    ids = np.asarray(ff.ids, int)
    moved = final[["x", "y"]].to_numpy()[ids] - static[["x", "y"]].to_numpy()[ids]
    return float(np.sum(np.asarray(ff.static) * moved)) / model.thickness


def incident_energy(p: dict, network: dict, size) -> float:
    """Energy (J per m of drift) the incident plane wave carries across the source side: rho c int v^2 dt times the
    side's length; int v^2 dt = PPV^2 3 / (8 f) for Eq. 10's pulse, PPV^2 n / (2 f) for n sine cycles."""
    inp = p["input"]
    if inp["wave"] == "none":
        return 0.0
    c = network["cp"] if inp["wave"] == "P" else network["cs"]
    f, ppv, n = inp["frequency"], inp["ppv"], inp["cycles"]
    integral = ppv ** 2 * (3 / (8 * f) if n == 0 else n / (2 * f))
    side = size[0] if inp["source"] == "below" else size[1]
    return float(network["density"] * c * integral * side)


def _drift(hist) -> float | None:
    """Largest change of the monitor's mean stress (sxx + syy)/2 over the dynamic stage, over its start value
    (without a wave: the drift of the static stress the viscous boundaries hold)."""
    mean = 0.5 * (hist.monitor_sxx.to_numpy() + hist.monitor_syy.to_numpy())
    return float(np.max(np.abs(mean - mean[0])) / abs(mean[0])) if len(mean) and mean[0] != 0 else None


def springline_ring(model, center, a: float) -> tuple[list, np.ndarray]:
    """The recorded springline bins (groups spring_<k>: one particle diameter deep, within 15 degrees of the x axis
    on both sides) that lie within r < 2 a (m) of the opening's centre, and their bulk volumes (m^3)."""
    xy = model.particles.positions
    vol = bulk_volume(model.particles.radius, model.thickness, model.extra["porosity"])
    names = [g for g in sorted(model.groups) if g.startswith("spring_")
             and np.mean(np.hypot(*(xy[model.groups[g]] - center).T)) < 2 * a]
    return names, np.array([vol[model.groups[g]].sum() for g in names])


def dynamic_hoop(hist, params, model) -> dict:
    """The springline's hoop stress through the dynamic stage: the volume-weighted mean syy of the recorded bins
    from the wall out to r = 2 a (springline_ring), its value at the start and its largest change (Pa)."""
    if params["case"]["opening"]["shape"] != "circle" or not any(c.startswith("spring_") for c in hist.columns):
        return {}
    names, vol = springline_ring(model, np.asarray(params["center"]), params["case"]["opening"]["radius"])
    mean = hist[[g + "_syy" for g in names]].to_numpy() @ vol / vol.sum()
    change = mean - mean[0]
    k = int(np.argmax(np.abs(change)))
    return {"springline_hoop_static": float(mean[0]), "springline_hoop_dynamic_peak": float(change[k]),
            "springline_hoop_peak_time": float(hist.t.iloc[k]),
            "springline_hoop_rule": "volume-weighted mean hoop stress (syy) of the rock within 15 degrees of the springlines, "
                                    "from the wall to r = 2 a"}


def springline_amplitude(hist, params, model, frequency: float, start: float, periods: int = 2) -> float:
    """The harmonic amplitude (Pa) of the springline's hoop stress (dynamic_hoop's weighted mean) under sine cycles
    of `frequency` (Hz): sqrt(2) times its RMS change over `periods` whole periods from `start` (s into the dynamic
    stage), the steady state a harmonic solution (Pao & Mow) gives, where the peak is the first cycle's transient."""
    names, vol = springline_ring(model, np.asarray(params["center"]), params["case"]["opening"]["radius"])
    mean = hist[[g + "_syy" for g in names]].to_numpy() @ vol / vol.sum()
    window = ((hist.t >= start) & (hist.t < start + periods / frequency)).to_numpy()
    if window.sum() < 10 * periods:
        raise ValueError(f"springline_amplitude: {window.sum()} records in the window, fewer than 10 per period")
    return float(np.sqrt(2 * np.mean((mean[window] - mean[0]) ** 2)))


def bulk_volume(radius, thickness: float, porosity: float) -> np.ndarray:
    """Each particle's share of the bulk volume (m^3), pi r^2 T / (1 - porosity)."""
    return np.pi * np.asarray(radius) ** 2 * thickness / (1 - porosity)


def static_state(positions, alive, moment) -> pd.DataFrame:
    """A static state in static.csv's columns (x, y, alive, mxx, myy, mxy) from arrays: positions (n, 2) m,
    alive (n,) bool, stress moments (n, 3) N m, e.g. the checker's solve of the same model."""
    return pd.DataFrame({"x": positions[:, 0], "y": positions[:, 1], "alive": np.asarray(alive).astype(int),
                         "mxx": moment[:, 0], "myy": moment[:, 1], "mxy": moment[:, 2]})


def stresses(static: pd.DataFrame, radius, thickness: float, porosity: float, center):
    """Per particle of a static state (columns x, y, mxx, myy, mxy, alive): distance r (m) and angle theta
    (rad, from the x axis) from the opening's centre, radial and hoop stress moments (N m) and bulk volume
    V = pi r^2 T / (1 - porosity) (m^3); a group's mean stress is its moments' sum over its volumes' sum."""
    xy = static[["x", "y"]].to_numpy()
    mom = static[["mxx", "myy", "mxy"]].to_numpy()
    d = xy - np.asarray(center)
    theta = np.arctan2(d[:, 1], d[:, 0])
    c, s = np.cos(theta), np.sin(theta)
    return {"r": np.hypot(d[:, 0], d[:, 1]), "theta": theta, "alive": static.alive.to_numpy(bool),
            "m_rr": mom[:, 0] * c * c + mom[:, 1] * s * s + 2 * mom[:, 2] * s * c,
            "m_tt": mom[:, 0] * s * s + mom[:, 1] * c * c - 2 * mom[:, 2] * s * c,
            "volume": bulk_volume(radius, thickness, porosity)}


def _sector(theta, directions, half_angle):
    near = np.zeros(len(theta), bool)
    for direction in directions:
        near |= np.abs(np.angle(np.exp(1j * (theta - direction)))) < half_angle
    return near


AXES = {"x": (0.0, np.pi), "y": (np.pi / 2, -np.pi / 2)}


def ring_profiles(st: dict, r_from: float, r_to: float, ring: float, half_angle: float = np.radians(30.0),
                  reference=None) -> pd.DataFrame:
    """Radial and hoop stresses (Pa, compression positive) averaged over rings `ring` (m) deep from r_from to
    r_to (m), within `half_angle` of the x axis (springlines) and of the y axis (back and floor): the
    particles' moments over their volumes (`stresses`). `reference(r, theta) -> (s_rr, s_tt)`, if given,
    is averaged over the same particles with the same weights (columns srr_ref, stt_ref)."""
    rows = []
    ref = reference(np.maximum(st["r"], 1e-12), st["theta"]) if reference else None
    for axis, directions in AXES.items():
        sector = st["alive"] & _sector(st["theta"], directions, half_angle)
        for lo in np.arange(r_from, r_to - 0.5 * ring, ring):
            sel = sector & (st["r"] >= lo) & (st["r"] < lo + ring)
            if sel.sum() < 3:
                continue
            v = st["volume"][sel]
            row = {"axis": axis, "r_from": lo, "r_to": lo + ring, "r": float(np.sum(st["r"][sel] * v) / v.sum()),
                   "srr": float(st["m_rr"][sel].sum() / v.sum()), "stt": float(st["m_tt"][sel].sum() / v.sum()),
                   "particles": int(sel.sum())}
            if ref is not None:
                row.update(srr_ref=float(np.sum(ref[0][sel] * v) / v.sum()), stt_ref=float(np.sum(ref[1][sel] * v) / v.sum()))
            rows.append(row)
    return pd.DataFrame(rows)


def springline_hoop(st: dict, a: float, r_from: float, r_to: float, ring: float) -> float:
    """The hoop stress at the springline wall (Pa) from the rings `ring` (m) deep between r_from and r_to (m): per
    ring, the volume-weighted least squares of every particle's hoop stress on 1, cos 2t, sin 2t and cos 4t gives
    the ring's mean A0 and its cos 2t amplitude A2; Kirsch's radial forms A0 = c0 + c1 (a/r)^2 and A2 = d0 +
    d1 (a/r)^4 (their terms averaged over each ring's particles) carry them to r = a, where the springline's value
    (t = 0) is c0 + c1 + d0 + d1. The whole ring takes part, so the two modes are separated by their angles rather
    than by the nearly collinear radial terms of a sector near the springline."""
    rows = []
    for lo in np.arange(r_from, r_to - 0.5 * ring, ring):
        sel = st["alive"] & (st["r"] >= lo) & (st["r"] < lo + ring)
        if sel.sum() < 12:
            continue
        v, th, r = st["volume"][sel], st["theta"][sel], st["r"][sel]
        basis = np.column_stack([np.ones_like(th), np.cos(2 * th), np.sin(2 * th), np.cos(4 * th)]) * np.sqrt(v)[:, None]
        mode = np.linalg.lstsq(basis, st["m_tt"][sel] / np.sqrt(v), rcond=None)[0]
        w = v / v.sum()
        rows.append((np.sum(w * (a / r) ** 2), np.sum(w * (a / r) ** 4), mode[0], mode[1]))
    if len(rows) < 2:
        raise ValueError(f"springline_hoop: {len(rows)} of the rings {ring:g} m deep from {r_from:g} to {r_to:g} m hold 12 "
                         "particles or more, and the wall's value needs two: particles finer against the opening "
                         "(sample.mean_radius against opening.radius) or deeper rings")
    far2, far4, a0, a2 = np.array(rows).T
    c = np.linalg.lstsq(np.column_stack([np.ones_like(far2), far2]), a0, rcond=None)[0]
    d = np.linalg.lstsq(np.column_stack([np.ones_like(far4), far4]), a2, rcond=None)[0]
    return float(c.sum() + d.sum())


def profiles(static, model, center, p, params) -> pd.DataFrame:
    """ring_profiles of the static equilibrium: rings one Voronoi cell deep from the wall out to the boundary
    bands (a circle's wall; a horseshoe's half span)."""
    st = stresses(static, model.particles.radius, model.thickness, model.extra["porosity"], center)
    half = min(model.size) / 2 - (p["dynamic"]["band"] or 2.5 * p["sample"]["mean_radius"]) - p["sample"]["edge_length"]
    return ring_profiles(st, params["opening_half_width"], half, p["sample"]["edge_length"])


def ejection(run_dir, p, model, final, bonds, xy0, alive, line, T, support=None):
    """Ejected fragments, their velocities and kinetic energy, and the energy demand per wall stretch: the metrics,
    the stretches' table and (fragment of each particle, the detached fragments the support holds). `support`: a
    supported run's (bonds, nodes) tables (analysis.drift_support.tables), or None."""
    n = len(final)
    intact = bonds.state.to_numpy(int) == 0
    pairs = bonds[["i", "j"]].to_numpy(int)
    frag = fragments(n, pairs, intact)
    mass = final.mass.to_numpy()
    v = final[["vx", "vy"]].to_numpy()
    anchored = np.unique(frag[np.unique(model.groups["boundary"])])
    normals = inward_normals(line)
    tree = cKDTree(line)
    s_line, perimeter = outline_arcs(line)
    stretches = p["dynamic"]["stretches"]
    moving = {}                      # detached fragment -> (members, mass, velocity, origin, outline point, inward speed)
    for f in np.setdiff1d(np.unique(frag[alive]), anchored):
        members = np.nonzero((frag == f) & alive)[0]
        mf = mass[members].sum()
        vf = (mass[members, None] * v[members]).sum(axis=0) / mf
        origin = (mass[members, None] * xy0[members]).sum(axis=0) / mf
        k = tree.query(origin)[1]
        inward = float(vf @ normals[k])
        if inward > p["dynamic"]["ejection_velocity"]:
            moving[int(f)] = (members, mf, vf, origin, k, inward)
    rows = []
    held = held_by_support(support, model, final, frag, alive) if support is not None else set()
    out = through_the_opening({f: m for f, m in moving.items() if f not in held}, frag, pairs, model.groups["wall"])
    loose = (frag, sorted(held - set(anchored.tolist())))   # detached rock resting on the support, moving or not
    for f in sorted(out):
        members, mf, vf, origin, k, inward = moving[f]
        rows.append({"fragment": f, "particles": len(members), "mass": mf / T, "vx": vf[0], "vy": vf[1],
                     "speed": float(np.hypot(*vf)), "inward_velocity": inward, "kinetic_energy": 0.5 * mf * (vf @ vf) / T,
                     "x": origin[0], "y": origin[1], "stretch": int(stretch_index(s_line[k], perimeter, stretches))})
    ej = pd.DataFrame(rows, columns=["fragment", "particles", "mass", "vx", "vy", "speed", "inward_velocity",
                                     "kinetic_energy", "x", "y", "stretch"])
    ej.to_csv(run_dir / "ejection.csv", index=False)
    length = perimeter / stretches
    per = []
    for k in range(stretches):
        sel = ej.stretch == k
        at = line[int((k + 0.5) * len(line) / stretches) % len(line)]
        energy = float(ej.kinetic_energy[sel].sum())
        per.append({"stretch": k, "s_start": k * length, "s_end": (k + 1) * length, "x": at[0], "y": at[1],
                    "ejected_mass": float(ej.mass[sel].sum()), "kinetic_energy": energy,
                    "energy_demand": energy / length / 1000.0})        # J/m over m of wall -> kJ/m2
    table = pd.DataFrame(per)
    table.to_csv(run_dir / "stretches.csv", index=False)
    total = float(ej.mass.sum())
    return ({"ejected_mass": total, "ejected_fragments": int(len(ej)),
            "ejection_velocity_max": float(ej.speed.max()) if len(ej) else 0.0,
            "ejection_velocity_mean": float(np.sum(ej.speed * ej.mass) / total) if total > 0 else 0.0,
            "ejected_kinetic_energy": float(ej.kinetic_energy.sum()), "energy_demand_max": float(table.energy_demand.max()),
            "ejection_rule": f"detached from the boundary over intact bonds, moving into the opening faster than "
                             f"{p['dynamic']['ejection_velocity']:g} m/s at the end of the run, and holding a particle of "
                             "the excavated wall or touching an ejected fragment that does",
            "stretch_length": length, "perimeter": perimeter}, table, loose)


def held_by_support(support, model, final, frag, alive) -> set:
    """The fragments touching a plate or the mesh (or shotcrete) at the end (a particle within a tenth of its radius
    of a head, or of a mesh or shotcrete node still tied to a head over intact segments: `support`, the run's
    (support_bonds.csv, support_nodes.csv) tables): the support holds them, moving or not, and the rock behind them
    has no way out through them."""
    bonds, nodes = support
    touching = nodes[drift_support.tied_to_a_plate(bonds, nodes, len(model.particles.radius))]
    d, k = cKDTree(touching[["x", "y"]].to_numpy()).query(final[["x", "y"]].to_numpy())
    near = alive & (d < 1.1 * final.r.to_numpy() + touching.r.to_numpy()[k])
    return {int(f) for f in np.unique(frag[near])}


def through_the_opening(moving: dict, frag, pairs, wall) -> set:
    """The moving fragments with a way out through the opening: those holding a particle of the excavated wall,
    then, repeatedly, those that touched (shared a bond, broken or not) a fragment already found. Rock deep in a
    shattered mass may move towards the opening, but it is not ejected while the rock in front of it stays."""
    out = {f for f in moving if np.any(np.isin(moving[f][0], wall))}
    fi, fj = frag[pairs[:, 0]], frag[pairs[:, 1]]
    cross = fi != fj
    neighbours = {}
    for a, b in zip(fi[cross], fj[cross]):
        neighbours.setdefault(int(a), set()).add(int(b))
        neighbours.setdefault(int(b), set()).add(int(a))
    front = list(out)
    while front:
        f = front.pop()
        for g in neighbours.get(f, ()):
            if g in moving and g not in out:
                out.add(g)
                front.append(g)
    return out


def frames(run_dir, model, alive) -> Path:
    """frames_raw -> frames/*.vtu and frames.pvd: the static stages (s_insitu, s_static, at time 0) and the dynamic
    frames, with the excavated particles left out."""
    run_dir = Path(run_dir)
    (run_dir / "frames").mkdir(exist_ok=True)
    pairs = model.bonds.pairs.astype(int)
    index = pd.read_csv(run_dir / "frames_raw" / "index.csv")
    tags = [("s_insitu", 0.0, np.ones(len(alive), bool)), ("s_static", 0.0, alive)]
    tags += [(f"f{k:03d}", float(t), alive) for t, k in zip(index.time, index.frame.astype(int))]
    listed = []
    for tag, t, show in tags:
        raw = run_dir / "frames_raw" / f"{tag}.csv"
        if not raw.exists():
            continue
        pts = pd.read_csv(raw)
        intact = pd.read_csv(run_dir / "frames_raw" / f"{tag}-bonds.csv").intact.to_numpy(int)
        ids = np.nonzero(show)[0]
        renum = -np.ones(len(alive), int)
        renum[ids] = np.arange(len(ids))
        use = show[pairs[:, 0]] & show[pairs[:, 1]]
        write_frame(run_dir / "frames" / f"{tag}.vtu", pts[["x", "y"]].to_numpy()[ids], model.particles.radius[ids],
                    pts[["vx", "vy"]].to_numpy()[ids], model.particles.cell[ids].astype(int), renum[pairs[use]],
                    1 - intact[use], model.bonds.joint[use].astype(int))
        if tag.startswith("f"):
            listed.append((t, f"frames/{tag}.vtu"))
    if "support" in model.extra:
        support_frames(run_dir, model, [tag for tag, _, _ in tags], {path: t for t, path in listed})
    return write_pvd(run_dir / "frames.pvd", listed or [(0.0, "frames/s_static.vtu")])


def support_frames(run_dir: Path, model, tags, times) -> Path | None:
    """frames_raw/<tag>-support*.csv -> frames/support_<tag>.vtu and support.pvd: the bolts' and mesh's (or
    shotcrete's) nodes (point data: kind 0 bolt, 1 plate, 2 mesh, 3 shotcrete; velocity) and their bars and mesh or
    shotcrete segments as lines (cell data: kind 0 bar, 2 mesh, 3 shotcrete; state 0 intact, 1 parted; tension, N;
    yielded 1 once plastic). Grout and adhesion, node to rock, are not drawn."""
    import meshio

    from ..support import BOND_ADHESION, BOND_GROUT

    spec = model.extra["support"]
    n_rock = len(model.particles.radius)
    kind = np.asarray(spec["bonds"]["kind"], int)
    lines = ~np.isin(kind, [BOND_GROUT, BOND_ADHESION])
    pairs = np.column_stack([spec["bonds"]["i"], spec["bonds"]["j"]])[lines] - n_rock
    listed = []
    for tag in tags:
        raw = run_dir / "frames_raw" / f"{tag}-support.csv"
        if not raw.exists():
            continue
        nodes, state = pd.read_csv(raw), pd.read_csv(run_dir / "frames_raw" / f"{tag}-support-bonds.csv")
        pts = np.column_stack([nodes.x, nodes.y, np.zeros(len(nodes))])
        vel = np.column_stack([nodes.vx, nodes.vy, np.zeros(len(nodes))])
        s = state[lines]
        path = run_dir / "frames" / f"support_{tag}.vtu"
        meshio.Mesh(pts, [("line", pairs)], point_data={"kind": np.asarray(spec["nodes"]["kind"], int), "velocity": vel,
                                                         "radius": np.asarray(spec["nodes"]["radius"], float)},
                    cell_data={"kind": [kind[lines]], "state": [s.state.to_numpy(int)], "tension": [s.tension.to_numpy()],
                               "yielded": [(s.plastic.to_numpy() > 0).astype(int)]}).write(path)
        if f"frames/{tag}.vtu" in times:
            listed.append((times[f"frames/{tag}.vtu"], f"frames/support_{tag}.vtu"))
    return write_pvd(run_dir / "support.pvd", listed) if listed else None
