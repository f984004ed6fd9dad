"""Material properties: paper Tables 2-4 by name, or inline values, resolved to elastic constants.

Units: Pa, kg/m3, m/s, Pa/m for joint stiffness, degrees for friction angles.
"""
import math

from .errors import ConfigError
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
