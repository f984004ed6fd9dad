"""Case files (TOML) -> validated parameters. Every error names the field and the allowed range.

A case is a TOML file with ``kind`` and ``name`` at the top and one table per part of the
model. The schemas below are the single source of truth for the fields, their units, defaults
and ranges; README's field reference is printed from them (``rockdyn fields``).
"""
from __future__ import annotations

import copy
import datetime
import json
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
        """The allowed range as an interval: '(0, inf)' excludes inf, '[0, inf]' allows it."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.lo is None and self.hi is None:
            return "any"
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{left}{lo}, {hi}{right}"


def _f(default=REQUIRED, lo=None, hi=None, lo_open=False, hi_open=False, unit="", doc="", inf_ok=False):
    """A float field; without an upper bound it must be finite, '(lo, inf)', unless `inf_ok` ('[lo, inf]')."""
    return Field("float", default, lo, hi, lo_open, hi_open or (hi is None and not inf_ok), unit=unit, doc=doc)


MAX_PARTICLES = Field("int", 4_000_000, lo=1, hi=10 ** 9,
                      doc="largest model to build (particles, estimated from the case before anything is allocated); "
                          "the machine's available memory is a limit too")

JOINT_FIELDS = {
    "position": _f(lo=0, lo_open=True, unit="m", doc="distance of the joint from the left end; must lie inside a bond"),
    "angle": _f(0.0, lo=0, hi=50, unit="deg", doc="angle between the joint normal and the bar axis"),
    "properties": Field("joint", "voronoi", doc="named joint (paper Table 3: 'voronoi') or 'none' to give all values below"),
    "kn": _f(None, lo=0, lo_open=True, unit="Pa/m", doc="normal stiffness (overrides the named joint)"),
    "ks": _f(None, lo=0, lo_open=True, unit="Pa/m", doc="shear stiffness (overrides the named joint)"),
    "tensile_strength": _f(None, lo=0, inf_ok=True, unit="Pa", doc="tensile strength, inf allowed (overrides)"),
    "cohesion": _f(None, lo=0, inf_ok=True, unit="Pa", doc="cohesion, inf allowed (overrides)"),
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
        "dt_safety": _f(0.5, lo=0.01, hi=1, doc="time step / critical time step of the lattice (a smaller one only lengthens the run; 5e-324 gave dt = 0)"),
        "samples_per_period": Field("int", 200, lo=10, hi=10000, doc="history samples per input period"),
        "threads": Field("int", 1, lo=1, hi=256, doc="YADE OpenMP threads (-j)"),
        "max_particles": MAX_PARTICLES,
        "timeout": _f(1800.0, lo=0, lo_open=True, unit="s", doc="wall-clock limit of the YADE run"),
        "spectrum_threshold": _f(0.01, lo=0, hi=1, lo_open=True, hi_open=True,
                                 doc="highest significant frequency: last frequency where the input's amplitude spectrum exceeds this fraction of its peak"),
        "allow_coarse": Field("bool", False, doc="run even if spacing > lambda/10 (Eq. 1); recorded in metrics.json"),
    }),
}

SAMPLE_FIELDS = {
    "width": _f(lo=0, lo_open=True, unit="m", doc="sample width (x); at least 10 mean radii and one Voronoi edge length"),
    "height": _f(lo=0, lo_open=True, unit="m", doc="sample height (y, the loading axis); at least 10 mean radii and one Voronoi edge length"),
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
    "intact_tensile_strength": _f(lo=0, inf_ok=True, unit="Pa", doc="intact bond tensile strength (Table 2: inf)"),
    "intact_cohesion": _f(lo=0, inf_ok=True, unit="Pa", doc="intact bond cohesion (Table 2: 16 MPa), inf allowed"),
    "intact_friction_angle": _f(lo=0, hi=90, hi_open=True, unit="deg", doc="intact bond friction angle (Table 2: 32)"),
    "joint_kn": _f(lo=0, lo_open=True, unit="Pa/m", doc="joint normal stiffness, in series with the bond (Table 3: 292 GPa/m)"),
    "joint_ks": _f(lo=0, lo_open=True, unit="Pa/m", doc="joint shear stiffness (Table 3: 135 GPa/m)"),
    "joint_tensile_strength": _f(lo=0, inf_ok=True, unit="Pa", doc="joint bond tensile strength (Table 3: 0.5 MPa, residual 0)"),
    "joint_cohesion": _f(lo=0, inf_ok=True, unit="Pa", doc="joint bond cohesion (Table 3: 16 MPa, residual 0)"),
    "joint_friction_angle": _f(lo=0, hi=90, hi_open=True, unit="deg", doc="joint friction angle, peak and residual (Table 3: 32)"),
}

STATIC = {
    "kind": Field("str", choices=("static",), doc="case kind"),
    "name": Field("str", doc="case name"),
    "description": Field("str", "", doc="free text"),
    "sample": Field("table", table=SAMPLE_FIELDS),
    "material": Field("table", {}, table={
        "rock": Field("material", "rock", doc="intact rock (density; elastic constants for reference)"),
        "micro": Field("str", "calibrated", doc="bond micro-parameters: 'table' (the paper's values mapped directly), the name of a file in "
                                                "workflows/materials/ ('calibrated': calibrated.toml) or a path (with a '/' or .toml) "
                                                "to a TOML file; the file's [micro] gives all ten micro-parameters below"),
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
        "grip_depth": _f(None, lo=0, lo_open=True, unit="m", doc="depth of the bonded grip bands (default 2.5 mean radii), below height/3"),
    }),
    "run": Field("table", {}, table={
        "dt_safety": _f(0.3, lo=0.01, hi=1, doc="time step / critical time step (a smaller one only lengthens the run)"),
        "threads": Field("int", 1, lo=1, hi=256, doc="YADE OpenMP threads (-j)"),
        "max_particles": MAX_PARTICLES,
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
        "band": _f(None, lo=0, lo_open=True, unit="m", doc="depth of the boundary bands (default 2.5 mean radii), below width/3"),
        "joint_criterion": Field("str", "bond", choices=("bond", "face"),
                                 doc="joint tensile failure per bond, or per Voronoi face: all bonds of a face open when the net normal force across it exceeds its strength"),
        "face_check_every": Field("int", 10, lo=1, hi=100000, doc="steps between face checks (joint_criterion = face)"),
    }),
    "run": Field("table", {}, table={
        "duration": _f(lo=0, lo_open=True, unit="s", doc="simulated time"),
        "dt_safety": _f(0.3, lo=0.01, hi=1, doc="time step / critical time step (a smaller one only lengthens the run)"),
        "samples_per_period": Field("int", 100, lo=10, hi=10000, doc="history samples per input period"),
        "frames": Field("int", 8, lo=0, hi=1000, doc="ParaView frames over the run"),
        "threads": Field("int", 1, lo=1, hi=256, doc="YADE OpenMP threads (-j)"),
        "max_particles": MAX_PARTICLES,
        "timeout": _f(3600.0, lo=0, lo_open=True, unit="s", doc="wall-clock limit of the YADE run"),
        "spectrum_threshold": _f(0.01, lo=0, hi=1, lo_open=True, hi_open=True, doc="as for wave1d (Eq. 1 check)"),
        "allow_coarse": Field("bool", False, doc="run even if the particle diameter > lambda/10 (Eq. 1)"),
    }),
}

SCHEMAS = {"wave1d": WAVE1D, "static": STATIC, "bar2d": BAR2D}

MATERIAL_FIELDS = {     # an inline material; values are checked by materials.elastic (which also reads named ones)
    "density": Field("float", None, unit="kg/m3", doc="density"),
    "young": Field("float", None, unit="Pa", doc="Young's modulus, with poisson"),
    "poisson": Field("float", None, doc="Poisson's ratio, with young"),
    "bulk": Field("float", None, unit="Pa", doc="bulk modulus, with shear"),
    "shear": Field("float", None, unit="Pa", doc="shear modulus, with bulk"),
}
GAUGE_POSITION = _f(lo=0, unit="m", doc="gauge position")

MATERIAL_FILE = {       # workflows/materials/*.toml, as `rockdyn calibrate` writes it; only [micro] is read
    "micro": Field("table", table=MICRO_FIELDS, doc="the bond micro-parameters"),
    **{part: Field("record", None, doc="written by rockdyn calibrate, not read") for part in ("targets", "achieved", "errors", "runs")},
}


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
    raw = read_toml(path, "case")
    raw = apply_overrides(raw, overrides or [])
    return validate(raw, str(path))


def read_toml(path: Path, field: str) -> dict:
    """The content of TOML file `path`; a missing file, a folder, a file that is not UTF-8 or not TOML is a
    ConfigError naming `field` (the case, a material file, a targets file)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(field, f"{path} is {'a folder' if path.is_dir() else 'missing'}; expected a TOML file")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise ConfigError(field, f"{path}: not UTF-8 text (byte {exc.object[exc.start]:#04x} at offset {exc.start}); TOML files are UTF-8") from None
    except (tomllib.TOMLDecodeError, ValueError) as exc:     # ValueError: e.g. an integer of more than 4300 digits
        raise ConfigError(field, f"{path}: not valid TOML ({exc})") from None
    except OSError as exc:
        raise ConfigError(field, f"{path}: cannot be read ({exc.strerror})") from None


