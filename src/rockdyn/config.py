"""Case files (TOML) -> validated parameters. Every error names the field and the allowed range.

A case is a TOML file with ``kind`` and ``name`` at the top and one table per part of the
model. The schemas below are the single source of truth for the fields, their units, defaults
and ranges; README's field reference is printed from them (``rockdyn fields``).
"""
from __future__ import annotations

import copy
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ._paths import data_dir
from .errors import ConfigError

REQUIRED = object()


@dataclass(frozen=True)
class Field:
    """One case-file field: type, default (or REQUIRED), allowed range, unit and meaning."""
    type: str                     # float | int | str | bool | material | joint | segments | gauges | table
    default: object = REQUIRED
    lo: float | None = None       # allowed range, with open/closed ends
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple = ()
    unit: str = ""
    doc: str = ""
    table: dict | None = None     # sub-schema when type == "table"

    def range_text(self) -> str:
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.lo is None and self.hi is None:
            return "any"
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{left}{lo}, {hi}{right}"


def _f(default=REQUIRED, lo=None, hi=None, lo_open=False, hi_open=False, unit="", doc=""):
    return Field("float", default, lo, hi, lo_open, hi_open, unit=unit, doc=doc)


JOINT_FIELDS = {
    "position": _f(lo=0, lo_open=True, unit="m", doc="distance of the joint from the left end; must lie inside a bond"),
    "angle": _f(0.0, lo=0, hi=50, unit="deg", doc="angle between the joint normal and the bar axis"),
    "properties": Field("joint", "voronoi", doc="named joint (paper Table 3: 'voronoi') or 'none' to give all values below"),
    "kn": _f(None, lo=0, lo_open=True, unit="Pa/m", doc="normal stiffness (overrides the named joint)"),
    "ks": _f(None, lo=0, lo_open=True, unit="Pa/m", doc="shear stiffness (overrides the named joint)"),
    "tensile_strength": _f(None, lo=0, unit="Pa", doc="tensile strength, inf allowed (overrides)"),
    "cohesion": _f(None, lo=0, unit="Pa", doc="cohesion, inf allowed (overrides)"),
    "friction_angle": _f(None, lo=0, hi=90, hi_open=True, unit="deg", doc="friction angle (overrides)"),
    "behaviour": Field("str", "brittle", choices=("brittle", "plastic"),
                       doc="at strength: 'brittle' breaks the bond (no residual cohesion or tension), "
                           "'plastic' caps the force (perfectly plastic, Sec. 5.2 shear failure)"),
}

WAVE1D = {
    "kind": Field("str", choices=("wave1d",), doc="case kind"),
    "name": Field("str", doc="case name, lower case letters, digits and '-'"),
    "description": Field("str", "", doc="free text"),
    "bar": Field("table", table={
        "wave": Field("str", "P", choices=("P", "S"), doc="P: axial motion only; S: transverse motion only"),
        "spacing": _f(lo=0, lo_open=True, unit="m", doc="particle (node) spacing; segment lengths must be multiples of it"),
        "area": _f(1.0, lo=0, lo_open=True, unit="m2", doc="cross-section (plane strain: bar height x 1 m)"),
        "segments": Field("segments", doc="list of {material, length}, left to right; material is a name "
                                          "from references/paper.toml (viscomax350, al7075t6, rock) or an inline "
                                          "table {density, young, poisson} or {density, bulk, shear}"),
        "right_end": Field("str", "viscous", choices=("viscous", "free"), doc="right boundary"),
    }),
    "joint": Field("table", None, table=JOINT_FIELDS, doc="optional single joint"),
    "input": Field("table", table={
        "frequency": _f(lo=0, lo_open=True, unit="Hz", doc="frequency f of the single pulse v = 0.5 PPV (1 - cos 2 pi f t), 0 <= t <= 1/f (Eq. 10)"),
        "ppv": _f(None, lo=0, lo_open=True, unit="m/s", doc="peak particle velocity; give exactly one of ppv, strain, stress"),
        "strain": _f(None, lo=0, lo_open=True, hi=0.1, doc="peak strain amplitude, v = C eps (Eq. 6)"),
        "stress": _f(None, lo=0, lo_open=True, unit="Pa", doc="peak stress amplitude of the incident wave, v = sigma / (rho C)"),
        "polarity": Field("str", "compression", choices=("compression", "tension"), doc="sign of a P pulse (S: ignored)"),
    }),
    "gauges": Field("gauges", doc="name = position (m); 'incident' and 'transmitted' are the ones analysed"),
    "run": Field("table", {}, table={
        "duration": _f(lo=0, lo_open=True, unit="s", doc="simulated time"),
        "dt_safety": _f(0.5, lo=0, hi=1, lo_open=True, doc="time step / critical time step of the lattice"),
        "samples_per_period": Field("int", 200, lo=10, hi=10000, doc="history samples per input period"),
        "threads": Field("int", 1, lo=1, hi=256, doc="YADE OpenMP threads (-j)"),
        "timeout": _f(1800.0, lo=0, lo_open=True, unit="s", doc="wall-clock limit of the YADE run"),
        "spectrum_threshold": _f(0.01, lo=0, hi=1, lo_open=True, hi_open=True,
                                 doc="highest significant frequency: last frequency where the input's amplitude spectrum exceeds this fraction of its peak"),
        "allow_coarse": Field("bool", False, doc="run even if spacing > lambda/10 (Eq. 1); recorded in metrics.json"),
    }),
}

