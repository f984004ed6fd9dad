"""The declaration of metrics.json keys: each key's unit, meaning and when a run writes it (a `Metric`),
printed into README by `rockdyn metrics` as `rockdyn fields` prints the case fields, and held against real
runs by the tests (`differences`), so the reference and the code cannot drift apart.

A record (a nested table of metrics.json, e.g. "network") is a Metric with `keys`; the reference names its
keys `record.key`. A record is always written: where its `when` does not hold it is null.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class When:
    """When a run writes a key: the words the reference prints and the test `holds(params, engine)` on the
    case's validated parameters and the engine's name."""
    text: str
    holds: Callable[[dict, str], bool]


@dataclass(frozen=True)
class Metric:
    """One metrics.json key: its SI unit ('' for counts, ratios, flags and words), its meaning, when a run writes
    it (None: every run) and, for a record, its keys (name -> Metric)."""
    unit: str = ""
    doc: str = ""
    when: When | None = None
    keys: dict | None = None


def on_engines(names) -> When:
    """Written by the engines `names` only (the `engine` key's values)."""
    names = tuple(names)
    return When(f"engine = {' or '.join(repr(n) for n in names)}", lambda params, engine: engine in names)


def reference(kind: str, table: dict) -> str:
    """Markdown table of every metrics.json key of case kind `kind` (`table`: key -> Metric), printed into README."""
    rows = [f"### kind = \"{kind}\"", "", "| key | unit | meaning | when |", "|---|---|---|---|"]

    def walk(table, prefix):
        for key, m in table.items():
            when = m.when.text if m.when else ""
            rows.append(f"| `{prefix}{key}` | {m.unit} | {m.doc} | {when} |")
            if m.keys:
                walk(m.keys, f"{prefix}{key}.")

    walk(table, "")
    return "\n".join(rows) + "\n"


def differences(table: dict, metrics: dict, params: dict) -> tuple[set, set]:
    """A run's metrics against their declaration `table`: the keys it wrote that `table` does not declare, and those
    `table` declares for a case of validated `params` on the run's engine that it did not write."""
    have, want = _written(metrics), _expected(table, params, metrics["engine"])
    return have - want, want - have


def _written(metrics: dict, prefix: str = "") -> set:
    """The keys a metrics dict holds, a record's as `record.key` (a null record by its own name)."""
    out = set()
    for key, value in metrics.items():
        out |= _written(value, f"{prefix}{key}.") if isinstance(value, dict) else {prefix + key}
    return out


def _expected(table: dict, params: dict, engine: str, prefix: str = "") -> set:
    """The keys `table` says a run of a case with validated `params` on `engine` writes (as `_written` names them)."""
    out = set()
    for key, m in table.items():
        holds = m.when is None or m.when.holds(params, engine)
        if m.keys is not None:
            out |= _expected(m.keys, params, engine, f"{prefix}{key}.") if holds else {prefix + key}
        elif holds:
            out.add(prefix + key)
    return out