def apply_overrides(raw: dict, overrides) -> dict:
    """Set dotted keys (``input.frequency=200``); values parse as TOML, else as plain strings.
    A list entry is addressed by its index (``bar.segments.0.length``)."""
    raw = copy.deepcopy(raw)
    items = overrides.items() if isinstance(overrides, dict) else (_split(o) for o in overrides)
    for key, value in items:
        if isinstance(value, str):
            value = _parse_value(value)
        node = raw
        parts = key.split(".")
        for depth, part in enumerate(parts):
            where = ".".join(parts[:depth]) or "the case"
            last = depth == len(parts) - 1
            if isinstance(node, list):
                if not (part.isdigit() and int(part) < len(node)):
                    raise ConfigError(key, f"{where} is a list of {len(node)}: give an index 0..{len(node) - 1}, got {part!r}")
                part = int(part)
            elif not isinstance(node, dict):
                raise ConfigError(key, f"{where} is a value ({_shown(node)}), it has no sub-field {part!r}")
            elif part == "material" and not last and isinstance(node.get(part), str):
                node[part] = _named_material(node[part], ".".join(parts[:depth + 1]))   # set a field of a named material: copy it inline
            if last:
                node[part] = value
            elif isinstance(node, dict):
                node = node.setdefault(part, {})
            else:
                node = node[part]
    return raw


