"""Ground support as bonded elements (issue 23, beyond the paper): rockbolts, grout and mesh in the bond law the
rock already uses (YADE's CohFrictPhys; rockdyn's LAMMPS plugin), so that one model carries rock and support.

A bolt is a row of steel nodes bonded end to end, one segment per pair of neighbours:
- a **bar segment** of length l is elastic-perfectly plastic in tension: stiffness E A / l, yield at fy A, and it
  ruptures when its plastic elongation reaches (rupture_strain - fy / E) L, L the bolt's free length: a bar necks in
  one place (free_bar), and that segment takes the whole bolt's ductility, the free bar's closed form, rupture at
  rupture_strain L. In compression it stays elastic;
  in shear it is elastic (G A / l): YADE 2023.02a's bond law cancels a bond's tension while it slides in shear, so
  a bar sliding at its shear strength would lose its pull; the bolt's dowel strength is left out.
- a **slider segment** (a yielding bolt: Roofex, D-bolt, cone bolt) yields at the bolt's yield_force and parts
  after slip_length of slip; the bar's segments beside it stay elastic below fy A.
- **grout** (or a friction anchor) ties a node to the rock beside it by a spring k_b l that slips at s_b l, in any
  direction of the plane, per length l of bolt the node stands for (k_b in Pa: N/m per m of bolt; s_b in N/m),
  never breaking. YADE carries it as a force element (rdyade.Grout), not as a bond (its law cancels a bond's
  tension while the bond slides).
- a **mesh segment** is a membrane: elastic to its strength (N per m of width) at its elongation at failure, then
  broken; no transverse stiffness (in compression the row of nodes stays elastic: it does not buckle).

- a **shotcrete segment** is a brittle strip of the layer: E t w / l along the wall, G t w / l across, cracking
  at ft t w in tension and in shear (no friction); its **adhesion** ties a node of the layer to the rock particle
  behind it over the node's share l of wall, a bond of the rock's own form (area l w; length t / 2 of shotcrete in
  series with the particle's radius of rock), parting at the adhesion strength times l w in tension or shear. No
  bending: the model's layer is a chain of nodes, an arch and a membrane, not a plate.

Element forces are per element; `per` (the number of elements the model's row stands for) scales stiffness,
strength and mass alike. In plane strain a row of bolts at out-of-plane spacing s in a model of thickness T stands
for T / s bolts (`per = T / s`); mesh of width T stands for T metres of mesh.
Each returns one bond's law, the keys of rockdyn.model.Bonds.law plus `rupture` (m of plastic elongation at
which the bond parts; inf: never).
"""
from __future__ import annotations

import math

from .config import Field, number
from .errors import ConfigError

# the kinds of a supported drift's bonds and nodes (support_bonds.csv, support_nodes.csv `kind`)
BOND_BAR, BOND_GROUT, BOND_MESH, BOND_SHOTCRETE, BOND_ADHESION = 0, 1, 2, 3, 4
NODE_BOLT, NODE_HEAD, NODE_MESH, NODE_SHOTCRETE = 0, 1, 2, 3

STEEL_POISSON = 0.3
NECK = 0.02      # in a free length the segments beside the neck yield this share higher (free_bar)
MESH_SHEAR = 1e-6    # a mesh segment's shear stiffness over its axial one (mesh_segment)


