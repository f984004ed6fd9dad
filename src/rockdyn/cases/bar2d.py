"""2D dynamic bars of the Voronoi rock (paper Sec. 5.3 wave speeds, Sec. 5.5 spall).

A Voronoi-clustered bonded sample periodic in y (plane-wave conditions: fixing the axial motion of
a random packing would stiffen it in shear), a single pulse applied across a viscous boundary on
the left band, the right band viscous or free; velocity gauges are thin slabs across the bar.
"""
import math
import sys

import numpy as np

from .. import materials, pulse
from ..config import Field, number
from ..errors import ConfigError
from ..model import Dashpot, ForceTable, Model, Periodic, Recorder, Run
from ..samples import make_sample
from . import _bonded, register
from ._bonded import MATERIAL, SAMPLE_FIELDS, check_sample, critical_dt, model_bonds, model_particles, particle_mass

KIND = "bar2d"
SOURCES = _bonded.SOURCES + tuple(f"src/rockdyn/{m}.py" for m in ("cases/bar2d", "analysis/bar2d", "samples/network", "pulse"))

SCHEMA = {
    "kind": Field("str", choices=("bar2d",), doc="case kind"),
    "name": Field("str", doc="case name"),
    "description": Field("str", "", doc="free text"),
    "sample": Field("table", table=SAMPLE_FIELDS, doc="the bar: width = its length (x), height = the y period"),
    "material": MATERIAL,
    "input": Field("table", table={
        "wave": Field("str", "P", choices=("P", "S"), doc="P: axial pulse; S: transverse pulse (y)"),
        "frequency": number(lo=0, lo_open=True, unit="Hz", doc="single pulse v = 0.5 PPV (1 - cos 2 pi f t) (Eq. 10)"),
        "ppv": number(lo=0, lo_open=True, unit="m/s", doc="peak particle velocity of the incident wave"),
    }),
    "bar": Field("table", {}, table={
        "right_end": Field("str", "viscous", choices=("viscous", "free"), doc="right boundary"),
        "gauges": Field("gauges", {"near": 2.0, "far": 6.0}, doc="name = x position (m) of a velocity gauge slab"),
        "band": number(None, lo=0, lo_open=True, unit="m", doc="depth of the boundary bands (default 2.5 mean radii), below width/3"),
        "joint_criterion": Field("str", "bond", choices=("bond", "face"),
                                 doc="joint tensile failure per bond, or per Voronoi face: all bonds of a face open when the net normal force across it exceeds its strength"),
        "face_check_every": Field("int", 10, lo=1, hi=100000, doc="steps between face checks (joint_criterion = face)"),
    }),
    "run": Field("table", {}, table={
        "duration": number(lo=0, lo_open=True, unit="s", doc="simulated time"),
        "dt_safety": number(0.3, lo=0.01, hi=1, doc="time step / critical time step (a smaller one only lengthens the run)"),
        "samples_per_period": Field("int", 100, lo=10, hi=10000, doc="history samples per input period"),
        "frames": Field("int", 8, lo=0, hi=1000, doc="ParaView frames over the run"),
        **_bonded.DYNAMIC_RUN,
    }),
}

# Host memory (bytes) per particle of building a run (the sample, its bonds, the run spec and params.json), for
# the size budget. Measured: peak RSS (getrusage) of load_case + spec + params.json text in a fresh process at two
# sizes of a case, the difference over the difference in particles: bar2d spall 6 x 1 and 12 x 2 m (3801 and 15205 particles:
# 166.1 and 360.4 MB; the network's static solve is most of it); bonds per particle 2.68.
BYTES_PER_PARTICLE = 17036
BONDS_PER_PARTICLE = 2.7

particles = _bonded.particles        # the kind's particle estimate (engines.yade.case_particles), from its [sample]


def check(p: dict) -> None:
    check_sample(p, BYTES_PER_PARTICLE, BONDS_PER_PARTICLE)
    length, band = p["sample"]["width"], p["bar"]["band"]
    for g, x in p["bar"]["gauges"].items():
        if g in ("left_band", "right_band"):
            raise ConfigError(f"bar.gauges.{g}", "is the name of a boundary band: name the gauge otherwise")
        if not 0 < x < length:
            raise ConfigError(f"bar.gauges.{g}", f"must be inside the bar (0, {length:g}) m, got {x}")
    if band is not None and not band < length / 3:
        raise ConfigError("bar.band", f"must be in (0, width/3) = (0, {length / 3:g}) m: the input and end bands leave "
                                      f"the middle third of the bar, got {band}")


