"""The drift's ground support (issue 23, beyond the paper): a [support] table and its layout in the model.

Rockbolts stand radially at `spacing` (m, along the wall) about the crown, over the stretch of perimeter within
`cover` degrees of the crown (seen from the opening's centre); the floor is never bolted. Each is rockdyn.support's
row of steel nodes, one node per particle diameter, from a head (the faceplate, just inside the opening) to the
toe: a rebar grouted over its length, a yielding bolt free along its length with a grouted toe anchor
(anchor_length) and its slider beside the anchor. Mesh, if any, is a row of nodes along the wall from the first
bolt to the last, each span a whole number of segments about a particle diameter long, bonded to the bolt heads
(the plates): the fragments between bolts load it through their contacts with its nodes. Shotcrete, instead of mesh,
is the same row with the layer's brittle segments (rockdyn.support.shotcrete_segment), each of its nodes (not the
plates, which bear on it) bonded to the rock particle it touches (adhesion_link), its nodes shrunk until no two
neighbours overlap as laid (_apart): one surface element or the other,
since a pair of nodes carries one bond (mesh-reinforced shotcrete would need two laws on one pair).

Plane strain: the model's thickness T stands for T / row_spacing bolts (per = T / row_spacing scales every bolt
element's stiffness, strength and mass) and for T metres of mesh; a bolt's answers are divided back by `per`.

Support is installed after excavation, before the wave: the nodes exist from the start, inert (no contact, no
bond, fixed), and at installation each moves with the rock particle it follows, its bonds are made force-free at
the positions of that moment, and the static stage settles again with it (yade_scripts/drift2d.py).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from .. import support
from ..support import (BOND_ADHESION, BOND_BAR, BOND_GROUT, BOND_MESH, BOND_SHOTCRETE, NODE_BOLT, NODE_HEAD,
                       NODE_MESH, NODE_SHOTCRETE)
from ..config import Field, number
from ..errors import ConfigError

LAW_KEYS = ("kn", "ks", "tensile", "cohesion", "tan_friction", "fragile", "rupture")
# a head's or mesh node's contact with the rock is this much softer than the rock's own (the contact material's
# Young's modulus over the rock's): a mesh bears on the rock through its wires, and a light node on a stiff contact
# would set the time step of the whole drift (at 1: 25 % shorter at default fidelity)
CONTACT_SOFTENING = 0.1
SHOTCRETE_GAP = 0.9     # neighbours on the shotcrete row keep this share of their distance as their radii's sum

SCHEMA = Field("table", {}, table={
    "bolts": Field("str", "none", choices=("none", "rebar", "yielding"),
                   doc="none (an unsupported drift), rebar (fully grouted) or yielding (free, a grouted toe anchor and a slider)"),
    "mesh": Field("bool", False, doc="mesh along the bolted wall, tied to the plates (needs bolts)"),
    "shotcrete": Field("bool", False, doc="a shotcrete layer along the bolted wall instead of mesh, bonded to the rock "
                                          "and held by the plates (needs bolts)"),
    "spacing": number(1.0, lo=0.2, hi=5, unit="m", doc="bolt spacing along the wall (a bolt at the crown, then every spacing)"),
    "row_spacing": number(1.0, lo=0.2, hi=5, unit="m", doc="bolt spacing along the drift (out of the plane)"),
    "cover": number(120.0, lo=0, hi=180, lo_open=True, unit="deg",
                    doc="bolted from the crown to this angle either side, seen from the opening's centre (90: to the springline)"),
    "design_factor": number(1.5, lo=1, hi=10, doc="the factor of safety a stretch must reach to hold (the verdict)"),
    "bolt": Field("table", {}, table={
        **{k: v for k, v in support.BOLT.items() if k != "type"},
        "anchor_length": number(0.5, lo=0, lo_open=True, hi=50, unit="m", doc="yielding bolt: its grouted toe anchor"),
        "plate_mass": number(5.0, lo=0, unit="kg", doc="mass of a faceplate"),
        "pretension": number(0.0, lo=0, unit="N", doc="tension set in the bolt's free length at installation (rebar: "
                                                       "its collar segment), below its yield or slider force"),
    }),
    "grout": Field("table", {}, table=support.GROUT),
    "mesh_properties": Field("table", {}, table=support.MESH),
    "shotcrete_properties": Field("table", {}, table=support.SHOTCRETE),
})


def check(p: dict) -> None:
    """The [support] fields against each other and the drift."""
    s = p["support"]
    if s["bolts"] == "none":
        for key in ("mesh", "shotcrete"):
            if s[key]:
                raise ConfigError(f"support.{key}", "needs bolts (support.bolts 'rebar' or 'yielding'): its plates hold it")
        return
    if s["mesh"] and s["shotcrete"]:
        raise ConfigError("support.shotcrete", "and support.mesh: one surface element or the other (a pair of nodes "
                                               "carries one bond: the model has no mesh-reinforced shotcrete)")
    if p["opening"]["shape"] == "none":
        raise ConfigError("support.bolts", "needs an opening (opening.shape 'circle' or 'horseshoe')")
    b = bolt_of(s)
    support.check_bolt(b, "support.bolt")
    if b["type"] == "yielding" and not b["anchor_length"] < b["length"]:
        raise ConfigError("support.bolt.anchor_length", f"must be below support.bolt.length = {b['length']:g} m, got {b['anchor_length']:g}")
    force = b["yield_force"] if b["type"] == "yielding" else b["yield_stress"] * support.bar_area(b)
    if not b["pretension"] < force:
        raise ConfigError("support.bolt.pretension", f"must be below the bolt's yield force {force:.6g} N, got {b['pretension']:g}")
    r = p["sample"]["mean_radius"]
    if b["length"] < 4 * r:
        raise ConfigError("support.bolt.length", f"must span at least two particle diameters ({4 * r:g} m), got {b['length']:g}")


def bolt_of(s: dict) -> dict:
    """The bolt of a [support] table with its type."""
    return dict(s["bolt"], type=s["bolts"])


def count(p: dict) -> int:
    """Nodes the support adds (an estimate for the memory check: the bolts at their longest)."""
    s = p["support"]
    if s["bolts"] == "none":
        return 0
    r = p["sample"]["mean_radius"]
    w = max(p["opening"]["radius"] * 2, p["opening"]["width"])
    bolts = int(math.pi * w * s["cover"] / 180 / s["spacing"]) + 2
    return int(bolts * (s["bolt"]["length"] / (2 * r) + 2) + (math.pi * w / (2 * r) if s["mesh"] or s["shotcrete"] else 0))


def _along(line: np.ndarray):
    """Arc length (m) of each outline point, the perimeter, and a function giving the point and the outward normal
    (into the rock) at an arc length."""
    closed = np.vstack([line, line[:1]])
    seg = np.hypot(*np.diff(closed, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    perimeter = s[-1]

    def at(arc):
        arc = arc % perimeter
        k = min(int(np.searchsorted(s, arc, side="right")) - 1, len(line) - 1)
        f = (arc - s[k]) / seg[k]
        point = closed[k] + f * (closed[k + 1] - closed[k])
        t = (closed[k + 1] - closed[k]) / seg[k]
        return point, np.array([t[1], -t[0]])                 # anticlockwise outline: the right-hand normal is outward
    return s[:-1], perimeter, at


def layout(p: dict, sample, gone: np.ndarray, line: np.ndarray, center, bond_young: float) -> dict | None:
    """The support's nodes and bonds (node ids follow the sample's particles), or None without bolts.

    Returns nodes (positions, radius, mass, kind, follows: the rock particle each moves with at installation,
    normal: the inward normal along which a head or mesh node is cleared off the rock, bolt), bonds (i, j, kind,
    bolt, the law's columns and ea: the bar's E A, from which the engine sets kn = E A / length at installation),
    bolts (head, toe, axis, the outline point), per and the critical time step (s) of the support. `pretension` (N)
    per bond: the tension the engine sets in the free length's bars at installation."""
    s = p["support"]
    if s["bolts"] == "none":
        return None
    b, grout, mesh, layer = bolt_of(s), s["grout"], s["mesh_properties"], s["shotcrete_properties"]
    surface = s["mesh"] or s["shotcrete"]
    T, r_mean = p["sample"]["thickness"], p["sample"]["mean_radius"]
    per = T / s["row_spacing"]
    n_rock = len(sample.r)
    rock_ids = np.nonzero(~gone)[0]
    tree = cKDTree(sample.positions[rock_ids])
    s_pts, perimeter, at = _along(line)
    crown = int(np.argmax(line[:, 1] - center[1] - 1e-9 * np.abs(line[:, 0] - center[0])))
    theta = np.degrees(np.arctan2(line[:, 1] - center[1], line[:, 0] - center[0]))
    rel = (s_pts - s_pts[crown] + perimeter / 2) % perimeter - perimeter / 2      # arc length from the crown
    off = np.abs((theta - 90 + 180) % 360 - 180)
    covered = rel[off <= s["cover"]]
    k_lo, k_hi = math.ceil(covered.min() / s["spacing"] - 1e-9), math.floor(covered.max() / s["spacing"] + 1e-9)
    if surface and k_hi - k_lo < 1:
        raise ConfigError("support.cover", f"bolts {s['spacing']:g} m apart over {s['cover']:g} degrees make a single "
                                           f"bolt: the {'mesh' if s['mesh'] else 'shotcrete'} needs two plates (widen "
                                           "the cover or close the spacing)")
    arcs = [s_pts[crown] + k * s["spacing"] for k in range(k_lo, k_hi + 1)]

    pos, rad, mass, kind, follows, normal, owner = [], [], [], [], [], [], []
    bonds = {"i": [], "j": [], "kind": [], "bolt": [], "ea": [], "pretension": [], **{k: [] for k in LAW_KEYS}}

    def node(xy, r, m, what, nrm, bolt):
        if what != NODE_BOLT:                                # a plate or mesh node: on the wall, off the rock
            xy = _clear(xy, nrm, r, tree, rock_ids, sample)
        pos.append(xy)
        rad.append(r)
        mass.append(m)
        kind.append(what)
        normal.append(nrm)
        owner.append(bolt)
        follows.append(int(rock_ids[tree.query(xy)[1]]))
        return n_rock + len(pos) - 1

    def bond(i, j, law, what, bolt, ea=0.0, pretension=0.0):
        bonds["i"].append(i)
        bonds["j"].append(j)
        bonds["kind"].append(what)
        bonds["bolt"].append(bolt)
        bonds["ea"].append(ea)
        bonds["pretension"].append(pretension)
        for k in LAW_KEYS:
            bonds[k].append(law[k])

    segments = max(2, round(b["length"] / (2 * r_mean)))
    seg = b["length"] / segments
    ea = b["young"] * support.bar_area(b) * per
    mesh_segments = max(1, math.ceil(s["spacing"] / (2 * r_mean))) if surface else 0
    r_mesh = s["spacing"] / mesh_segments / 2 if surface else seg / 2
    laws = support.drift_bar(b, grout, segments, per)
    anchored = support.grouted_nodes(b, segments)
    bolts, heads = [], []
    for k, arc in enumerate(arcs):
        point, out = at(arc)
        head = node(point - out * r_mesh, r_mesh, s["bolt"]["plate_mass"] * per + support.node_mass(b, seg / 2, per),
                    NODE_HEAD, -out, k)
        ids = [head]
        for q in range(1, segments + 1):
            xy = point + out * (q * seg - r_mesh)
            ids.append(node(xy, seg / 2, support.node_mass(b, seg if q < segments else seg / 2, per), NODE_BOLT, -out, k))
        for q, law in enumerate(laws):                       # the free length (to the first grouted node) pretensioned
            bond(ids[q], ids[q + 1], law, BOND_BAR, k, ea, b["pretension"] * per if q < anchored[0] else 0.0)
        for q in anchored:                                   # grout: node q stands for its length of bolt
            share = seg / 2 if q in (anchored[0], segments) else seg
            xy = np.asarray(pos[ids[q] - n_rock])
            bond(ids[q], _grout_partner(tree, rock_ids, sample, xy), support.grout_link(grout, share, per), BOND_GROUT, k)
        bolts.append({"head": head, "toe": ids[-1], "axis": out.tolist(), "x": float(point[0]), "y": float(point[1])})
        heads.append(head)
    if surface:
        width = T                                             # the model's row of mesh (or layer) is T metres of it
        if s["mesh"]:
            what, kind_node = BOND_MESH, NODE_MESH
            m_node = mesh["mass"] * 2 * r_mesh * width
            mesh_law = support.mesh_segment(mesh, 2 * r_mesh, width)
        else:
            what, kind_node = BOND_SHOTCRETE, NODE_SHOTCRETE
            m_node = support.shotcrete_mass(layer, 2 * r_mesh, width)

        def segment(i, j):
            """The law of the row's segment from node i to j: the mesh's at its nominal length; a shotcrete
            segment's at its length as laid out (the outline is jagged), the same on both engines."""
            if what == BOND_MESH:
                return mesh_law
            return support.shotcrete_segment(layer, float(np.hypot(*np.subtract(pos[i - n_rock], pos[j - n_rock]))), width)

        for a, (h0, h1) in enumerate(zip(heads[:-1], heads[1:])):
            mass[h0 - n_rock] += m_node / 2
            mass[h1 - n_rock] += m_node / 2
            prev = h0
            for q in range(1, mesh_segments):
                point, out = at(arcs[a] + q * s["spacing"] / mesh_segments)
                cur = node(point - out * r_mesh, r_mesh, m_node, kind_node, -out, -1)
                bond(prev, cur, segment(prev, cur), what, -1)
                if what == BOND_SHOTCRETE:                    # the layer's node bonded to the rock it lies on
                    rock = _touching(tree, rock_ids, sample, np.asarray(pos[cur - n_rock]))
                    bond(cur, rock, support.adhesion_link(layer, 2 * r_mesh, width, float(sample.r[rock]), bond_young),
                         BOND_ADHESION, -1)
                prev = cur
            bond(prev, h1, segment(prev, h1), what, -1)
    if s["shotcrete"]:
        _apart(pos, rad, kind, bonds, n_rock)
    contact_young = CONTACT_SOFTENING * bond_young
    dt = _critical_dt(np.array(mass), np.array(rad), np.array(kind), bonds, n_rock, bond_young, contact_young, r_mean)
    return {"nodes": {"positions": np.array(pos).tolist(), "radius": rad, "mass": mass, "kind": kind,
                      "follows": follows, "normal": np.array(normal).tolist(), "bolt": owner},
            "bonds": {k: (np.array(v, float).tolist() if k in LAW_KEYS + ("ea", "pretension") else v) for k, v in bonds.items()},
            "bolts": bolts, "per": per, "segment": seg, "mesh_segment": 2 * r_mesh if s["mesh"] else None,
            "shotcrete_segment": 2 * r_mesh if s["shotcrete"] else None,
            "capacity": support.bolt_capacity(b, grout), "mesh_capacity": support.mesh_capacity(mesh) if s["mesh"] else 0.0,
            "spacing": s["spacing"], "row_spacing": s["row_spacing"], "design_factor": s["design_factor"],
            "bolt_type": b["type"], "has_mesh": bool(s["mesh"]), "has_shotcrete": bool(s["shotcrete"]),
            "dt_critical": dt, "contact_young": contact_young,
            "rock_stiffness": _to_rock(bonds, n_rock)}


