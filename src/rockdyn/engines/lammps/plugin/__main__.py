"""python -m rockdyn.engines.lammps.plugin: build rockdyn's LAMMPS plugin for the installed lammps wheel."""
from .. import find_lmp
from . import build

build(find_lmp())
