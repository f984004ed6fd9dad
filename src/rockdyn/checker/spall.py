"""The checker's 1D spall analogue of a bar2d spall case (paper Sec. 5.5): its own chain, its own joints.

The Voronoi bar becomes a 1D chain of lumped masses (spacing dx) with the rock's static constrained
modulus M = E'/(1 - nu'^2) (the calibrated plane-strain slope E' and nu' = nu/(1 - nu), materials file
[achieved]) and density rho, stress input across a viscous left end (Eq. 7), a free right end. Joints
sit at the mean chord of a hexagonal tessellation of the case's edge length a, s = (pi sqrt(3)/4) a
(Cauchy: mean chord = pi area / perimeter), counted from the free end; a joint spring breaks for good when
its tension exceeds the joint tensile strength. With `joint_springs` each joint element also carries the
joint springs of the case (kn per unit area, in series) and the rock between joints is stiffened so the
chain keeps the modulus M over a joint spacing, s/M = s/M_rock + 1/kn: the chain is then dispersive like the
Voronoi rock (stiff cells, compliant faces). Reads the case file (and the materials file it names), no
particle, no YADE.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import materialfile
from ..errors import ConfigError
from .lattice import CheckResult, _adequacy, _material


def run(case, dx: float = 0.01, joint_springs: bool = False) -> CheckResult:
    p = case.params
    inp, bar, mat, sp = p["input"], p["bar"], p["material"], p["sample"]
    if inp["wave"] != "P" or bar["right_end"] != "free":
        raise ConfigError("input.wave / bar.right_end", "the checker runs the 1D spall analogue of a bar2d case only: "
                          f"P wave and a free right end, got {inp['wave']!r} and {bar['right_end']!r}")
    rho = _material(mat["rock"])["rho"]
    micro = _micro(mat["micro"])
    micro.update({k: v for k, v in (mat["override"] or {}).items() if v is not None})
    e2d, nu = micro["_modulus_2d"], micro["_poisson"]
    nu2d = nu / (1 - nu)
    modulus = e2d / (1 - nu2d ** 2)
    c = math.sqrt(modulus / rho)
    f, ppv, sigma_t = inp["frequency"], inp["ppv"], micro["joint_tensile_strength"]
    c_s = math.sqrt(e2d / (2 * (1 + nu2d)) / rho)      # the slowest wave: Eq. 1 for the case's particle diameter
    adequacy = _adequacy(2 * sp["mean_radius"], c_s, f, p["run"], "sample.mean_radius")
    length = sp["width"]
    spacing = math.pi * math.sqrt(3) / 4 * sp["edge_length"]

    n = int(round(length / dx)) + 1
    x = np.linspace(0.0, length, n)
    m = np.full(n, rho * dx)
    m[[0, -1]] *= 0.5
    depth_mid = length - 0.5 * (x[:-1] + x[1:])
    joint_depths = np.arange(spacing, length - 2 * spacing, spacing)
    joint = np.zeros(n - 1, bool)
    joint[np.clip(np.searchsorted(-depth_mid, -joint_depths), 0, n - 2)] = True
    k = np.full(n - 1, modulus / dx)                  # per unit area
    if joint_springs:
        kn = micro["joint_kn"]
        rock = spacing / (spacing / modulus - 1.0 / kn)
        k[:] = rock / dx
        k[joint] = 1.0 / (dx / rock + 1.0 / kn)
    gauge = int(round(min(bar["gauges"].values()) / dx))   # the gauge nearest the input
    intact = np.ones(n - 1, bool)
    z = rho * c
    # a joint carries 1e-4 of the incident stress in tension before it opens, else the chain's own dispersion
    # ringing behind the pulse opens zero-strength joints (the 2D path uses the same floor)
    strength = max(sigma_t, 1e-4 * z * ppv)
    dt = 0.5 * dx / math.sqrt(k.max() * dx / rho)    # chain's exact limit is dx / c of its stiffest element
    steps = int(math.ceil((length / c + 2.5 / f) / dt))
    u, v = np.zeros(n), np.zeros(n)
    end_v, gauge_v = np.empty(steps), np.empty(steps)

    def force(u, v, t):
        strain = np.diff(u) / dx
        tension = np.where(intact | (strain < 0), k * np.diff(u), 0.0)      # broken joints still push when closed
        a = np.zeros(n)
        a[:-1] += tension
        a[1:] -= tension
        vin = 0.5 * ppv * (1 - math.cos(2 * math.pi * f * t)) if t < 1 / f else 0.0
        a[0] += 2 * z * vin - z * v[0]               # Eq. 7 across the viscous left end
        return a / m, strain

    acc, strain = force(u, v, 0.0)
    for s in range(steps):
        t = s * dt
        v += 0.5 * dt * acc
        u += dt * v
        acc, strain = force(u, v, t + dt)
        v += 0.5 * dt * acc
        fail = joint & intact & (k * dx * strain > strength)
        intact &= ~fail
        end_v[s], gauge_v[s] = v[-1], v[gauge]

    # slabs between open joints, from the free end
    cuts = np.nonzero(~intact)[0]
    edges = np.concatenate([[-1], cuts, [n - 1]])
    rows = []
    for a_, b_ in zip(edges[:-1], edges[1:]):
        nodes = np.arange(a_ + 1, b_ + 1)
        mass = m[nodes].sum()
        rows.append({"mass": float(mass), "velocity": float(np.dot(m[nodes], v[nodes]) / mass),
                     "depth": float(length - np.dot(m[nodes], x[nodes]) / mass),
                     "depth_max": float(length - x[nodes].min()), "depth_min": float(length - x[nodes].max())})
    slabs = pd.DataFrame(rows).sort_values("depth").reset_index(drop=True)
    main = slabs.depth_max.idxmax()                   # the slab holding the loaded end
    ejected = []
    for i, row in slabs.iterrows():
        if i == main or row.velocity <= slabs.velocity[main] + 0.05 * ppv:
            break
        ejected.append(i)
    slabs["ejected"] = slabs.index.isin(ejected)
    ej = slabs[slabs.ejected]
    # the tail behind the pulse at the near gauge: the most negative velocity over the period after it, over the peak
    t_all = (np.arange(steps) + 1) * dt
    passed = t_all[np.argmax(gauge_v > 0.02 * gauge_v.max())] + 1.0 / f
    behind = (t_all >= passed) & (t_all <= passed + 1.0 / f)
    metrics = {"engine_model": "1D chain, joints every %.4g m%s" % (spacing, " with joint springs" if joint_springs else ""),
               "tail_near": float(gauge_v[behind].min() / gauge_v.max()), "wave_speed": c, "constrained_modulus": modulus,
               "joint_spacing": spacing, "half_wavelength": 0.5 * c / f, "ppv": ppv, "frequency": f,
               "tensile_strength": sigma_t, "joints": int(joint.sum()), "opened_joints": int((~intact).sum()),
               "ejected_fragments": int(len(ej)), "ejected_length": float(ej.depth_max.max()) if len(ej) else 0.0,
               "peak_ejection_velocity": float(ej.velocity.max()) if len(ej) else 0.0,
               "free_end_peak_velocity": float(end_v.max()), "slabs": slabs.to_dict(orient="list"),
               "dt": dt, "steps": steps, "adequacy": adequacy}
    hist = pd.DataFrame({"t": np.arange(steps) * dt, "end_vx": end_v})
    return CheckResult(hist, metrics)


def _micro(name) -> dict:
    """Micro-parameters and the achieved static E' and nu of a material file (rockdyn.materialfile, the one
    reader; it holds no YADE-path code)."""
    if not isinstance(name, str) or name == "table":
        raise ConfigError("material.micro", "the checker's spall analogue needs a calibrated materials file (its [achieved] E', nu)")
    d = materialfile.read(name)
    achieved = d["achieved"] or {}
    if achieved.get("modulus_2d") is None or achieved.get("poisson") is None:
        raise ConfigError("material.micro", f"{name}: the checker's spall analogue needs [achieved] modulus_2d and poisson")
    micro = dict(d["micro"])
    micro["_modulus_2d"], micro["_poisson"] = achieved["modulus_2d"], achieved["poisson"]
    return micro
