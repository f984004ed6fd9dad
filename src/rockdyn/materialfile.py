"""Material files (workflows/materials/*.toml, written by `rockdyn calibrate`): the one reader.

[micro] holds the ten bond micro-parameters, [achieved] the macro properties the calibration measured
with them (modulus_2d = the plane-strain slope E', poisson, tensile_strength), [targets], [tolerances], [scatter]
(seed standard deviation), [errors], [sample] (the resolution), [fit], [[iterates]] and [[runs]] its record. Both the YADE path (materials, cases) and the checker read them through `read`,
which validates a file like a case file. Neutral: it imports only the generic validator.
"""
from __future__ import annotations

from pathlib import Path

from ._paths import data_dir
from .config import Field, number, read_toml, validate_table
from .errors import ConfigError

MICRO_FIELDS = {
    "bond_modulus": number(lo=0, lo_open=True, unit="Pa", doc="intact bond modulus E_b: kn = E_b * 2 r_min T / (r_i + r_j)"),
    "shear_ratio": number(lo=0, hi=1, doc="bond ks / kn"),
    "intact_tensile_strength": number(lo=0, inf_ok=True, unit="Pa", doc="intact bond tensile strength (Table 2: inf)"),
    "intact_cohesion": number(lo=0, inf_ok=True, unit="Pa", doc="intact bond cohesion (Table 2: 16 MPa), inf allowed"),
    "intact_friction_angle": number(lo=0, hi=90, hi_open=True, unit="deg", doc="intact bond friction angle (Table 2: 32)"),
    "joint_kn": number(lo=0, lo_open=True, unit="Pa/m", doc="joint normal stiffness, in series with the bond (Table 3: 292 GPa/m)"),
    "joint_ks": number(lo=0, lo_open=True, unit="Pa/m", doc="joint shear stiffness (Table 3: 135 GPa/m)"),
    "joint_tensile_strength": number(lo=0, inf_ok=True, unit="Pa", doc="joint bond tensile strength (Table 3: 0.5 MPa, residual 0)"),
    "joint_cohesion": number(lo=0, inf_ok=True, unit="Pa", doc="joint bond cohesion (Table 3: 16 MPa, residual 0)"),
    "joint_friction_angle": number(lo=0, hi=90, hi_open=True, unit="deg", doc="joint friction angle, peak and residual (Table 3: 32)"),
}

ACHIEVED_FIELDS = {     # what the calibration measured with [micro] (rockdyn calibrate)
    "modulus_2d": number(None, lo=0, lo_open=True, unit="Pa", doc="direct-tension slope E' of the plane-strain model"),
    "poisson": number(None, lo=-1, hi=0.5, lo_open=True, hi_open=True, doc="Poisson's ratio of the plane-strain model"),
    "tensile_strength": number(None, lo=0, unit="Pa", doc="direct-tension peak"),
    "ucs": number(None, lo=0, unit="Pa", doc="unconfined compression peak"),
}

MATERIAL_FILE = {       # workflows/materials/*.toml, as `rockdyn calibrate` writes it
    "micro": Field("table", table=MICRO_FIELDS, doc="the bond micro-parameters"),
    "achieved": Field("table", None, table=ACHIEVED_FIELDS, doc="the macro properties measured with them"),
    **{part: Field("record", None, doc="written by rockdyn calibrate, not read") for part in ("targets", "tolerances", "scatter", "errors", "sample",
                                                                          "fit", "iterates", "runs")},
}


def path(spec: str, field: str = "material.micro") -> Path:
    """The material file that micro = `spec` names: a bare name is a file of workflows/materials/
    (``calibrated`` -> workflows/materials/calibrated.toml); a spec with a '/' or a .toml suffix is a path."""
    folder = data_dir("materials")
    if "/" in spec or spec.endswith(".toml"):
        file = Path(spec)
    elif spec and spec not in (".", ".."):
        file = folder / f"{spec}.toml"
    else:
        file = None
    if file is None or not file.is_file():
        known = ", ".join(sorted(p.stem for p in folder.glob("*.toml"))) or "none yet"
        hint = " (run `rockdyn calibrate` first, or use micro = 'table')" if spec == "calibrated" else ""
        raise ConfigError(field, f"no material file {file or repr(spec)}{hint}; give 'table', the name of a file "
                                 f"in {folder} ({known}) or the path of a TOML file")
    return file


def read(spec: str, field: str = "material.micro") -> dict:
    """The validated content of the material file micro = `spec` names ({'micro': ..., 'achieved': ... or None});
    every error is a ConfigError naming `field` and the file."""
    file = path(spec, field)
    try:
        return validate_table(read_toml(file, field), MATERIAL_FILE)
    except ConfigError as exc:
        if exc.field == field:
            raise
        raise ConfigError(field, f"{file}: {exc}") from None
