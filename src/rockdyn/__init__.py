"""rockdyn: dynamic rock-mass modelling workflows on the open DEM code YADE.

Public API: load_case, run_case, check_case, and the error family in rockdyn.errors.
"""
__version__ = "0.1.0"

from .cases import load_case  # noqa: E402
from .errors import RockdynError, ConfigError, AdequacyError, YadeNotFound, RunFailed, Interrupted  # noqa: E402
from .runner import run_case, check_case  # noqa: E402

__all__ = ["load_case", "run_case", "check_case", "RockdynError", "ConfigError", "AdequacyError", "YadeNotFound",
           "RunFailed", "Interrupted"]