SAMPLE_FIELDS = {
    "width": _f(lo=0, lo_open=True, unit="m", doc="sample width (x)"),
    "height": _f(lo=0, lo_open=True, unit="m", doc="sample height (y, the loading axis)"),
    "thickness": _f(1.0, lo=0, lo_open=True, unit="m", doc="out-of-plane thickness (plane strain; stresses are per this thickness)"),
    "mean_radius": _f(lo=0, lo_open=True, unit="m", doc="mean particle radius"),
    "radius_spread": _f(0.3, lo=0, hi=0.5, doc="radii uniform in mean_radius * [1 - spread, 1 + spread]"),
    "porosity": _f(0.18, lo=0.18, hi=0.5, doc="2D void fraction of the packing; a packing that does not relax is refused (small boxes, about 20 diameters, need 0.19)"),
    "packing_seed": Field("int", 1, lo=0, hi=2**31, doc="random seed of the packing"),
    "edge_length": _f(0.25, lo=0, lo_open=True, unit="m", doc="Voronoi mean edge length (Table 1: 0.25 m); at least 4 particle diameters"),
    "voronoi_seed": Field("int", 2, lo=0, hi=2**31, doc="Voronoi seed (Table 1: 2)"),
    "lloyd": Field("int", 3, lo=0, hi=50, doc="Lloyd relaxation sweeps (block uniformity)"),
    "bond_gap": _f(0.4, lo=0, hi=1, doc="neighbours bond when their surface gap <= bond_gap * mean of their radii"),
}

MICRO_FIELDS = {
    "bond_modulus": _f(lo=0, lo_open=True, unit="Pa", doc="intact bond modulus E_b: kn = E_b * 2 r_min T / (r_i + r_j)"),
    "shear_ratio": _f(lo=0, hi=1, doc="bond ks / kn"),
    "intact_tensile_strength": _f(lo=0, unit="Pa", doc="intact bond tensile strength (Table 2: inf)"),
    "intact_cohesion": _f(lo=0, unit="Pa", doc="intact bond cohesion (Table 2: 16 MPa)"),
    "intact_friction_angle": _f(lo=0, hi=90, hi_open=True, unit="deg", doc="intact bond friction angle (Table 2: 32)"),
    "joint_kn": _f(lo=0, lo_open=True, unit="Pa/m", doc="joint normal stiffness, in series with the bond (Table 3: 292 GPa/m)"),
    "joint_ks": _f(lo=0, lo_open=True, unit="Pa/m", doc="joint shear stiffness (Table 3: 135 GPa/m)"),
    "joint_tensile_strength": _f(lo=0, unit="Pa", doc="joint bond tensile strength (Table 3: 0.5 MPa, residual 0)"),
    "joint_cohesion": _f(lo=0, unit="Pa", doc="joint bond cohesion (Table 3: 16 MPa, residual 0)"),
    "joint_friction_angle": _f(lo=0, hi=90, hi_open=True, unit="deg", doc="joint friction angle, peak and residual (Table 3: 32)"),
}

