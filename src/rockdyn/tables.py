"""Small helpers for the paper tables: Markdown from rows, deviations, pass/fail marks."""
from __future__ import annotations

import json
import math
from pathlib import Path


def load_metrics(run_dir) -> dict:
    """metrics.json of a finished run (YADE or checker)."""
    return json.loads((Path(run_dir) / "metrics.json").read_text())


def deviation(value: float, reference: float) -> float:
    """Relative deviation (value - reference) / |reference|."""
    return (value - reference) / abs(reference) if reference else math.nan


def mark(ok: bool) -> str:
    return "pass" if ok else "FAIL"


def fmt(v, digits: int = 6) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v):
            return "-"
        return f"{v:.{digits}g}"
    return "-" if v is None else str(v)


def markdown(columns: list[str], rows: list[list]) -> str:
    """A GitHub-style Markdown table."""
    out = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    out += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]
    return "\n".join(out) + "\n"
