"""The generic validator of case files (TOML): a schema (field name -> Field) -> validated, typed
parameters. Every error names the field and the allowed range.

A case is a TOML file with ``kind`` and ``name`` at the top and one table per part of the model. Each
case kind's module (rockdyn.cases.<kind>) owns its schema, the single source of truth for its fields,
units, defaults and ranges; README's field reference is printed from them (``rockdyn fields``). This
module knows no kind: it reads TOML, applies --set overrides, checks values against a schema, and
holds the field types every kind shares (numbers, materials, gauges, the size budget).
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
    words: tuple = ()             # words a number field takes besides numbers, e.g. ("auto",)

    def range_text(self) -> str:
        """The allowed range as an interval: "(0, 1e+100]" is finite, "[0, inf]" allows inf; a field with
        words names them first: "'auto' or [1, 256]"."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        return "".join(f"{w!r} or " for w in self.words) + self.interval()

    def interval(self) -> str:
        """The numeric range alone, without the words."""
        if self.lo is None and self.hi is None:
            return "any"
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        return f"{left}{lo}, {hi}{right}"


LARGEST = 1e100    # no SI input of a rock model comes near; beyond it the arithmetic overflows (bar.area 6e296: inf stiffness)


def number(default=REQUIRED, lo=None, hi=None, lo_open=False, hi_open=False, unit="", doc="", inf_ok=False):
    """A float field; without an upper bound it is at most LARGEST, '(lo, 1e+100]', unless `inf_ok`: then inf
    (the model's 'unbreakable' or 'no limit') is allowed too, '[lo, inf]'."""
    if hi is None and not inf_ok:
        hi = LARGEST
    return Field("float", default, lo, hi, lo_open, hi_open, unit=unit, doc=doc)


def int_or(words: tuple, default=REQUIRED, lo=None, hi=None, unit="", doc=""):
    """An int field that also takes the given words (strings), e.g. YADE threads: an integer or "auto".
    A bad value is refused naming both: "must be 'auto' or an integer in [1, 256], got 0"."""
    return Field("int", default, lo, hi, unit=unit, doc=doc, words=tuple(words))


THREADS = int_or(("auto",), 1, lo=1, hi=256,
                 doc="YADE OpenMP threads (-j); 'auto': 2 for a model above rockdyn.engines.yade.AUTO_THREADS_ABOVE "
                     "particles (where 2 threads are faster, benchmarks/run.py), else 1")
MAX_PARTICLES = Field("int", 4_000_000, lo=1, hi=10 ** 9,
                      doc="largest model to build (particles, estimated from the case before anything is allocated); "
                          "the machine's available memory is a limit too")


MATERIAL_FIELDS = {     # an inline material; values are checked by materials.elastic (which also reads named ones)
    "density": Field("float", None, unit="kg/m3", doc="density"),
    "young": Field("float", None, unit="Pa", doc="Young's modulus, with poisson"),
    "poisson": Field("float", None, doc="Poisson's ratio, with young"),
    "bulk": Field("float", None, unit="Pa", doc="bulk modulus, with shear"),
    "shear": Field("float", None, unit="Pa", doc="shear modulus, with bulk"),
}
GAUGE_POSITION = number(lo=0, unit="m", doc="gauge position")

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
def validate_table(raw: dict, schema: dict, prefix: str = "") -> dict:
    """Check a table against `schema` (field name -> Field), fill defaults; the validator of case files
    (rockdyn.cases.validate), for other TOML inputs too (material files: materials.MATERIAL_FILE)."""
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
        if field.words and isinstance(v, str) and v in field.words:
            return v
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and not (t == "int" and not isinstance(v, int))
        if not ok:
            raise ConfigError(name, f"must be {_a_number(field)}, got {_shown(v)}")
        if t == "float" and isinstance(v, int) and abs(v) > 1e300:
            raise ConfigError(name, f"must be {_in(field)}, got {_shown(v)}")
        v = float(v) if t == "float" else v
        if (t == "float" and math.isnan(v)) or not _in_range(v, field):
            raise ConfigError(name, f"must be {_in(field)}, got {_shown(v)}")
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
                               "length": number(lo=0, lo_open=True, unit="m")}, f"{name}.{i}.")
            segs.append(sub)
        return segs
    if t == "gauges":
        if not isinstance(v, dict) or not v:
            raise ConfigError(name, "must be a table of name = position (m)")
        return {g: _value(x, GAUGE_POSITION, f"{name}.{g}") for g, x in v.items()}
    raise AssertionError(t)


def check_option(value, schema: dict, field: str, option: str):
    """A command-line option checked like field `field` (dotted) of a kind's `schema`: the same type and
    range; text is read as a number (Python's float or int). Errors name `option`."""
    spec = Field("table", table=schema)
    for part in field.split("."):
        spec = spec.table[part]
    if isinstance(value, str) and value not in spec.words:
        try:
            value = int(value) if spec.type == "int" else float(value)
        except ValueError:
            raise ConfigError(option, f"must be {_a_number(spec)}, got {_shown(value)}") from None
    return _value(value, spec, option)


def _in_range(v, f: Field) -> bool:
    if f.lo is not None and (v < f.lo or (f.lo_open and v == f.lo)):
        return False
    if f.hi is not None and (v > f.hi or (f.hi_open and v == f.hi)):
        return False
    return True


def _a_number(f: Field) -> str:
    """What a number field takes, for a type error: "a number in (0, 1e+100] Hz", "'auto' or an integer in [1, 256]"."""
    words = "".join(f"{w!r} or " for w in f.words)
    return f"{words}{'an integer' if f.type == 'int' else 'a number'} in {f.interval()} {f.unit}".rstrip()


def _in(f: Field) -> str:
    """What a number field takes, for a range error: "in [0, 1]", "'auto' or an integer in [1, 256]"."""
    return _a_number(f) if f.words else f"in {_allowed(f)}"


def _allowed(f: Field) -> str:
    """The allowed range with its unit: '(0, 1e+100] Hz', '[1, 256]', "'auto' or [1, 256]"."""
    return f"{f.range_text()} {f.unit}".rstrip()


def _shown(v) -> str:
    """A given value for a message, on one short line (a 400-digit integer is not printed whole)."""
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) > 10 ** 30:
        return f"an integer of about {round(v.bit_length() * math.log10(2))} digits"
    text = repr(v)
    return text if len(text) <= 80 else text[:60] + "..."


def memory_available() -> float:
    """The machine's available memory (bytes): MemAvailable of /proc/meminfo (inf where there is none)."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return float(line.split()[1]) * 1024
    except OSError:
        pass
    return math.inf


def check_size(particles: float, bytes_per_particle: float, bonds_per_particle: float, field: str, what: str,
               max_particles: int) -> None:
    """Refuse a model above run.max_particles or above the available memory, before anything is allocated
    (each kind states its measured bytes and bonds per particle)."""
    bonds = particles * bonds_per_particle
    need = particles * bytes_per_particle
    free = memory_available()
    if particles <= max_particles and need <= free:
        return
    limit = (f"above run.max_particles = {max_particles}" if particles > max_particles
             else f"above the {free / 2 ** 30:.3g} GiB of memory available (MemAvailable)")
    raise ConfigError(field, f"{what} gives about {particles:.3g} particles and {bonds:.3g} bonds, "
                             f"{need / 2 ** 30:.3g} GiB to build: {limit}")


def field_reference(kind: str, schema: dict) -> str:
    """Markdown table of every field of case kind `kind`, from its schema (printed into README)."""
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

    walk(schema, "")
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