SCRIPT = "dyn2d.py"


def build(case) -> Model:
    """The code-neutral model of a dynamic bar (see `spec`)."""
    return _build(case)["model"]


def spec(case) -> dict:
    """The run spec: the case, its model and what the metrics report besides the run's own output (the
    expected and the network's wave speeds, Eq. 1's adequacy, the micro-parameters, the sample)."""
    return _build(case)


def _build(case) -> dict:
    p = case.params
    sp, inp, bar, run = p["sample"], p["input"], p["bar"], p["run"]
    micro = materials.micro(p["material"]["micro"], p["material"]["override"])
    rock = materials.elastic(p["material"]["rock"], "material.rock")
    expected = static_wave_speeds(p["material"]["micro"], rock)
    # Eq. 1: the particle diameter is the element size; the slowest wave of the rock is S
    adequacy = pulse.adequacy(2 * sp["mean_radius"], expected["cs"], inp["frequency"], run["spectrum_threshold"], run["allow_coarse"])
    sample = make_sample(sp, periodic_y=True)
    T = sp["thickness"]
    bonds = materials.bond_table(sample, micro, T)
    mass = particle_mass(sample, rock["density"], T)
    band = bar["band"] or 2.5 * sp["mean_radius"]
    left = np.nonzero(sample.x - sample.r < band)[0]
    right = np.nonzero(sample.x + sample.r > sp["width"] - band)[0]
    # the impedance of the input and of the dashpots is the bar's own (its network's static moduli): with the
    # calibration sample's, the input would give 2 Z_in/(Z_in + Z_bar) = 1.04 PPV and the ends would reflect
    network = network_wave_speeds(sample, bonds, mass, T, left, right)
    speed = network["cp"] if inp["wave"] == "P" else network["cs"]
    extra = {}
    if bar["joint_criterion"] == "face":
        # floor: a face carries 1e-4 of the incident stress in tension before it opens, else the round-off of
        # force-free bonds (1e-17 m of overlap) opens zero-strength faces before the wave arrives
        extra = {"faces": joint_faces(sample, bonds, floor=1e-4 * rock["density"] * speed * inp["ppv"]),
                 "face_check_every": bar["face_check_every"]}
        bonds = dict(bonds, tensile=np.where(sample.joint, 1e30, bonds["tensile"]))   # no joint bond opens on its own
    area = sp["height"] * T
    z = rock["density"] * speed
    f = inp["frequency"]
    t_tab, force = pulse.force_table(f, inp["ppv"], 2.0 * z * area / left.size)    # Eq. 7, per band particle
    dt_crit = critical_dt(sample, bonds, mass)
    dt = run["dt_safety"] * dt_crit
    steps = int(math.ceil(run["duration"] / dt))
    gauges = {g: np.nonzero(np.abs(sample.x - x) < 2.5 * sp["mean_radius"])[0] for g, x in bar["gauges"].items()}
    # Lysmer dashpots, one per band particle, each its share (Z A / n) of the boundary's impedance
    boundaries = [Periodic(np.array([sp["width"] + 40 * sp["mean_radius"], sp["height"]])),
                  Dashpot(left, np.full(left.size, z * area / left.size))]
    if bar["right_end"] == "viscous":
        boundaries.append(Dashpot(right, np.full(right.size, z * area / right.size)))
    frame_times = (np.arange(run["frames"]) + 0.5) * steps * dt / max(1, run["frames"])
    model = Model(
        particles=model_particles(sample, mass), bonds=model_bonds(sample, bonds, sp["bond_gap"], micro["bond_modulus"]),
        groups={"left_band": left, "right_band": right, **gauges},
        # stress input across the viscous boundary, F = 2 Z A v(t) (Eq. 7), shared by the band particles
        loads=[ForceTable(left, t_tab, force, np.array([1.0, 0.0]) if inp["wave"] == "P" else np.array([0.0, 1.0]))],
        boundaries=boundaries,
        recorders=[Recorder("slab_velocity", list(gauges), every=max(1, int(1.0 / f / run["samples_per_period"] / dt))),
                   Recorder("frames", times=frame_times)],
        run=Run(dt=dt, dt_critical=dt_crit, dt_safety=run["dt_safety"], steps=steps, damping=0.0),
        size=np.array([sp["width"], sp["height"]]), thickness=T,
        extra=extra)   # the joint faces of joint_criterion = "face"
    return {"case": p, "model": model, "micro": micro, "expected": expected, "adequacy": adequacy,
            "network_static": network, "sample_stats": sample.stats, "_sample": sample}