def _named_material(name: str, field: str) -> dict:
    from .references import paper

    library = paper()["materials"]
    if name not in library:
        raise ConfigError(field, f"unknown material {name!r}; known: {', '.join(sorted(library))}")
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
    if not isinstance(kind, str) or kind not in SCHEMAS:
        raise ConfigError("kind", f"one of {', '.join(repr(k) for k in SCHEMAS)}, got {_shown(kind)}")
    params = _table(raw, SCHEMAS[kind], "")
    if not re.fullmatch(r"[a-z0-9][a-z0-9-]*", params["name"]):
        raise ConfigError("name", f"lower case letters, digits and '-', got {params['name']!r}")
    _CROSS_CHECKS[kind](params)
    return Case(kind=kind, name=params["name"], params=params, source=source)


def validate_table(raw: dict, schema: dict, prefix: str = "") -> dict:
    """Check a table against `schema` (field name -> Field), fill defaults; the validator of case files,
    for other TOML inputs too (material files: MATERIAL_FILE)."""
    return _table(raw, schema, prefix)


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
            raise ConfigError(name, f"must be {'an integer' if t == 'int' else 'a number'} in {_allowed(field)}, got {_shown(v)}")
        if t == "float" and isinstance(v, int) and abs(v) > 1e300:
            raise ConfigError(name, f"must be in {_allowed(field)}, got {_shown(v)}")
        v = float(v) if t == "float" else v
        if (t == "float" and math.isnan(v)) or not _in_range(v, field):
            raise ConfigError(name, f"must be in {_allowed(field)}, got {_shown(v)}")
        return v
    if t == "record":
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
        if isinstance(v, dict):     # inline: the known constants only; materials.elastic checks their values
            return {k: x for k, x in _table(v, MATERIAL_FIELDS, name + ".").items() if x is not None}
        if not isinstance(v, str):
            raise ConfigError(name, f"must be a material name or an inline table {{density, young, poisson}}, got {_shown(v)}")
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
        return {g: _value(x, GAUGE_POSITION, f"{name}.{g}") for g, x in v.items()}
    raise AssertionError(t)


