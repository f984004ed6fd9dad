"""The independent numpy checker: its own 1D lattice solver (lattice.py), the 1D spall analogue of a
bar2d case (spall.py), the static elastic solve of a bonded disc network with an opening (excavation.py)
and closed forms (analytic.py).

It shares no code with the YADE path (cases, engines.yade, samples, materials, analysis) and the YADE
path imports nothing of it; it reads only the validated case (and the paper's values, references/).
"""
from ..errors import ConfigError
from . import analytic, excavation, lattice, spall
from .lattice import CheckResult


MODELLED = ("wave1d", "bar2d")


def refuse_unmodelled(case) -> None:
    """ConfigError naming `kind` for a case the checker does not model (static tests)."""
    if case.kind not in MODELLED:
        raise ConfigError("kind", f"the checker models kinds {', '.join(MODELLED)}, got case {case.name} of kind {case.kind!r}")


def run(case) -> CheckResult:
    """A wave1d case on the 1D lattice; a bar2d case (P wave, free end) as its 1D spall analogue."""
    refuse_unmodelled(case)
    return spall.run(case) if case.kind == "bar2d" else lattice.run(case)


__all__ = ["analytic", "excavation", "run", "refuse_unmodelled", "CheckResult"]
