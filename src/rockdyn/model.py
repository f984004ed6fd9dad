"""The code-neutral model of a run: what a DEM code is asked to simulate, in arrays (SI units).

A kind module builds it from a case (`build(case) -> Model`); an engine's template writes it for its
code (YADE: params.json's "model", read by yade_scripts/*.py). Particles and bonds are arrays with a
dimension column count (positions (n, dim)); named groups are particle ids; loads, boundaries and
recorders are small typed records; `run` is the run control. `extra` holds the few kind-specific
settings a script needs that have no general home yet: keep it small.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

# array annotations: the dtype from_json gives the plain lists back
Floats = np.ndarray
Ints = np.ndarray
Bools = np.ndarray
_DTYPES = {"Floats": np.float64, "Ints": np.int64, "Bools": np.bool_}


@dataclass
class Particles:
    """Spheres (discs of a plane-strain monolayer when dim is 2): centres (m), radii (m), masses (kg),
    moments of inertia (kg m^2), Voronoi cell ids; `blocked`: the degrees of freedom no particle has
    (YADE's letters: 'zXY' = in-plane motion and spin only)."""
    positions: Floats
    radius: Floats
    mass: Floats
    inertia: Floats
    cell: Ints
    blocked: str = ""


@dataclass
class Bonds:
    """Bonded pairs (m, 2) of particle ids (i < j), joint (True) or intact rock (False), and the bond law's
    per-bond parameters `law`: kn, ks (N/m), tensile, cohesion (N), tan_friction (-), optional fragile (bool).
    `reach`: the distance over radii sum within which every listed pair lies (YADE's detection factor of the
    bonding step); `contact_young` (Pa) and `contact_friction_angle` (degrees): the stiffness and friction of
    contacts between particles that were never bonded (and of walls)."""
    pairs: Ints
    joint: Bools
    law: dict
    reach: float
    contact_young: float
    contact_friction_angle: float = 30.0


@dataclass
class ForceTable:
    """A force on each particle of `ids` along `direction` (unit vector), tabulated (times s, forces N per
    particle) and zero after the table ends."""
    ids: Ints
    times: Floats
    forces: Floats
    direction: Floats


@dataclass
class Velocity:
    """Particles `ids` with every degree of freedom blocked, moved at `velocity` (m/s)."""
    ids: Ints
    velocity: Floats


@dataclass
class ServoWalls:
    """Two frictionless walls normal to `axis` at `positions` (m; low side, high side) held at the normal
    stress `stress` (Pa, compression positive) by velocity control every `every` steps: wall velocity
    gain (force error) / (contact stiffness dt), at most `vmax` (m/s); the target ramps up over `ramp_steps`."""
    axis: int
    positions: Floats
    stress: float
    gain: float
    every: int
    ramp_steps: int
    vmax: float


@dataclass
class Dashpot:
    """Viscous boundary: a damping force -c v on each particle of `ids`, `coefficient` c per particle (N s/m)."""
    ids: Ints
    coefficient: Floats


@dataclass
class FreeFieldBoundary:
    """A viscous (Lysmer) boundary that holds static forces and lets a plane wave in: on each particle of `ids`,
    whose share of the boundary is `length` (m) with outward normal `normal` (n, dim),

        F = static + length T (-sigma_ff . n) + Cn ((v_ff - v) . n) n + Cs ((v_ff - v) . s) s

    `static` (n, dim; N) the in-situ reactions held, Cn = rho Cp length T and Cs = rho Cs length T (N s/m,
    `impedance_n`, `impedance_s`) the normal and shear dashpots, v_ff and sigma_ff (compression positive)
    the free field of the PlaneWave load (zero without one). On the boundary facing the source this is the
    stress input of Eq. 7 (2 rho C v_in - rho C v); on the far side a plain dashpot; along the sides it
    keeps the plane wave plane.

    `stiffness_n`, `stiffness_s` (N/m per particle; empty: none): the far field's springs of a viscous-spring
    boundary, over the dynamic stage, on the particle's displacement since the stage began less the free field's,
    - (kn (d . n) n + ks (d . s) s): the rock mass the boundary stands for resists the model's closure as a
    dead load cannot."""
    ids: Ints
    normal: Floats
    length: Floats
    static: Floats
    impedance_n: Floats
    impedance_s: Floats
    stiffness_n: Floats = field(default_factory=lambda: np.zeros(0))
    stiffness_s: Floats = field(default_factory=lambda: np.zeros(0))


@dataclass
class PlaneWave:
    """A plane wave through the model (its free field): particle velocity v(t - (x . k - origin)/speed) along
    `polarisation` (P: = k; S: normal to k), travelling along unit `direction` k at `speed` (m/s); v(t) is
    Eq. 10's single pulse 0.5 PPV (1 - cos 2 pi f t) over 1/f (cycles = 0) or `cycles` sine cycles
    PPV sin 2 pi f t. Its stress (compression positive) is rho C v (k k + lateral (I - k k)) for P
    (lateral = nu / (1 - nu), plane strain) and rho C v (k p + p k) for S; `density` rho (kg/m3)."""
    wave: str
    direction: Floats
    polarisation: Floats
    speed: float
    density: float
    lateral: float
    origin: float
    ppv: float
    frequency: float
    cycles: int = 0


@dataclass
class Periodic:
    """A periodic cell of edge lengths `lengths` (m) per axis (dim values)."""
    lengths: Floats


@dataclass
class Recorder:
    """What a run records: `what` (e.g. 'slab_velocity': the mass-weighted velocity of each group in
    `groups`), every `every` steps, or at `times` (s)."""
    what: str
    groups: list = field(default_factory=list)
    every: int = 0
    times: Floats = field(default_factory=lambda: np.zeros(0))


@dataclass
class Run:
    """Run control: time step dt (s), the critical one it is a fraction dt_safety of, steps (at most),
    local (non-viscous) damping (-)."""
    dt: float
    dt_critical: float
    dt_safety: float
    steps: int
    damping: float = 0.0


RECORDS = {c.__name__: c for c in (ForceTable, Velocity, ServoWalls, Dashpot, FreeFieldBoundary, PlaneWave, Periodic, Recorder)}


@dataclass
class Model:
    """A run for any DEM code. `size`: the sample's nominal extent per axis (m); `thickness`: the out-of-plane
    thickness (m) stresses of a plane-strain model (dim 2) are per; `groups`: name -> particle ids;
    `loads`, `boundaries`, `recorders`: lists of the records above; `extra`: kind-specific settings."""
    particles: Particles
    bonds: Bonds
    groups: dict
    loads: list
    boundaries: list
    recorders: list
    run: Run
    size: Floats
    thickness: float | None = None
    extra: dict = field(default_factory=dict)

    @property
    def dim(self) -> int:
        """2 or 3: the column count of the positions."""
        return self.particles.positions.shape[1]

    def of_type(self, records: str, cls) -> list:
        """The records of a type among loads, boundaries or recorders."""
        return [r for r in getattr(self, records) if isinstance(r, cls)]

    def to_json(self) -> dict:
        """Plain lists and numbers (records tagged with their "type"), as the engines' scripts read them."""
        return _plain(self)

    @classmethod
    def from_json(cls, d: dict) -> Model:
        return cls(particles=_record(Particles, d["particles"]), bonds=_record(Bonds, d["bonds"]),
                   groups={k: np.asarray(v, np.int64) for k, v in d["groups"].items()},
                   loads=[_tagged(r) for r in d["loads"]], boundaries=[_tagged(r) for r in d["boundaries"]],
                   recorders=[_tagged(r) for r in d["recorders"]], run=_record(Run, d["run"]),
                   size=np.asarray(d["size"], np.float64), thickness=d["thickness"], extra=d["extra"])


def _plain(value):
    if dataclasses.is_dataclass(value):
        out = {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        return dict(type=type(value).__name__, **out) if type(value).__name__ in RECORDS else out
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _record(cls, d: dict):
    """A dataclass from its plain form: annotated arrays back to numpy (law: its arrays)."""
    kw = {}
    for f in dataclasses.fields(cls):
        if f.name not in d and f.default_factory is not dataclasses.MISSING:
            d = dict(d, **{f.name: f.default_factory()})      # a field newer than the run folder: its default
        v = d[f.name]
        if f.type in _DTYPES:
            v = np.asarray(v, _DTYPES[f.type])
        elif f.name == "law":
            v = {k: np.asarray(a) for k, a in v.items()}
        kw[f.name] = v
    return cls(**kw)


def _tagged(d: dict):
    return _record(RECORDS[d["type"]], d)
