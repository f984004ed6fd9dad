"""The independent numpy checker: its own 1D lattice solver (lattice.py), the 1D spall analogue of a
bar2d case (spall.py) and closed forms (analytic.py).

It shares no code with the YADE path (cases, engines.yade, samples, materials, analysis) and the YADE
path imports nothing of it; it reads only the validated case (and the paper's values, references/).
"""
from . import analytic, lattice, spall
from .lattice import CheckResult


def run(case) -> CheckResult:
    """A wave1d case on the 1D lattice; a bar2d case (P wave, free end) as its 1D spall analogue."""
    return spall.run(case) if case.kind == "bar2d" else lattice.run(case)


__all__ = ["analytic", "run", "CheckResult"]
