"""Static tests on the Voronoi rock (paper Sec. 4): direct tension, UCS and triaxial (biaxial in 2D).

The sample is built host-side (rockdyn.samples); the bonds get the micro-parameters of the
case's material (rockdyn.materials.bond_table). Grips are bands of particles moved at the
prescribed strain rate; lateral stress is held by two frictionless walls under servo control.
Quasi-static: YADE local damping and optional density scaling, both recorded in metrics.json.
"""
import math
import sys

import numpy as np

from .. import materials
from ..config import MAX_PARTICLES, THREADS, Field, number
from ..errors import ConfigError
from ..model import Model, Recorder, Run, ServoWalls, Velocity
from ..samples import make_sample
from . import _bonded, register
from ._bonded import MATERIAL, SAMPLE_FIELDS, check_sample, critical_dt, model_bonds, model_particles, particle_mass

KIND = "static"
SOURCES = _bonded.SOURCES + ("src/rockdyn/cases/static.py", "src/rockdyn/analysis/static.py")

SCHEMA = {
    "kind": Field("str", choices=("static",), doc="case kind"),
    "name": Field("str", doc="case name"),
    "description": Field("str", "", doc="free text"),
    "sample": Field("table", table=SAMPLE_FIELDS),
    "material": MATERIAL,
    "test": Field("table", table={
        "type": Field("str", choices=("tension", "compression"), doc="direct tension or (confined) compression"),
        "confinement": number(0.0, lo=0, hi=200e6, unit="Pa", doc="lateral stress held by servo-controlled walls (compression)"),
        "strain_rate": number(lo=0, lo_open=True, hi=10, unit="1/s", doc="axial strain rate of the grips"),
        "max_strain": number(lo=0, lo_open=True, hi=0.2, doc="axial strain at which the test stops"),
        "stop_drop": number(0.0, lo=0, hi=1, doc="stop early once stress falls below this fraction of the peak (0: never)"),
        "damping": number(0.2, lo=0, hi=1, hi_open=True, doc="YADE local (non-viscous) damping, quasi-static"),
        "density_scale": number(1.0, lo=1, hi=1e8, doc="mass scaling for quasi-static runs"),
        "grip_depth": number(None, lo=0, lo_open=True, unit="m", doc="depth of the bonded grip bands (default 2.5 mean radii), below height/3"),
    }),
    "run": Field("table", {}, table={
        "dt_safety": number(0.3, lo=0.01, hi=1, doc="time step / critical time step (a smaller one only lengthens the run)"),
        "threads": THREADS,
        "max_particles": MAX_PARTICLES,
        "timeout": number(3600.0, lo=0, lo_open=True, unit="s", doc="wall-clock limit of the YADE run"),
        "records": Field("int", 400, lo=10, hi=100000, doc="history samples over the test"),
    }),
}

# Host memory (bytes) per particle of building a run (the sample, its bonds, the run spec and params.json), for
# the size budget. Measured: peak RSS (getrusage) of load_case + spec + params.json text in a fresh process at two
# sizes of a case, the difference over the difference in particles: static ucs 3 x 3 and 6 x 6 m (5632 and 22529 particles:
# 99.4 and 164.8 MB); bonds per particle 2.60-2.64.
BYTES_PER_PARTICLE = 3874
BONDS_PER_PARTICLE = 2.6

particles = _bonded.particles        # the kind's particle estimate (engines.yade.case_particles), from its [sample]


def check(p: dict) -> None:
    check_sample(p, BYTES_PER_PARTICLE, BONDS_PER_PARTICLE)
    test, height = p["test"], p["sample"]["height"]
    if test["type"] == "tension" and test["confinement"] > 0:
        raise ConfigError("test.confinement", "must be 0 for a direct tension test")
    if test["grip_depth"] is not None and not test["grip_depth"] < height / 3:
        raise ConfigError("test.grip_depth", f"must be in (0, height/3) = (0, {height / 3:g}) m: the grips leave the middle "
                                             f"third of the sample, where the lateral walls act, got {test['grip_depth']}")


SCRIPT = "static2d.py"


def build(case) -> Model:
    """The code-neutral model of a static test (see `spec`)."""
    return _build(case)[0]