POSITIVE = dict(lo=0, lo_open=True)
# the case-file fields of the elements, shared by the support kind (one element against its closed form) and the
# drift's [support] table
BOLT = {
    "type": Field("str", "rebar", choices=("rebar", "yielding"),
                  doc="rebar: elastic-perfectly plastic bar, rupture at rupture_strain; yielding: a slider yields at "
                      "yield_force and parts after slip_length (Roofex, D-bolt)"),
    "length": number(2.4, **POSITIVE, hi=50, unit="m", doc="bolt length"),
    "diameter": number(0.020, **POSITIVE, hi=0.2, unit="m", doc="bar diameter"),
    "young": number(200e9, **POSITIVE, unit="Pa", doc="steel Young's modulus"),
    "yield_stress": number(500e6, **POSITIVE, unit="Pa", doc="steel yield stress"),
    "rupture_strain": number(0.05, **POSITIVE, hi=1, doc="strain of the yielding length at rupture (above yield_stress / young)"),
    "density": number(7850.0, **POSITIVE, unit="kg/m3", doc="steel density"),
    "yield_force": number(None, **POSITIVE, unit="N", doc="yielding bolt: the slider's resisting force (below the bar's yield force)"),
    "slip_length": number(None, **POSITIVE, hi=10, unit="m", doc="yielding bolt: the slip after which it parts"),
}
GROUT = {
    "shear_stiffness": number(1e9, **POSITIVE, unit="Pa", doc="k_b: shear stiffness per metre of bolt (N/m per m)"),
    "shear_strength": number(50e3, **POSITIVE, unit="N/m", doc="s_b: the bond's shear strength per metre of bolt"),
}
MESH = {
    "strength": number(50e3, **POSITIVE, unit="N/m", doc="tensile strength per metre of width"),
    "elongation": number(0.1, **POSITIVE, hi=1, doc="strain at that strength (elastic to failure)"),
    "mass": number(4.0, **POSITIVE, unit="kg/m2", doc="mass per square metre of mesh"),
}

SHOTCRETE = {
    "thickness": number(0.075, **POSITIVE, hi=1, unit="m", doc="layer thickness"),
    "young": number(25e9, **POSITIVE, unit="Pa", doc="Young's modulus of the shotcrete"),
    "poisson": number(0.2, lo=0, hi=0.5, hi_open=True, doc="Poisson's ratio of the shotcrete"),
    "tensile_strength": number(3e6, **POSITIVE, unit="Pa", doc="tensile (and shear) strength at which a segment cracks"),
    "adhesion": number(1.0e6, **POSITIVE, unit="Pa",
                       doc="bond strength to the rock, in tension and shear (NIOSH measured 0.44-1.58 MPa from 1 to 90 days: references/support.toml)"),
    "density": number(2300.0, **POSITIVE, unit="kg/m3", doc="density of the shotcrete"),
}


def check_bolt(b: dict, prefix: str = "bolt") -> None:
    """Refuse a bolt whose rupture strain is below its yield strain, or a yielding bolt without (or above the bar's
    strength in) its slider."""
    if not b["rupture_strain"] > b["yield_stress"] / b["young"]:
        raise ConfigError(f"{prefix}.rupture_strain", f"must exceed yield_stress / young = {b['yield_stress'] / b['young']:g} "
                                                      f"(the strain at yield), got {b['rupture_strain']:g}")
    if b["type"] == "yielding":
        for key in ("yield_force", "slip_length"):
            if b[key] is None:
                raise ConfigError(f"{prefix}.{key}", f"is needed by a yielding bolt ({prefix}.type = 'yielding')")
        fy = b["yield_stress"] * bar_area(b)
        if not b["yield_force"] < fy:
            raise ConfigError(f"{prefix}.yield_force", f"must be below the bar's yield force yield_stress * area = "
                                                       f"{fy:.6g} N, got {b['yield_force']:g}")


def bar_area(bolt: dict) -> float:
    """Cross-section (m^2) of the bar, pi d^2 / 4."""
    return math.pi * bolt["diameter"] ** 2 / 4


def bar_segment(bolt: dict, length: float, per: float = 1.0) -> dict:
    """A segment of `length` (m) of the bar of `bolt` (diameter, young, yield_stress, rupture_strain, length)."""
    ea = bolt["young"] * bar_area(bolt) * per
    fy = bolt["yield_stress"] * bar_area(bolt) * per
    plastic = max(0.0, bolt["rupture_strain"] - bolt["yield_stress"] / bolt["young"]) * bolt["length"]
    return {"kn": ea / length, "ks": ea / length / (2 * (1 + STEEL_POISSON)), "tensile": fy,
            "cohesion": math.inf, "tan_friction": 0.0, "fragile": False, "rupture": plastic}


