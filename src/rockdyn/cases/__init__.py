"""One module per test family; each turns a validated Case into a run spec for YADE."""
from . import bar2d, static, wave1d

BUILDERS = {"wave1d": wave1d, "static": static, "bar2d": bar2d}


def builder(kind: str):
    """The module that builds run specs and metrics for case ``kind``."""
    return BUILDERS[kind]