def spec(case) -> dict:
    """The run spec: the case, its model and what the metrics report besides the run's own output."""
    model, sample, micro = _build(case)
    return {"case": case.params, "model": model, "micro": micro, "sample_stats": sample.stats, "_sample": sample}


def _build(case):
    """The model, the sample it is made of and the bond micro-parameters."""
    p = case.params
    sp, test, run = p["sample"], p["test"], p["run"]
    sample = make_sample(sp)
    micro = materials.micro(p["material"]["micro"], p["material"]["override"])
    rock = materials.elastic(p["material"]["rock"], "material.rock")
    T = sp["thickness"]
    bonds = materials.bond_table(sample, micro, T)
    mass = particle_mass(sample, rock["density"], T, test["density_scale"])
    grip = test["grip_depth"] or 2.5 * sp["mean_radius"]
    mid = np.abs(sample.y - 0.5 * sp["height"]) < sp["height"] / 6
    edge = 2.5 * sp["mean_radius"]
    groups = {"bottom_grip": np.nonzero(sample.y - sample.r < grip)[0],
              "top_grip": np.nonzero(sample.y + sample.r > sp["height"] - grip)[0],
              "left_edge": np.nonzero(mid & (sample.x - sample.r < edge))[0],
              "right_edge": np.nonzero(mid & (sample.x + sample.r > sp["width"] - edge))[0]}
    dt_crit = critical_dt(sample, bonds, mass)
    dt = run["dt_safety"] * dt_crit
    rate = test["strain_rate"]
    sign = 1.0 if test["type"] == "tension" else -1.0
    duration = test["max_strain"] / rate
    grip_velocity = sign * rate * sp["height"]          # relative: the grips move apart (tension) at it
    loads = [Velocity(groups["bottom_grip"], np.array([0.0, -0.5 * grip_velocity])),
             Velocity(groups["top_grip"], np.array([0.0, 0.5 * grip_velocity]))]
    consolidation = 0.0
    if test["type"] == "compression" and test["confinement"] > 0:
        # the grips load from the start: allow the strain to reach the confinement (E' ~ 0.5 E_b) and the ramp
        consolidation = max(2000 * dt, 2 * test["confinement"] / (0.5 * micro["bond_modulus"]) / rate)
        walls = np.array([np.min(sample.x - sample.r), np.max(sample.x + sample.r)])
        loads.append(ServoWalls(axis=0, positions=walls, stress=test["confinement"], gain=0.2, every=10, ramp_steps=2000,
                                vmax=20 * rate * sp["height"]))
    max_steps = int(math.ceil((duration + consolidation) / dt))
    model = Model(
        particles=model_particles(sample, mass), bonds=model_bonds(sample, bonds, sp["bond_gap"], micro["bond_modulus"]),
        groups=groups, loads=loads, boundaries=[],
        recorders=[Recorder("stress_strain", list(groups), every=max(1, int(max_steps / run["records"])))],
        run=Run(dt=dt, dt_critical=dt_crit, dt_safety=run["dt_safety"], steps=max_steps, damping=test["damping"]),
        size=np.array([sp["width"], sp["height"]]), thickness=T,
        # the stop criteria of a static test; the test type gives the sense of the loading
        extra={"test": test["type"], "max_strain": test["max_strain"], "stop_drop": test["stop_drop"]})
    return model, sample, micro


def metrics(run_dir, params: dict) -> dict:
    import pandas as pd

    from ..analysis import static

    hist = pd.read_csv(f"{run_dir}/histories.csv")
    bonds = pd.read_csv(f"{run_dir}/bonds.csv")
    test, model = params["case"]["test"], params["model"]
    m = static.metrics(hist, bonds, test["type"], test["confinement"])
    from ..frames import fragments, static_final_frame

    static_final_frame(run_dir)            # ParaView: frames.pvd -> frames/final.vtu
    n = model.particles.radius.size
    m["fragments"] = int(fragments(n, bonds[["i", "j"]].to_numpy(int), bonds.state.to_numpy() == 0).max() + 1)
    m.update(sample=params["sample_stats"], micro=params["micro"], damping=test["damping"], density_scale=test["density_scale"],
             strain_rate=test["strain_rate"], dt=model.run.dt, dt_critical=model.run.dt_critical,
             dt_safety=model.run.dt_safety, particles=n, bonds=len(model.bonds.pairs))
    return m


register(sys.modules[__name__])
