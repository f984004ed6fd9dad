"""Material properties: paper Tables 2-4 by name, or inline values, resolved to elastic constants.

Units: Pa, kg/m3, m/s, Pa/m for joint stiffness, degrees for friction angles.
"""
import math

from . import materialfile
from .errors import ConfigError
from .materialfile import MICRO_FIELDS
from .references import paper


def elastic(spec, field: str) -> dict:
    """Elastic constants of a material given by name (paper Tables 2 and 4) or inline.

    Inline needs ``density`` and either (``young``, ``poisson``) or (``bulk``, ``shear``).
    Returns density, young, poisson, bulk, shear, constrained modulus M, cp, cs, zp, zs (SI).
    """
    if isinstance(spec, str):
        library = paper()["materials"]
        if spec not in library:
            raise ConfigError(field, f"unknown material {spec!r}; known: {', '.join(sorted(library))} or an inline table")
        values = dict(library[spec])
    elif isinstance(spec, dict):
        values = dict(spec)
    else:
        raise ConfigError(field, "must be a material name or an inline table {density, young, poisson}")
    density = _positive(values, "density", field)
    if {"young", "poisson"} & set(values) and {"bulk", "shear"} & set(values):
        given = ", ".join(k for k in ("young", "poisson", "bulk", "shear") if k in values)
        raise ConfigError(field, f"give either (young, poisson) or (bulk, shear), not both: got {given}")
    if "young" in values and "poisson" in values:
        young = _positive(values, "young", field)
        poisson = _poisson(values, field)
        bulk = young / (3 * (1 - 2 * poisson))
        shear = young / (2 * (1 + poisson))
    elif "bulk" in values and "shear" in values:
        bulk = _positive(values, "bulk", field)
        shear = _positive(values, "shear", field)
        young = 9 * bulk * shear / (3 * bulk + shear)
        poisson = (3 * bulk - 2 * shear) / (2 * (3 * bulk + shear))
    else:
        raise ConfigError(field, "needs density and either (young, poisson) or (bulk, shear)")
    m = bulk + 4 * shear / 3
    cp, cs = math.sqrt(m / density), math.sqrt(shear / density)
    return {"density": density, "young": young, "poisson": poisson, "bulk": bulk, "shear": shear,
            "constrained": m, "cp": cp, "cs": cs, "zp": density * cp, "zs": density * cs}


def joint(spec, overrides: dict, field: str) -> dict:
    """Joint properties (paper Table 3 by name ``voronoi``, or inline) with per-case overrides.

    Returns kn, ks (Pa/m), tensile_strength, cohesion (Pa), friction_angle (deg).
    """
    keys = ("kn", "ks", "tensile_strength", "cohesion", "friction_angle")
    if isinstance(spec, str):
        library = paper()["joints"]
        if spec not in library:
            raise ConfigError(field, f"unknown joint {spec!r}; known: {', '.join(sorted(library))}")
        values = {k: library[spec][k] for k in keys}
    else:
        values = {}
    values.update({k: v for k, v in overrides.items() if k in keys and v is not None})
    for k in keys:
        if k not in values:
            raise ConfigError(f"{field}.{k}", "missing (give it, or name a joint from references)")
    for k in ("kn", "ks"):
        if not values[k] > 0:
            raise ConfigError(f"{field}.{k}", f"must be > 0 Pa/m, got {values[k]}")
    for k in ("tensile_strength", "cohesion"):
        if values[k] < 0:
            raise ConfigError(f"{field}.{k}", f"must be >= 0 Pa (inf allowed), got {values[k]}")
    if not 0 <= values["friction_angle"] < 90:
        raise ConfigError(f"{field}.friction_angle", f"must be in [0, 90) degrees, got {values['friction_angle']}")
    return values


def _positive(values, key, field):
    v = values.get(key)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not v > 0 or math.isinf(v):
        raise ConfigError(f"{field}.{key}", f"must be a finite number > 0, got {v!r}")
    return float(v)


def _poisson(values, field):
    v = values.get("poisson")
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not -1 < v < 0.5:
        raise ConfigError(f"{field}.poisson", f"Poisson's ratio must be in (-1, 0.5), got {v!r}")
    return float(v)