STATIC = {
    "kind": Field("str", choices=("static",), doc="case kind"),
    "name": Field("str", doc="case name"),
    "description": Field("str", "", doc="free text"),
    "sample": Field("table", table=SAMPLE_FIELDS),
    "material": Field("table", {}, table={
        "rock": Field("material", "rock", doc="intact rock (density; elastic constants for reference)"),
        "micro": Field("str", "calibrated", doc="bond micro-parameters: 'calibrated' (workflows/materials/calibrated.toml), "
                                                "'table' (the paper's values mapped directly) or a path to a TOML file"),
        "override": Field("table", {}, table={k: Field(f.type, None, f.lo, f.hi, f.lo_open, f.hi_open, unit=f.unit, doc=f.doc)
                                               for k, f in MICRO_FIELDS.items()}, doc="micro-parameters to change for this case"),
    }),
    "test": Field("table", table={
        "type": Field("str", choices=("tension", "compression"), doc="direct tension or (confined) compression"),
        "confinement": _f(0.0, lo=0, hi=200e6, unit="Pa", doc="lateral stress held by servo-controlled walls (compression)"),
        "strain_rate": _f(lo=0, lo_open=True, hi=10, unit="1/s", doc="axial strain rate of the grips"),
        "max_strain": _f(lo=0, lo_open=True, hi=0.2, doc="axial strain at which the test stops"),
        "stop_drop": _f(0.0, lo=0, hi=1, doc="stop early once stress falls below this fraction of the peak (0: never)"),
        "damping": _f(0.2, lo=0, hi=1, hi_open=True, doc="YADE local (non-viscous) damping, quasi-static"),
        "density_scale": _f(1.0, lo=1, hi=1e8, doc="mass scaling for quasi-static runs"),
        "grip_depth": _f(None, lo=0, lo_open=True, unit="m", doc="depth of the bonded grip bands (default 2.5 mean radii)"),
    }),
    "run": Field("table", {}, table={
        "dt_safety": _f(0.3, lo=0, hi=1, lo_open=True, doc="time step / critical time step"),
        "threads": Field("int", 1, lo=1, hi=256, doc="YADE OpenMP threads (-j)"),
        "timeout": _f(3600.0, lo=0, lo_open=True, unit="s", doc="wall-clock limit of the YADE run"),
        "records": Field("int", 400, lo=10, hi=100000, doc="history samples over the test"),
    }),
}

BAR2D = {
    "kind": Field("str", choices=("bar2d",), doc="case kind"),
    "name": Field("str", doc="case name"),
    "description": Field("str", "", doc="free text"),
    "sample": Field("table", table=SAMPLE_FIELDS, doc="the bar: width = its length (x), height = the y period"),
    "material": STATIC["material"],
    "input": Field("table", table={
        "wave": Field("str", "P", choices=("P", "S"), doc="P: axial pulse; S: transverse pulse (y)"),
        "frequency": _f(lo=0, lo_open=True, unit="Hz", doc="single pulse v = 0.5 PPV (1 - cos 2 pi f t) (Eq. 10)"),
        "ppv": _f(lo=0, lo_open=True, unit="m/s", doc="peak particle velocity of the incident wave"),
    }),
    "bar": Field("table", {}, table={
        "right_end": Field("str", "viscous", choices=("viscous", "free"), doc="right boundary"),
        "gauges": Field("gauges", {"near": 2.0, "far": 6.0}, doc="name = x position (m) of a velocity gauge slab"),
        "band": _f(None, lo=0, lo_open=True, unit="m", doc="depth of the boundary bands (default 2.5 mean radii)"),
        "joint_criterion": Field("str", "bond", choices=("bond", "face"),
                                 doc="joint tensile failure per bond, or per Voronoi face: all bonds of a face open when the net normal force across it exceeds its strength"),
        "face_check_every": Field("int", 10, lo=1, hi=100000, doc="steps between face checks (joint_criterion = face)"),
    }),
    "run": Field("table", {}, table={
        "duration": _f(lo=0, lo_open=True, unit="s", doc="simulated time"),
        "dt_safety": _f(0.3, lo=0, hi=1, lo_open=True, doc="time step / critical time step"),
        "samples_per_period": Field("int", 100, lo=10, hi=10000, doc="history samples per input period"),
        "frames": Field("int", 8, lo=0, hi=1000, doc="ParaView frames over the run"),
        "threads": Field("int", 1, lo=1, hi=256, doc="YADE OpenMP threads (-j)"),
        "timeout": _f(3600.0, lo=0, lo_open=True, unit="s", doc="wall-clock limit of the YADE run"),
        "spectrum_threshold": _f(0.01, lo=0, hi=1, lo_open=True, hi_open=True, doc="as for wave1d (Eq. 1 check)"),
        "allow_coarse": Field("bool", False, doc="run even if the particle diameter > lambda/10 (Eq. 1)"),
    }),
}

SCHEMAS = {"wave1d": WAVE1D, "static": STATIC, "bar2d": BAR2D}


@dataclass
class Case:
    """A validated case: its kind, name, resolved parameters (defaults filled) and source file."""
    kind: str
    name: str
    params: dict
    source: str


