"""What the bonded-sample cases (static, bar2d) share: particle masses, the critical time step and
the bond table as YADE's scripts read it."""
import math

import numpy as np

BOND_KEYS = ("kn", "ks", "tensile", "cohesion", "tan_friction")


def particle_mass(sample, density: float, thickness: float, scale: float = 1.0) -> np.ndarray:
    """Masses (kg) of the discs of a plane-strain monolayer: (rho / solid fraction) pi r^2 T, so the
    sample weighs rho times its area times T; `scale` is density scaling for quasi-static runs."""
    return density / (1 - sample.stats["porosity"]) * np.pi * sample.r ** 2 * thickness * scale


def critical_dt(sample, bonds: dict, mass: np.ndarray) -> float:
    """Critical time step (s): Gershgorin bound on the translations (2 sum kn / m) and rotations
    (4 sum ks / m, discs of inertia m r^2 / 2) of every particle."""
    n = sample.x.size
    i, j = sample.bonds[:, 0], sample.bonds[:, 1]
    kt = np.bincount(i, bonds["kn"], n) + np.bincount(j, bonds["kn"], n)
    kr = np.bincount(i, bonds["ks"], n) + np.bincount(j, bonds["ks"], n)
    return 2 / math.sqrt(float(np.max(np.maximum(2 * kt / mass, 4 * kr / mass))))


def bond_lists(sample, bonds: dict) -> dict:
    """The bonds as lists for params.json: i, j, joint (0/1) and the per-bond micro-parameters."""
    return {"i": sample.bonds[:, 0].tolist(), "j": sample.bonds[:, 1].tolist(), "joint": sample.joint.astype(int).tolist(),
            **{k: bonds[k].tolist() for k in BOND_KEYS}}