# ---------------------------------------------------------------- bonded-particle micro-parameters
MICRO_KEYS = tuple(MICRO_FIELDS)
DEFAULT_SHEAR_RATIO = 0.3   # ks/kn before calibration (not a paper value)


def table_micro() -> dict:
    """The paper's Tables 2 and 3 mapped directly onto bonds (before calibration).

    bond_modulus is the intact Young's modulus from K and G; strengths are the table stresses.
    """
    rock = elastic("rock", "material.rock")
    t2, t3 = paper()["materials"]["rock"], paper()["joints"]["voronoi"]
    return {"bond_modulus": rock["young"], "shear_ratio": DEFAULT_SHEAR_RATIO,
            "intact_tensile_strength": t2["tensile_strength"], "intact_cohesion": t2["cohesion"],
            "intact_friction_angle": t2["friction_angle"], "joint_kn": t3["kn"], "joint_ks": t3["ks"],
            "joint_tensile_strength": t3["tensile_strength"], "joint_cohesion": t3["cohesion"],
            "joint_friction_angle": t3["friction_angle"]}


def micro(spec: str, override: dict, field: str = "material.micro") -> dict:
    """Bond micro-parameters: 'table', a material file of workflows/materials/ by name ('calibrated') or a
    TOML path, read by rockdyn.materialfile (validated like a case file: its [micro] gives all ten)."""
    if spec == "table":
        values = table_micro()
    else:
        values = materialfile.read(spec, field)["micro"]
    values = dict(values)
    values.update({k: v for k, v in override.items() if v is not None})
    missing = [k for k in MICRO_KEYS if k not in values]
    if missing:
        raise ConfigError(field, f"missing micro-parameters {', '.join(missing)}")
    return {k: float(values[k]) for k in MICRO_KEYS}


def bond_area(r_min, dim: int, thickness: float | None = None):
    """Cross-section (m2) of a bond whose smaller particle has radius r_min (m): 2 r_min T, the contact width
    times the thickness, between the discs of a plane-strain monolayer (dim 2); pi r_min^2 between spheres."""
    import numpy as np

    return 2 * np.asarray(r_min) * thickness if dim == 2 else np.pi * np.asarray(r_min) ** 2


def bond_table(sample, micro: dict, thickness: float) -> dict:
    """Per-bond stiffness (N/m) and strengths (N) for a Voronoi-clustered sample (dimension from the sample).

    Intact bond: kn = E_b A / L with A = bond_area (2 r_min T in 2D, pi r_min^2 in 3D) and L = r_i + r_j;
    ks = shear_ratio kn; strengths are stresses times A. Joint bond: the same bond in series with
    the joint springs kn_j A, ks_j A (Table 3); joint strengths times A, brittle (residual tension and
    cohesion 0, friction kept). Intact bonds are brittle too: CohFrictMat cannot soften the cohesion
    16 -> 1.6 MPa over 4 % plastic strain, and losing it with friction kept is the closest it allows.
    """
    import numpy as np

    i, j = sample.bonds[:, 0], sample.bonds[:, 1]
    rmin = np.minimum(sample.r[i], sample.r[j])
    area = bond_area(rmin, sample.dim, thickness)
    length = sample.r[i] + sample.r[j]
    kn = micro["bond_modulus"] * area / length
    ks = micro["shear_ratio"] * kn
    jt = sample.joint
    kn = np.where(jt, 1 / (1 / kn + 1 / (micro["joint_kn"] * area)), kn)
    ks = np.where(jt, 1 / (1 / ks + 1 / (micro["joint_ks"] * area)), ks)
    tensile = np.where(jt, micro["joint_tensile_strength"], micro["intact_tensile_strength"]) * area
    cohesion = np.where(jt, micro["joint_cohesion"], micro["intact_cohesion"]) * area
    friction = np.tan(np.radians(np.where(jt, micro["joint_friction_angle"], micro["intact_friction_angle"])))
    return {"kn": kn, "ks": ks, "tensile": tensile, "cohesion": cohesion, "tan_friction": friction, "area": area}
