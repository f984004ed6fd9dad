"""One module per test family; each turns a validated Case into a run spec for YADE."""
import importlib

KINDS = ("wave1d", "static", "bar2d")


def builder(kind: str):
    """The module that builds run specs and metrics for case ``kind`` (imported when first asked for:
    a 1D run need not load the 2D sample generator)."""
    if kind not in KINDS:
        raise KeyError(f"unknown case kind {kind!r}; known: {', '.join(KINDS)}")
    return importlib.import_module(f"{__name__}.{kind}")