def _to_rock(bonds, n_rock) -> list:
    """Per rock particle (N/m): the stiffness of the grout and adhesion bonds that tie support nodes to it (its
    critical time step counts them)."""
    to_rock = np.isin(bonds["kind"], (BOND_GROUT, BOND_ADHESION))
    return np.bincount(np.asarray(bonds["j"], int)[to_rock], np.asarray(bonds["kn"], float)[to_rock],
                       minlength=n_rock).tolist()


def _clear(xy, inward, radius, tree, rock_ids, sample) -> np.ndarray:
    """xy (m) moved along the unit vector `inward` (into the opening) until the disc of `radius` (m) overlaps no rock
    particle left after excavation. YADE clears again at installation against the rock as it then is
    (rdyade.Support.install); LAMMPS moves the node with the rock from here (engines.lammps.drift)."""
    reach = radius + float(sample.r.max())
    for _ in range(20):
        near = rock_ids[tree.query_ball_point(xy, reach)]
        d = xy - sample.positions[near]
        gap = sample.r[near] + radius
        dist2 = np.einsum("ij,ij->i", d, d)
        over = dist2 < gap * gap
        if not over.any():
            break
        b = d[over, 0] * inward[0] + d[over, 1] * inward[1]    # |d + t n| = gap: t = -b + sqrt(b^2 - |d|^2 + gap^2)
        t = float(np.max(-b + np.sqrt(b * b - dist2[over] + gap[over] ** 2)))
        xy = xy + (t + 1e-6 * radius) * np.asarray(inward)
    return xy