# ------------------------------------------------------------------ loading
def case_path(name_or_path: str | Path) -> Path:
    """A case file path, or the name of a paper case in workflows/cases/."""
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise ConfigError("case", f"file {p} does not exist")
        return p
    paper_case = data_dir("cases") / f"{name_or_path}.toml"
    if not paper_case.exists():
        known = ", ".join(sorted(q.stem for q in data_dir("cases").glob("*.toml")))
        raise ConfigError("case", f"no case file or paper case named {name_or_path!r}; paper cases: {known}")
    return paper_case


def load_case(name_or_path, overrides: list[str] | dict | None = None) -> Case:
    """Read a case file (or paper case name), apply ``key=value`` overrides, validate."""
    path = case_path(name_or_path)
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("case", f"{path}: not valid TOML ({exc})") from None
    raw = apply_overrides(raw, overrides or [])
    return validate(raw, str(path))


def apply_overrides(raw: dict, overrides) -> dict:
    """Set dotted keys (``input.frequency=200``); values parse as TOML, else as plain strings."""
    raw = copy.deepcopy(raw)
    items = overrides.items() if isinstance(overrides, dict) else (_split(o) for o in overrides)
    for key, value in items:
        if isinstance(value, str):
            value = _parse_value(value)
        node = raw
        parts = key.split(".")
        for part in parts[:-1]:
            if part.isdigit() and isinstance(node, list):
                node = node[int(part)]
                continue
            if part == "material" and isinstance(node.get(part), str):
                node[part] = _named_material(node[part])   # set a field of a named material: copy it inline
            node = node.setdefault(part, {})
            if not isinstance(node, (dict, list)):
                raise ConfigError(key, "cannot set a sub-field of a value")
        last = parts[-1]
        if isinstance(node, list) and last.isdigit():
            node[int(last)] = value
        else:
            node[last] = value
    return raw


def _named_material(name: str) -> dict:
    from .references import paper

    library = paper()["materials"]
    if name not in library:
        raise ConfigError("material", f"unknown material {name!r}; known: {', '.join(sorted(library))}")
    return {k: v for k, v in library[name].items() if k in ("density", "young", "poisson", "bulk", "shear")}


def _split(item: str):
    if "=" not in item:
        raise ConfigError("--set", f"expected key=value, got {item!r}")
    key, value = item.split("=", 1)
    return key.strip(), value.strip()


def _parse_value(text: str):
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


# ------------------------------------------------------------------ validation
def validate(raw: dict, source: str = "<dict>") -> Case:
    """Check every field against its schema; fill defaults; return a Case."""
    if not isinstance(raw, dict) or "kind" not in raw:
        raise ConfigError("kind", f"missing; one of {', '.join(repr(k) for k in SCHEMAS)}")
    kind = raw["kind"]
    if kind not in SCHEMAS:
        raise ConfigError("kind", f"one of {', '.join(repr(k) for k in SCHEMAS)}, got {kind!r}")
    params = _table(raw, SCHEMAS[kind], "")
    if not re.fullmatch(r"[a-z0-9][a-z0-9-]*", params["name"]):
        raise ConfigError("name", f"lower case letters, digits and '-', got {params['name']!r}")
    _CROSS_CHECKS[kind](params)
    return Case(kind=kind, name=params["name"], params=params, source=source)


def _table(raw, schema, prefix):
    if not isinstance(raw, dict):
        raise ConfigError(prefix.rstrip(".") or "case", "must be a table")
    unknown = sorted(set(raw) - set(schema))
    if unknown:
        raise ConfigError(prefix + unknown[0], f"unknown field; allowed here: {', '.join(schema)}")
    out = {}
    for key, field in schema.items():
        name = prefix + key
        if key not in raw:
            if field.default is REQUIRED:
                raise ConfigError(name, f"missing ({field.doc or field.type})")
            default = copy.deepcopy(field.default)
            out[key] = _table(default, field.table, name + ".") if field.type == "table" and default is not None else default
            continue
        out[key] = _value(raw[key], field, name)
    return out