def free_bar(bolt: dict, segments: int, per: float = 1.0) -> list[dict]:
    """The segments of a free (ungrouted) length: under one force a perfectly plastic row of equal segments would
    share the plastic flow at random, so the middle one is the neck: the others yield NECK higher and stay elastic,
    as a real bar necks in one place. A yielding bolt's slider (at the head) takes that part instead."""
    length = bolt["length"] / segments
    laws = [bar_segment(bolt, length, per) for _ in range(segments)]
    for k, law in enumerate(laws):
        if k != segments // 2 or bolt.get("type") == "yielding":
            law["tensile"] *= 1 + NECK
    if bolt.get("type") == "yielding":
        laws[-1] = slider_segment(bolt, length, per)
    return laws


def slider_segment(bolt: dict, length: float, per: float = 1.0) -> dict:
    """The yielding bolt's slider: the bar's stiffness, yield at yield_force (N), parting after slip_length (m)."""
    law = bar_segment(bolt, length, per)
    return dict(law, tensile=bolt["yield_force"] * per, rupture=bolt["slip_length"])


def grout_link(grout: dict, length: float, per: float = 1.0) -> dict:
    """The grout along `length` (m) of bolt (shear_stiffness k_b, Pa; shear_strength s_b, N/m): a shear spring
    k_b l that slips at s_b l. Its normal stiffness (across the bolt) is the same spring's."""
    k = grout["shear_stiffness"] * length * per
    return {"kn": k, "ks": k, "tensile": math.inf, "cohesion": grout["shear_strength"] * length * per,
            "tan_friction": 0.0, "fragile": False, "rupture": math.inf}


def mesh_segment(mesh: dict, length: float, width: float = 1.0) -> dict:
    """A segment of `length` (m) of mesh `width` (m) wide (strength N/m of width, elongation at failure):
    elastic to its strength at that elongation, then broken."""
    strength = mesh["strength"] * width
    kn = strength / (mesh["elongation"] * length)
    # no transverse stiffness: MESH_SHEAR of the axial, so that YADE's shear energy (0.5 Fs^2 / ks) stays defined
    return {"kn": kn, "ks": MESH_SHEAR * kn, "tensile": strength, "cohesion": math.inf,
            "tan_friction": 0.0, "fragile": True, "rupture": math.inf}


def shotcrete_segment(layer: dict, length: float, width: float = 1.0) -> dict:
    """A segment of `length` (m) of a shotcrete layer `width` (m) wide (thickness t, young E, poisson, tensile
    strength ft): kn = E t w / l, ks = kn / (2 (1 + nu)), brittle at ft t w in tension and in shear."""
    area = layer["thickness"] * width
    kn = layer["young"] * area / length
    return {"kn": kn, "ks": kn / (2 * (1 + layer["poisson"])), "tensile": layer["tensile_strength"] * area,
            "cohesion": layer["tensile_strength"] * area, "tan_friction": 0.0, "fragile": True, "rupture": math.inf}


def adhesion_link(layer: dict, length: float, width: float, rock_radius: float, rock_young: float) -> dict:
    """The bond of `length` (m) of layer, `width` (m) wide, to the rock particle of `rock_radius` (m) behind it,
    whose bonds have the modulus `rock_young` (Pa; rockdyn.materials.bond_table's E_b): area A = l w, stiffness A /
    (t / (2 E) + r / E_b) (half the layer's thickness of shotcrete in series with the particle's radius of rock, as
    the rock's bonds are E_b A / (r_i + r_j)), ks = kn / (2 (1 + nu)); brittle at the adhesion strength times A in
    tension and in shear."""
    area = length * width
    kn = area / (layer["thickness"] / (2 * layer["young"]) + rock_radius / rock_young)
    strength = layer["adhesion"] * area
    return {"kn": kn, "ks": kn / (2 * (1 + layer["poisson"])), "tensile": strength, "cohesion": strength,
            "tan_friction": 0.0, "fragile": True, "rupture": math.inf}


