"""Small helpers for the paper tables: Markdown from rows, deviations, pass/fail checks, and numbers in
the units engineers read.

The CSV tables keep SI (they are data). The Markdown tables show each number in its display unit: an SI
unit in brackets in a column header, "peak (Pa)", gives the unit of the numbers in that column; in a
column without one, a row label like "UCS (Pa)" gives the unit of the numbers in that row. markdown()
rewrites the bracket to the display unit, "peak (MPa)", and scales the numbers; show() does the same for
one value, with its unit: "36.48 MPa".
"""
from __future__ import annotations

import json
import math
import numbers
import re
from dataclasses import asdict, dataclass
from pathlib import Path

import pandas as pd

DIGITS = 4          # significant digits of a value shown in a table
PERCENT_DIGITS = 3  # ... and of a percentage (a deviation of 0.123 % against a 0.5 % tolerance),
PERCENT_DECIMALS = 3  # with no more decimals than this (-0.001 %, not -0.00115 %)

# SI unit of a stored value -> its display units (name, scale), smallest first. A column (or a single value)
# takes the largest display unit its largest |value| reaches, else the first: stresses in MPa, moduli
# (1 GPa and above) in GPa. "%" marks a ratio or relative deviation stored as a fraction (0.012 -> +1.2 %).
DISPLAY = {
    "Pa": (("MPa", 1e6), ("GPa", 1e9)),
    "Pa/m": (("GPa/m", 1e9),),
    "Pa s": (("kPa s", 1e3), ("MPa s", 1e6)),
    "%": (("%", 1e-2),),
}
PLAIN = ("m/s", "m/s2", "m", "kg", "J", "Hz", "1/s", "deg", "s")      # shown in their SI unit
UNIT_IN_LABEL = re.compile(r" \((?P<unit>[^()]+)\)")


def load_metrics(run_dir) -> dict:
    """metrics.json of a finished run (YADE or checker)."""
    return json.loads((Path(run_dir) / "metrics.json").read_text())


def deviation(value: float, reference: float) -> float:
    """Relative deviation (value - reference) / |reference|."""
    return (value - reference) / abs(reference) if reference else math.nan