def joint_faces(sample, bonds: dict, floor: float = 0.0) -> dict:
    """The Voronoi faces the joint bonds cross, for the face criterion: per joint bond its index k, its
    face and the face normal (from bond particle i's side to j's); per face its strength (N), the joint
    tensile strength times the summed bond areas, at least `floor` (Pa) times them. Faces are keyed by
    their two cells (in a narrow periodic bar the two faces two cells may share count as one)."""
    jk = np.nonzero(sample.joint)[0]
    keys, face_of = np.unique(np.sort(sample.face[jk], axis=1), axis=0, return_inverse=True)
    face_of = face_of.ravel()
    return {"bonds": jk.tolist(), "face": face_of.tolist(), "nx": sample.normal[jk, 0].tolist(),
            "ny": sample.normal[jk, 1].tolist(),
            "strength": np.bincount(face_of, np.maximum(bonds["tensile"][jk], floor * bonds["area"][jk]), len(keys)).tolist(),
            "cells": keys.tolist()}


def network_wave_speeds(sample, bonds: dict, mass, thickness: float, left, right) -> dict:
    """Static constrained and shear moduli (Pa) of this very bar's bond network (rockdyn.samples.network,
    a direct sparse solve, no YADE) and the wave speeds (m/s) they imply, sqrt(M/rho) and sqrt(G/rho)."""
    from ..samples import network

    mod = network.for_runs(network.bar_moduli(sample.x, sample.y, sample.r, sample.bonds, bonds["kn"], bonds["ks"],
                                              sample.height, thickness, left, right))
    rho = float(np.sum(mass)) / (sample.width * sample.height * thickness)
    return {"constrained": float(mod["constrained"]), "shear": float(mod["shear"]), "density": rho,
            "cp": math.sqrt(mod["constrained"] / rho), "cs": math.sqrt(mod["shear"] / rho),
            "source": "rockdyn.samples.network (static solve of the bar's own network)"}


def static_wave_speeds(spec: str, rock: dict) -> dict:
    """Wave speeds implied by the static macro properties the case's micro-parameters were calibrated to
    (their material file's [achieved]: slope E' and nu of the plane-strain model), density of the rock."""
    from .. import materialfile

    achieved = {} if spec == "table" else (materialfile.read(spec)["achieved"] or {})
    achieved = {k: v for k, v in achieved.items() if v is not None}
    if "modulus_2d" in achieved and "poisson" in achieved:
        nu = achieved["poisson"]
        young = achieved["modulus_2d"] * (1 - nu ** 2)
    else:                  # no calibration yet: the intact rock of Table 2
        young, nu = rock["young"], rock["poisson"]
    shear = young / (2 * (1 + nu))
    m = young * (1 - nu) / ((1 + nu) * (1 - 2 * nu))
    rho = rock["density"]
    return {"young": young, "poisson": nu, "shear": shear, "constrained": m,
            "cp": math.sqrt(m / rho), "cs": math.sqrt(shear / rho),
            "source": f"{spec} [achieved]" if "modulus_2d" in achieved else "Table 2 (intact; not calibrated)"}


def metrics(run_dir, params: dict) -> dict:
    import pandas as pd

    from ..analysis import bar2d

    from ..frames import dynamic_frames

    hist = pd.read_csv(f"{run_dir}/histories.csv")
    m = bar2d.metrics(run_dir, params, hist)
    model = params["model"]
    if params["case"]["run"]["frames"]:
        dynamic_frames(run_dir, model)      # ParaView: frames.pvd -> frames/fNNN.vtu
    m.update(adequacy=params["adequacy"], expected=params["expected"], network_static=params["network_static"],
             sample=params["sample_stats"], micro=params["micro"], dt=model.run.dt, dt_critical=model.run.dt_critical,
             dt_safety=model.run.dt_safety, particles=len(model.particles.radius), bonds=len(model.bonds.pairs))
    return m


register(sys.modules[__name__])
