"""The independent numpy checker: its own 1D lattice solver (lattice.py) and closed forms (analytic.py).

It shares no code with the YADE path (cases, engine, analysis); it reads only the case file.
"""
from . import analytic
from .lattice import CheckResult, run

__all__ = ["analytic", "run", "CheckResult"]