def check_option(value, kind: str, field: str, option: str):
    """A command-line option checked like case field `field` (dotted) of `kind`: the same type and range;
    text is read as a number (Python's float or int). Errors name `option`."""
    spec = Field("table", table=SCHEMAS[kind])
    for part in field.split("."):
        spec = spec.table[part]
    if isinstance(value, str):
        try:
            value = int(value) if spec.type == "int" else float(value)
        except ValueError:
            raise ConfigError(option, f"must be {'an integer' if spec.type == 'int' else 'a number'} in "
                                      f"{_allowed(spec)}, got {_shown(value)}") from None
    return _value(value, spec, option)


def _in_range(v, f: Field) -> bool:
    if f.lo is not None and (v < f.lo or (f.lo_open and v == f.lo)):
        return False
    if f.hi is not None and (v > f.hi or (f.hi_open and v == f.hi)):
        return False
    if f.hi is None and f.hi_open and v == math.inf:       # '(lo, inf)': finite
        return False
    if f.lo is None and f.lo_open and v == -math.inf:
        return False
    return True


def _allowed(f: Field) -> str:
    """The allowed range with its unit: '(0, inf) Hz', '[1, 256]'."""
    return f"{f.range_text()} {f.unit}".rstrip()


def _shown(v) -> str:
    """A given value for a message, on one short line (a 400-digit integer is not printed whole)."""
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) > 10 ** 30:
        return f"an integer of about {round(v.bit_length() * math.log10(2))} digits"
    text = repr(v)
    return text if len(text) <= 80 else text[:60] + "..."


def _check_wave1d(p: dict) -> None:
    """Checks across fields, done before any run: size, materials, geometry, input amplitude."""
    from . import materials

    bar = p["bar"]
    length = math.fsum(seg["length"] for seg in bar["segments"])
    _check_size(length / bar["spacing"] + 1, "wave1d", "bar.spacing", f"spacing {bar['spacing']:g} m over the {length:g} m bar",
                p["run"]["max_particles"])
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
    """The sample's sizes against each other, its material, and its particle count against the budget."""
    from . import materials

    s = p["sample"]
    if s["edge_length"] < 8 * s["mean_radius"]:
        raise ConfigError(prefix + "edge_length", f"must be at least 4 particle diameters = {8 * s['mean_radius']:g} m, got {s['edge_length']}")
    for side in ("width", "height"):
        if s[side] < 10 * s["mean_radius"]:
            raise ConfigError(prefix + side, f"must be at least 10 mean radii = {10 * s['mean_radius']:g} m, got {s[side]}")
        if s[side] < s["edge_length"]:
            raise ConfigError(prefix + side, f"must be at least one Voronoi edge length = {s['edge_length']:g} m (narrower, the "
                                             f"cells span the sample and miss the edge length by 20 % or more), got {s[side]}")
    # solid area / mean disc area pi r^2 (1 + spread^2 / 3) (r uniform in mean_radius (1 +- spread)), as
    # width/r x height/r: a tiny radius gives inf particles, not r^2 = 0
    radius = s["mean_radius"]
    particles = (s["width"] / radius) * (s["height"] / radius) * (1 - s["porosity"]) / (math.pi * (1 + s["radius_spread"] ** 2 / 3))
    _check_size(particles, p["kind"], "sample.mean_radius",
                f"a {s['width']:g} x {s['height']:g} m sample of mean radius {s['mean_radius']:g} m", p["run"]["max_particles"])
    materials.elastic(p["material"]["rock"], "material.rock")
    materials.micro(p["material"]["micro"], p["material"]["override"])