def mark(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def number(v: float, digits: int = DIGITS, max_decimals: int | None = None) -> str:
    """v with `digits` significant digits in fixed point (3048, 21.89, 0.001240), without the trailing zeros
    of a value that is exactly that short (an input: 20, 0.24); exponent form only far from 1."""
    if v == 0 or not math.isfinite(v):
        return "0" if v == 0 else "-"
    if not 1e-4 <= abs(v) < 1e7 and max_decimals is None:
        return f"{v:.{digits - 1}e}"
    decimals = max(0, digits - 1 - math.floor(math.log10(abs(v))))
    text = f"{v:.{decimals if max_decimals is None else min(decimals, max_decimals)}f}"
    exact = abs(float(text) - v) <= 1e-12 * abs(v)
    return text.rstrip("0").rstrip(".") if "." in text and exact else text


def display_unit(unit: str, values=()) -> tuple[str, float]:
    """(display unit, scale) for numbers stored in SI `unit`, chosen by the largest |value|."""
    if unit not in DISPLAY:
        return unit, 1.0
    big = max((abs(v) for v in values if _is_number(v) and math.isfinite(v)), default=0.0)
    shown = DISPLAY[unit][0]
    for name, scale in DISPLAY[unit]:
        if big >= scale:
            shown = (name, scale)
    return shown


def show(value, unit: str = "", digits: int | None = None) -> str:
    """One value stored in SI `unit`, with its display unit: show(2.18892e10, "Pa") -> "21.89 GPa"."""
    if not _is_number(value):
        return _text(value)
    name, scale = display_unit(unit, [value])
    text = _scaled(value, scale, unit, digits)
    return f"{text} {name}" if name and text != "-" else text


def within(tolerance: float, unit: str = "%") -> str:
    """A tolerance as the tables show it: within(0.005) -> "± 0.5 %"."""
    return "± " + show(tolerance, unit, digits=2).lstrip("+")


def mean_sd(mean: float, sd: float, digits: int = 3, signed: bool = False) -> str:
    """"mean ± sd" over seeds: the mean to `digits` significant digits (with its sign when `signed`: a step or a
    difference), the standard deviation to 2; the mean alone when sd is NaN (one seed)."""
    shown = f"{mean:{'+' if signed else ''}.{digits}g}"
    return shown if not math.isfinite(sd) else f"{shown} ± {sd:.2g}"


def seeds_mean_sd(values, digits: int = 3) -> str:
    """mean_sd of `values`, one per seed (sd with ddof 1; a NaN among them gives NaN); "-" when there is none."""
    v = [float(x) for x in values]
    if not v:
        return "-"
    mean = sum(v) / len(v)
    sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else math.nan
    return mean_sd(mean, sd, digits)


def split_unit(label) -> tuple[str, str]:
    """("peak", "Pa") from "peak (Pa)": the label without its unit, and the unit (the last bracket holding a
    known unit); (label, "") if there is none."""
    found = [m for m in UNIT_IN_LABEL.finditer(label) if m["unit"] in DISPLAY or m["unit"] in PLAIN] if isinstance(label, str) else []
    if not found:
        return label, ""
    m = found[-1]
    return label[:m.start()] + label[m.end():], m["unit"]


def markdown(columns: list[str], rows: list[list]) -> str:
    """A GitHub-style Markdown table; numbers in the display unit of their column or, in a column without a
    unit, of their row's label (the first cell with a unit, like "UCS (Pa)")."""
    units = [split_unit(c)[1] for c in columns]
    col_scale = [display_unit(u, [r[j] for r in rows]) for j, u in enumerate(units)]
    header = [_relabel(c, u, col_scale[j][0]) for j, (c, u) in enumerate(zip(columns, units))]
    numeric = [all(_is_number(r[j]) for r in rows) for j in range(len(columns))]          # right-aligned
    out = [_row(header), "|" + "".join("---:|" if n else "---|" for n in numeric)]
    for row in rows:
        label = next((j for j, v in enumerate(row) if split_unit(v)[1]), None)
        row_unit = split_unit(row[label])[1] if label is not None else ""
        plain = [v for j, v in enumerate(row) if not units[j]]
        row_name, row_scale = display_unit(row_unit, plain)
        cells = [_relabel(v, row_unit, row_name) if j == label
                 else _scaled(v, col_scale[j][1], units[j]) if units[j]
                 else _scaled(v, row_scale, row_unit) for j, v in enumerate(row)]
        out.append(_row(cells))
    return "\n".join(out) + "\n"


def _row(cells: list[str]) -> str:
    """One Markdown table row; a | inside a cell (|T|) is escaped, a line break becomes a space."""
    return "| " + " | ".join(c.replace("|", "\\|").replace("\n", " ") for c in cells) + " |"


@dataclass
class Check:
    """One pass/fail check of a table: the checked value against its reference, both in SI `unit`."""
    table: str
    check: str
    value: float | bool
    reference: float | bool
    unit: str
    tolerance: str
    passed: bool


def write_checks(path, checks: list[Check]) -> None:
    """The checks of a table as CSV (SI), for the report's summary."""
    pd.DataFrame([asdict(c) for c in checks], columns=list(Check.__dataclass_fields__)).to_csv(path, index=False)


def read_checks(path) -> list[Check]:
    """The checks write_checks wrote."""
    frame = pd.read_csv(path, keep_default_na=False, dtype=str)
    return [Check(r["table"], r["check"], _parse(r["value"]), _parse(r["reference"]), r["unit"], r["tolerance"],
                  r["passed"] == "True") for r in frame.to_dict("records")]


def _parse(text: str):
    return text == "True" if text in ("True", "False") else float(text) if text else math.nan


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _text(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    return "-" if v is None else str(v)


def _scaled(v, scale: float, unit: str, digits: int | None = None) -> str:
    """The number v (SI `unit`) divided by its display scale, as text."""
    if isinstance(v, numbers.Integral) and not isinstance(v, bool) and scale == 1.0:
        return str(v)                                   # counts, seeds
    if not _is_number(v):
        return _text(v)
    if math.isnan(v):
        return "-"
    if unit == "%":                                     # mostly deviations: signed
        text = number(v / scale, digits or PERCENT_DIGITS, PERCENT_DECIMALS)
        return "+" + text if v > 0 else text
    return number(v / scale, digits or DIGITS)


def _relabel(label: str, unit: str, shown: str) -> str:
    """The label with its unit's bracket showing the display unit: "peak (Pa)" -> "peak (MPa)"."""
    if not unit:
        return label
    m = [m for m in UNIT_IN_LABEL.finditer(label) if m["unit"] == unit][-1]
    return f"{label[:m.start()]} ({shown}){label[m.end():]}"