def shotcrete_mass(layer: dict, length: float, width: float = 1.0) -> float:
    """Mass (kg) of `length` (m) of the layer `width` (m) wide."""
    return layer["density"] * layer["thickness"] * length * width


def node_mass(bolt: dict, length: float, per: float = 1.0) -> float:
    """Steel mass (kg) of `length` (m) of the bar."""
    return bolt["density"] * bar_area(bolt) * length * per


# ------------------------------------------------------------------ a bolt in the drift (rockdyn.cases._drift_support)
def plastic_length(bolt: dict, grout: dict) -> float:
    """Length (m) of a fully grouted bar that yields where a crack crosses it: the grout carries the bar's yield
    force fy A away at its strength s_b on either side, 2 fy A / s_b, at most the bolt. A perfectly plastic bar
    localises its yield in one segment; that segment takes the ductility of this length, rupture at rupture_strain
    times it, whatever the segment's length (as free_bar's neck takes the free length's)."""
    return min(bolt["length"], 2 * bolt["yield_stress"] * bar_area(bolt) / grout["shear_strength"])


def grouted_nodes(bolt: dict, segments: int) -> list[int]:
    """The nodes (1 at the collar .. segments at the toe) grouted to the rock: all for a rebar; for a yielding bolt
    those of its toe anchor (anchor_length), at least the toe."""
    if bolt["type"] != "yielding":
        return list(range(1, segments + 1))
    seg = bolt["length"] / segments
    return [q for q in range(1, segments + 1) if q * seg >= bolt["length"] - bolt["anchor_length"] - 1e-9] or [segments]


def drift_bar(bolt: dict, grout: dict, segments: int, per: float = 1.0) -> list[dict]:
    """The bar segments of a bolt in the drift, head (plate) to toe. Rebar: every segment yields at fy A and ruptures
    at (rupture_strain - fy / E) times the plastic length (plastic_length). Yielding: the slider (slider_segment) on
    the segment that reaches the anchor, the rest of the bar NECK stronger, elastic."""
    length = bolt["length"] / segments
    if bolt["type"] != "yielding":
        plastic = max(0.0, bolt["rupture_strain"] - bolt["yield_stress"] / bolt["young"]) * plastic_length(bolt, grout)
        return [dict(bar_segment(bolt, length, per), rupture=plastic) for _ in range(segments)]
    laws = [bar_segment(bolt, length, per) for _ in range(segments)]
    for law in laws:
        law["tensile"] *= 1 + NECK
    laws[grouted_nodes(bolt, segments)[0] - 1] = slider_segment(bolt, length, per)
    return laws


def bolt_capacity(bolt: dict, grout: dict) -> dict:
    """A bolt's design capacity in the drift: force (N), displacement (m) and energy (J) to rupture. Rebar: yield
    at fy A over plastic_length, rupture at rupture_strain times it, energy fy A (u_r - u_y / 2); yielding: the
    slider's force over slip_length plus the free bar's elastic stretch, energy F slip + F u_el / 2."""
    ea = bolt["young"] * bar_area(bolt)
    if bolt["type"] == "yielding":
        force = bolt["yield_force"]
        elastic = force * (bolt["length"] - bolt["anchor_length"]) / ea
        return {"force": force, "displacement": elastic + bolt["slip_length"],
                "energy": force * bolt["slip_length"] + force * elastic / 2}
    force = bolt["yield_stress"] * bar_area(bolt)
    lp = plastic_length(bolt, grout)
    u_y, u_r = bolt["yield_stress"] / bolt["young"] * lp, bolt["rupture_strain"] * lp
    return {"force": force, "displacement": u_r, "energy": force * (u_r - u_y / 2)}


def mesh_capacity(mesh: dict) -> float:
    """Energy (J per m2 of mesh) a mesh stores stretched to failure: strength x elongation / 2."""
    return 0.5 * mesh["strength"] * mesh["elongation"]