def _check_static(p: dict) -> None:
    _check_sample(p)
    test, height = p["test"], p["sample"]["height"]
    if test["type"] == "tension" and test["confinement"] > 0:
        raise ConfigError("test.confinement", "must be 0 for a direct tension test")
    if test["grip_depth"] is not None and not test["grip_depth"] < height / 3:
        raise ConfigError("test.grip_depth", f"must be in (0, height/3) = (0, {height / 3:g}) m: the grips leave the middle "
                                             f"third of the sample, where the lateral walls act, got {test['grip_depth']}")


def _check_bar2d(p: dict) -> None:
    _check_sample(p)
    length, band = p["sample"]["width"], p["bar"]["band"]
    for g, x in p["bar"]["gauges"].items():
        if not 0 < x < length:
            raise ConfigError(f"bar.gauges.{g}", f"must be inside the bar (0, {length:g}) m, got {x}")
    if band is not None and not band < length / 3:
        raise ConfigError("bar.band", f"must be in (0, width/3) = (0, {length / 3:g}) m: the input and end bands leave "
                                      f"the middle third of the bar, got {band}")


_CROSS_CHECKS = {"wave1d": _check_wave1d, "static": _check_static, "bar2d": _check_bar2d}

# Host memory (bytes) per particle of building a run: the sample, its bonds, the run spec and params.json.
# Measured: peak RSS (getrusage) of load_case + spec + params.json text in a fresh process at two sizes of a
# case, the difference over the difference in particles: wave1d table5 at spacing 0.05 and 0.01 m (4001 and
# 20001 nodes: 47.0 and 89.3 MB); static ucs 3 x 3 and 6 x 6 m (5632 and 22529: 99.4 and 164.8 MB); bar2d
# spall 6 x 1 and 12 x 2 m (3801 and 15205: 166.1 and 360.4 MB; the network's static solve is most of it).
BYTES_PER_PARTICLE = {"wave1d": 2644, "static": 3874, "bar2d": 17036}
BONDS_PER_PARTICLE = {"wave1d": 1.0, "static": 2.6, "bar2d": 2.7}   # the same runs: 2.60-2.64, 2.68


def memory_available() -> float:
    """The machine's available memory (bytes): MemAvailable of /proc/meminfo (inf where there is none)."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024
    except OSError:
        pass
    return math.inf


def _check_size(particles: float, kind: str, field: str, what: str, max_particles: int) -> None:
    """Refuse a model above run.max_particles or above the available memory, before anything is allocated."""
    bonds = particles * BONDS_PER_PARTICLE[kind]
    need = particles * BYTES_PER_PARTICLE[kind]
    free = memory_available()
    if particles <= max_particles and need <= free:
        return
    limit = (f"above run.max_particles = {max_particles}" if particles > max_particles
             else f"above the {free / 2 ** 30:.3g} GiB of memory available (MemAvailable)")
    raise ConfigError(field, f"{what} gives about {particles:.3g} particles and {bonds:.3g} bonds, "
                             f"{need / 2 ** 30:.3g} GiB to build: {limit}")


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
    """A value written as TOML (for --set options generated by the workflow, and case files written by tests)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return repr(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else "inf" if v > 0 else "-inf")
    if isinstance(v, str):       # JSON's escapes are TOML's (control characters as \uXXXX); DEL too
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(v, (datetime.datetime, datetime.date, datetime.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{toml_key(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def toml_key(k: str) -> str:
    """A TOML key: bare when it can be, else quoted."""
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else toml_value(k)