def _value(v, field: Field, name: str):
    t = field.type
    if t == "table":
        return _table(v, field.table, name + ".")
    if t in ("float", "int"):
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and not (t == "int" and not isinstance(v, int))
        if not ok:
            raise ConfigError(name, f"must be {'an integer' if t == 'int' else 'a number'} in {field.range_text()} {field.unit}, got {v!r}".rstrip())
        v = float(v) if t == "float" else int(v)
        if math.isnan(v) or not _in_range(v, field):
            raise ConfigError(name, f"must be in {field.range_text()} {field.unit}, got {v!r}".rstrip())
        return v
    if t == "bool":
        if not isinstance(v, bool):
            raise ConfigError(name, f"must be true or false, got {v!r}")
        return v
    if t == "str":
        if not isinstance(v, str):
            raise ConfigError(name, f"must be a string, got {v!r}")
        if field.choices and v not in field.choices:
            raise ConfigError(name, f"must be {field.range_text()}, got {v!r}")
        return v
    if t == "material":
        return v
    if t == "joint":
        if not isinstance(v, str):
            raise ConfigError(name, f"must be a joint name or 'none', got {v!r}")
        return v
    if t == "segments":
        if not isinstance(v, list) or not v:
            raise ConfigError(name, "must be a non-empty list of {material, length}")
        segs = []
        for i, seg in enumerate(v):
            sub = _table(seg, {"material": Field("material", doc="material name or inline table"),
                               "length": _f(lo=0, lo_open=True, unit="m")}, f"{name}.{i}.")
            segs.append(sub)
        return segs
    if t == "gauges":
        if not isinstance(v, dict) or not v:
            raise ConfigError(name, "must be a table of name = position (m)")
        for g, x in v.items():
            if not isinstance(x, (int, float)) or isinstance(x, bool) or x < 0:
                raise ConfigError(f"{name}.{g}", f"must be a position >= 0 m, got {x!r}")
        return {g: float(x) for g, x in v.items()}
    raise AssertionError(t)


def _in_range(v, f: Field) -> bool:
    if f.lo is not None and (v < f.lo or (f.lo_open and v == f.lo)):
        return False
    if f.hi is not None and (v > f.hi or (f.hi_open and v == f.hi)):
        return False
    return True


def _check_wave1d(p: dict) -> None:
    """Checks across fields, done before any run: materials, geometry, input amplitude."""
    from . import materials

    bar = p["bar"]
    length = 0.0
    for i, seg in enumerate(bar["segments"]):
        materials.elastic(seg["material"], f"bar.segments.{i}.material")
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
    j = p["joint"]
    if j is not None:
        if not 0 < j["position"] < length:
            raise ConfigError("joint.position", f"must be in (0, {length:g}) m, got {j['position']}")
        spec = None if j["properties"] == "none" else j["properties"]
        materials.joint(spec, j, "joint")
        if bar["wave"] == "S" and j["angle"] != 0:
            raise ConfigError("joint.angle", "must be 0 for an S wave (inclined joints are modelled for P waves)")
    for key in ("incident", "transmitted"):
        if key not in p["gauges"]:
            raise ConfigError(f"gauges.{key}", "missing; the analysis reads the incident and transmitted gauges")


def _check_sample(p: dict, prefix: str = "sample.") -> None:
    s = p["sample"]
    if s["edge_length"] < 8 * s["mean_radius"]:
        raise ConfigError(prefix + "edge_length", f"must be at least 4 particle diameters = {8 * s['mean_radius']:g} m, got {s['edge_length']}")
    for side in ("width", "height"):
        if s[side] < 10 * s["mean_radius"]:
            raise ConfigError(prefix + side, f"must be at least 10 mean radii = {10 * s['mean_radius']:g} m, got {s[side]}")


def _check_static(p: dict) -> None:
    _check_sample(p)
    from . import materials

    materials.elastic(p["material"]["rock"], "material.rock")
    if p["test"]["type"] == "tension" and p["test"]["confinement"] > 0:
        raise ConfigError("test.confinement", "must be 0 for a direct tension test")


def _check_bar2d(p: dict) -> None:
    _check_sample(p)
    for g, x in p["bar"]["gauges"].items():
        if not 0 < x < p["sample"]["width"]:
            raise ConfigError(f"bar.gauges.{g}", f"must be inside the bar (0, {p['sample']['width']:g}) m, got {x}")


_CROSS_CHECKS = {"wave1d": _check_wave1d, "static": _check_static, "bar2d": _check_bar2d}


def field_reference(kind: str) -> str:
    """Markdown table of every field of case kind `kind` (printed into README)."""
    rows = [f"### kind = \"{kind}\"", "", "| field | type | default | allowed | unit | meaning |", "|---|---|---|---|---|---|"]

    def walk(schema, prefix):
        for key, f in schema.items():
            name = prefix + key
            if f.type == "table":
                rows.append(f"| `[{name}]` | table | {'required' if f.default is REQUIRED else 'optional'} | | | {f.doc} |")
                walk(f.table, name + ".")
                continue
            default = "required" if f.default is REQUIRED else ("-" if f.default is None else repr(f.default))
            rows.append(f"| `{name}` | {f.type} | {default} | {f.range_text()} | {f.unit} | {f.doc} |")

    walk(SCHEMAS[kind], "")
    return "\n".join(rows) + "\n"


def toml_value(v) -> str:
    """A value written as TOML (for --set options generated by the workflow)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")
