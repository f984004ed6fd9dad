"""Where the shipped data lives: inside the wheel (rockdyn/_data) or in a source checkout."""
from pathlib import Path

_PKG = Path(__file__).resolve().parent
_REPO = _PKG.parent.parent


def data_dir(name: str) -> Path:
    """Folder `name` ('references', 'yade_scripts', 'cases', 'materials', 'fidelity') of the installed package or checkout."""
    shipped = _PKG / "_data" / name
    if shipped.is_dir():
        return shipped
    checkout = {"cases": _REPO / "workflows" / "cases", "materials": _REPO / "workflows" / "materials",
                "fidelity": _REPO / "workflows" / "fidelity"}.get(name, _REPO / name)
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(f"rockdyn data folder {name!r} not found (looked in {shipped} and {checkout})")