def _apart(pos, rad, kind, bonds, n_rock) -> None:
    """Shrink the shotcrete nodes' radii (in place) until no two neighbours on the row overlap as laid: their radii
    sum to at most SHOTCRETE_GAP of their distance (a plate keeps its radius). The outline is jagged, so a segment
    can be shorter than its share of arc length, and a brittle segment that cracks between overlapping nodes would
    become a contact holding its overlap's energy at once. (The segments' laws are already those of their length as
    laid out.) (The mesh's nodes overlap as laid too, by up to 0.8 cm in
    drift.toml: a mesh segment parts in tension, past its elongation, and measured no such energy.)"""
    xy = np.asarray(pos)
    for i, j, what in zip(bonds["i"], bonds["j"], bonds["kind"]):
        if what != BOND_SHOTCRETE:
            continue
        d = float(np.hypot(*(xy[i - n_rock] - xy[j - n_rock])))
        ends = [q - n_rock for q in (i, j) if kind[q - n_rock] == NODE_SHOTCRETE]
        room = SHOTCRETE_GAP * d - sum(rad[q - n_rock] for q in (i, j) if kind[q - n_rock] != NODE_SHOTCRETE)
        for q in ends:
            rad[q] = min(rad[q], room / len(ends))


def _touching(tree, rock_ids, sample, xy) -> int:
    """The rock particle nearest to touching a disc at xy (m), whatever its radius: the smallest |xy - x| - r."""
    d, k = tree.query(xy, k=12)
    ids = rock_ids[k]
    return int(ids[np.argmin(d - sample.r[ids])])


