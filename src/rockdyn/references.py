"""The paper's values (references/paper.toml), read once and cached."""
import functools
import tomllib

from ._paths import data_dir


@functools.cache
def paper() -> dict:
    """All values typed in from Raffaldi & Loken (2016), with their table/figure and section."""
    with open(data_dir("references") / "paper.toml", "rb") as fh:
        return tomllib.load(fh)