def _grout_partner(tree, rock_ids, sample, xy) -> int:
    """The rock particle a bolt node is grouted to: the nearest whose disc the node lies outside of by a quarter of
    its radius. The engine gives the node the radius that makes the two touch (YADE's shear kinematics and torques
    agree only for touching spheres; a node is grouted to one particle and touches no other)."""
    d, k = tree.query(xy, k=12)
    for dist, idx in zip(d, k):
        rid = int(rock_ids[idx])
        if dist > 1.25 * sample.r[rid]:
            return rid
    return int(rock_ids[k[-1]])


def _critical_dt(mass, radius, kind, bonds, n_rock, young, contact_young, r_rock) -> float:
    """Critical time step (s) of the support nodes: Gershgorin, 2 sum k / m, over their bonds and, for a head or a
    mesh node, two contacts with rock particles of the mean radius, YADE's 2 E1 r1 E2 r2 / (E1 r1 + E2 r2)."""
    k = np.zeros(len(mass))
    for i, j, kn, ks in zip(bonds["i"], bonds["j"], bonds["kn"], bonds["ks"]):
        for node in (i, j):
            if node >= n_rock:
                k[node - n_rock] += max(kn, ks)
    touching = kind != NODE_BOLT
    r = radius[touching]
    k[touching] += 2 * 2 * young * r_rock * contact_young * r / (young * r_rock + contact_young * r)
    return float(2 / math.sqrt(np.max(2 * k / mass)))
