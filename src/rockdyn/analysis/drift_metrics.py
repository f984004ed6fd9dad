"""The drift's metrics.json keys: unit, meaning and when a run writes each (rockdyn.metricdoc), the one
declaration of what rockdyn.analysis.drift.metrics computes (README's "Metrics of a drift run", printed by
`rockdyn metrics drift`; tests/test_drift.py holds it against a real run). The keys the engines add are theirs
(rockdyn.engines.metric_table). Light on purpose: the kind module imports it without pandas.

Masses and energies are per metre of drift (the model's thickness); energy demand in kJ/m2, as support is
designed for; stresses compression positive.
"""
from __future__ import annotations

from ..materialfile import MICRO_FIELDS
from ..metricdoc import Metric, When, on_engines
from ..pulse import ADEQUACY
from ..samples import STATS

MODES = {1: "tension", 2: "shear"}             # bonds.csv's state of a broken bond
BREAKS = {f"{MODES[mode]}_{'joint' if joint else 'intra'}": (mode, joint) for mode in MODES for joint in (True, False)}

OPENING = When("with an opening (opening.shape not 'none')", lambda p, engine: p["opening"]["shape"] != "none")
CIRCLE = When("circular opening (opening.shape = 'circle')", lambda p, engine: p["opening"]["shape"] == "circle")
WAVE = When("a table with a wave (input.wave 'P' or 'S'), else null", lambda p, engine: p["input"]["wave"] != "none")
DAMPED = When("a wave and material damping (input.wave not 'none', dynamic.damping > 0)",
              lambda p, engine: p["input"]["wave"] != "none" and p["dynamic"]["damping"] > 0)
SUPPORTED = When("with bolts (support.bolts not 'none'; rockdyn.analysis.drift_support)",
                 lambda p, engine: p["support"]["bolts"] != "none")
SHOTCRETED = When("with shotcrete (support.shotcrete)",
                  lambda p, engine: p["support"]["bolts"] != "none" and p["support"]["shotcrete"])


def _breaks(stage: str) -> dict:
    return {name: Metric("", f"{stage} breaks in {MODES[mode]} of "
                             + ("joint bonds (across a block face)" if joint else "intact-rock bonds (inside a block)"))
            for name, (mode, joint) in BREAKS.items()}


NETWORK = {             # rockdyn.cases.drift.network_speeds: static solve of the domain's own bonded network
    "constrained": Metric("Pa", "constrained (P-wave) modulus M, from uniaxial strain"),
    "shear": Metric("Pa", "shear modulus G, from simple shear"),
    "density": Metric("kg/m3", "bulk density, the particles' mass over the domain's volume"),
    "cp": Metric("m/s", "P-wave speed, sqrt(M / density)"),
    "cs": Metric("m/s", "S-wave speed, sqrt(G / density)"),
    "lateral": Metric("", "nu / (1 - nu) = (M - 2 G) / M: sxx / syy of the incident plane wave"),
    "poisson": Metric("", "Poisson's ratio, (M - 2 G) / (2 (M - G))"),
    "source": Metric("", "where the moduli come from"),
}

_CONVERGENCE = ("closure (positive inwards) {when} between the {where}: the change of distance, from excavation, "
                "between the mean positions of the wall particles within 15 degrees of the axis; null without an opening")
_PPV = "peak particle velocity, the largest speed of the {what} over the dynamic stage"

METRICS = {
    "insitu_stress_measured": Metric(doc="mean (Love-Weber) stress of the intact domain inside the boundary bands "
                                         "at the end of the in-situ stage, compression positive", keys={
        "sxx": Metric("Pa", "horizontal normal stress"),
        "syy": Metric("Pa", "vertical normal stress"),
        "sxy": Metric("Pa", "shear stress")}),
    "insitu_stress_error": Metric("", "largest deviation of insitu_stress_measured from the request (insitu.sxx, "
                                      "insitu.syy, sxy 0) over the larger of sxx, syy (Pa where both are 0)"),
    "insitu_broken_bonds": Metric("", "bonds broken in the in-situ stage"),
    "static_steps": Metric(doc="time steps each static stage took to reach equilibrium", keys={
        "insitu_steps": Metric("", "in-situ stage: stress ramp and equilibrium"),
        "relax_steps": Metric("", "excavation stage: relaxation of the wall's forces and equilibrium", when=OPENING),
        "support_steps": Metric("", "support stage: installation and equilibrium", when=SUPPORTED)}),
    "unbalanced_force": Metric(doc="unbalanced force at the end of each static stage: mean resultant force over the "
                                   "mean contact force (YADE), over the mean normal bond force (LAMMPS)", keys={
        "insitu_unbalanced": Metric("", "after the in-situ stage"),
        "relax_unbalanced": Metric("", "after the excavation stage", when=OPENING),
        "support_unbalanced": Metric("", "after the support stage", when=SUPPORTED)}),
    "static_broken_bonds": Metric("", "bonds broken before the wave: in-situ and excavation stages"),
    "static_broken": Metric(doc="static_broken_bonds by mode and bond kind", keys=_breaks("static")),
    "static_failure_depth": Metric("m", "failure depth after excavation: the largest distance from the opening's "
                                        "outline of the midpoint of a statically broken bond nearer the opening than "
                                        "the boundary (positions at excavation; 0 when none broke)"),
    "dynamic_broken_bonds": Metric("", "bonds broken in the dynamic stage"),
    "dynamic_broken": Metric(doc="dynamic_broken_bonds by mode and bond kind", keys=_breaks("dynamic")),
    "dynamic_broken_far_field": Metric("", "of dynamic_broken_bonds, those nearer the boundary than the opening "
                                           "(by the midpoint's position at excavation)"),
    "side_rock": Metric(doc="the rock beside the domain's four sides at the end of the run (strips an eighth of the "
                            "side deep, the corners left out): its bonded network's secant moduli over those before "
                            "the wave, mean over the sides; the far-field springs (dynamic.boundary = spring) stand "
                            "for an intact exterior, one as damaged as this rock keeps about `shear` of their "
                            "stiffness (rockdyn.analysis.drift.side_rock)", keys={
        "constrained": Metric("", "constrained modulus M (uniaxial strain normal to the side), end over before"),
        "shear": Metric("", "shear modulus G (simple shear), end over before"),
        "shear_min": Metric("", "the softest side's G, end over before"),
        "broken_share": Metric("", "share of the strips' bonds intact before the wave that broke in it")}),
    "dynamic_break_front": Metric(doc="the dynamic breaks in eighths, in the order they broke: whether the damage "
                                      "spreads from the opening or the wave breaks the far field by itself "
                                      "(rockdyn.analysis.drift.break_front; empty lists below 8 breaks)", keys={
        "time": Metric("s", "each eighth's last break, from the dynamic stage's start"),
        "depth_median": Metric("m", "median distance from the opening's outline of each eighth's breaks nearer the "
                                    "opening than the boundary (null if none)"),
        "far_field_share": Metric("", "share of each eighth's breaks nearer the boundary than the opening")}),
    "dynamic_failure_depth": Metric("m", "failure depth at the end of the run: as static_failure_depth, over every "
                                         "bond broken by then"),
    "failure_depth_rule": Metric("", "the failure depth's rule in words"),
    "convergence_horizontal": Metric("m", _CONVERGENCE.format(when="at static equilibrium", where="springlines")),
    "convergence_vertical": Metric("m", _CONVERGENCE.format(when="at static equilibrium", where="back and floor")),
    "final_convergence_horizontal": Metric("m", _CONVERGENCE.format(when="at the end of the run", where="springlines")),
    "final_convergence_vertical": Metric("m", _CONVERGENCE.format(when="at the end of the run", where="back and floor")),
    "ppv_free_field": Metric("m/s", _PPV.format(what="free-field gauge (source side, half-way between the boundary "
                                                     "and the opening)")),
    "ppv_center": Metric("m/s", _PPV.format(what="rock at the opening's centre") + "; null when the opening covers the centre"),
    "ppv_column_center": Metric("m/s", "PPV of the damped free field's 1D column (the side boundaries' free field) at "
                                       "the opening's centre's place along the wave", when=DAMPED),
    "ppv_wall_max": Metric("m/s", "the largest speed of any wall particle (the rock bonded to the opening) over the "
                                  "dynamic stage"),
    "monitor_stress_change": Metric("", "largest change of the mean stress (sxx + syy) / 2 of the rock within two "
                                        "blocks of the free-field gauge over the dynamic stage, over its start value "
                                        "(without a wave: how well the viscous boundaries hold the static stress)"),
    "energy_balance": Metric(doc="the dynamic stage's energy balance, per metre of drift (rockdyn.analysis.drift."
                                 "energy_balance): boundary_work = kinetic + strain + friction + support + residual",
                             keys={
        "boundary_work": Metric("J/m", "work the boundary did on the rock: static forces, the wave's traction, dashpots "
                                       "(and far-field springs)"),
        "static_work": Metric("J/m", "of it, the static forces' (the in-situ reactions held, a dead load): their sum "
                                     "over the boundary's displacement since the stage began; what a loading system "
                                     "of no stiffness feeds a failing rock mass"),
        "kinetic": Metric("J/m", "kinetic energy at the end (zero at the start)"),
        "strain": Metric("J/m", "change of the elastic energy the bonds and contacts hold (the support's bars and "
                                "mesh included; LAMMPS: the grout's springs too)"),
        "friction": Metric("J/m", "energy Coulomb slip dissipated in the bonds and contacts"),
        "support": Metric("J/m", "the support's plastic flow and grout energy (YADE: the grout's held and slipped; "
                                 "LAMMPS: slipped, its held energy being in strain; 0 without support)"),
        "residual": Metric("J/m", "the rest: the elastic energy the broken bonds held, and the integration's error"),
        "broken_tension_min": Metric("J/m", "the least elastic energy the bonds the wave broke in tension held, "
                                            "0.5 T^2 / kn each"),
        "incident": Metric("J/m", "energy the incident wave carries across the source side, rho c int v^2 dt x its "
                                  "length (the scale of the balance's error; 0 without a wave)")}),
    "springline_hoop_static": Metric("Pa", "hoop stress (syy) at the springlines at the start of the dynamic stage: "
                                           "the volume-weighted mean of the rock within 15 degrees of the springlines "
                                           "from the wall to r = 2 a", when=CIRCLE),
    "springline_hoop_dynamic_peak": Metric("Pa", "the largest change of that hoop stress over the dynamic stage "
                                                 "(signed): the dynamic stress concentration", when=CIRCLE),
    "springline_hoop_peak_time": Metric("s", "when that change peaks, from the start of the dynamic stage", when=CIRCLE),
    "springline_hoop_rule": Metric("", "the springline hoop stress's rule in words", when=CIRCLE),
    "ejected_mass": Metric("kg/m", "mass of the ejected rock (ejection.csv: the fragments ejection_rule selects)",
                           when=OPENING),
    "ejected_fragments": Metric("", "ejected fragments", when=OPENING),
    "ejection_velocity_max": Metric("m/s", "the largest speed of an ejected fragment (its mass-weighted velocity) at "
                                           "the end of the run; 0 without ejection", when=OPENING),
    "ejection_velocity_mean": Metric("m/s", "mass-weighted mean speed of the ejected fragments; 0 without ejection",
                                     when=OPENING),
    "ejected_kinetic_energy": Metric("J/m", "kinetic energy of the ejected rock at the end of the run", when=OPENING),
    "energy_demand_max": Metric("kJ/m2", "support energy demand of the worst wall stretch (stretches.csv): the kinetic "
                                         "energy of the rock ejected from it over its wall area", when=OPENING),
    "ejection_rule": Metric("", "the ejection rule in words, with dynamic.ejection_velocity", when=OPENING),
    "stretch_length": Metric("m", "length of outline of each wall stretch, perimeter / dynamic.stretches", when=OPENING),
    "perimeter": Metric("m", "length of the opening's outline", when=OPENING),
    "support_energy_absorbed": Metric("kJ/m", "energy the bolts, grout, mesh and shotcrete hold at the end, per metre of drift: "
                                              "elastic energy held plus what plastic flow and slip dissipated (a parted "
                                              "segment keeps its plastic work, gives its elastic energy back)",
                                      when=SUPPORTED),
    "support_energy_static": Metric("kJ/m", "of that, what the static stage took after installation (force-free at "
                                            "installation: near 0)", when=SUPPORTED),
    "bolts": Metric("", "bolts in the model's row (bolts.csv)", when=SUPPORTED),
    "bolts_per_row": Metric("", "bolts the model's row stands for, thickness / support.row_spacing (per-bolt answers "
                                "are the model's divided by it)", when=SUPPORTED),
    "bolts_yielded": Metric("", "bolts whose bar or slider yielded (ruptured ones included)", when=SUPPORTED),
    "bolts_ruptured": Metric("", "bolts with a parted bar segment or slider", when=SUPPORTED),
    "bolt_load_max": Metric("kN", "the largest bar tension of any bolt, per bolt", when=SUPPORTED),
    "bolt_displacement_max": Metric("m", "the largest travel of a plate from its bolt's toe, along the bolt, from "
                                         "installation", when=SUPPORTED),
    "mesh_broken": Metric("", "whether a mesh segment parted (false without mesh)", when=SUPPORTED),
    "mesh_broken_at": Metric("", "the stretches (stretches.csv) where a mesh segment parted", when=SUPPORTED),
    "shotcrete_cracked": Metric("", "shotcrete segments cracked (brittle, at the layer's tensile strength)", when=SHOTCRETED),
    "shotcrete_segments": Metric("", "shotcrete segments in the layer", when=SHOTCRETED),
    "shotcrete_detached": Metric("", "share of the layer's adhesion bonds to the rock broken", when=SHOTCRETED),
    "shotcrete_cracked_at": Metric("", "the stretches (stretches.csv) where a shotcrete segment cracked", when=SHOTCRETED),
    "retained_mass": Metric("kg/m", "detached rock touching a plate, or the mesh or shotcrete still tied to a plate, "
                                    "at the end, moving or not: the support holds it (it and the rock behind it are "
                                    "not ejected)", when=SUPPORTED),
    "fs_energy_min": Metric("", "the smallest factor of safety on energy of a supported stretch (capacity remaining "
                                "/ the wave's demand); null when no stretch had a demand", when=SUPPORTED),
    "fs_displacement_min": Metric("", "the smallest factor of safety on displacement (a bolt's displacement capacity "
                                      "/ the largest of its stretch); null when no bolt moved", when=SUPPORTED),
    "verdict": Metric("", "the worst supported stretch's verdict: holds, marginal (an FS below "
                          "support.design_factor), fails (a bolt ruptured, the mesh broke or an FS below 1)",
                      when=SUPPORTED),
    "design_factor": Metric("", "support.design_factor, the FS a stretch must reach to hold", when=SUPPORTED),
    "network": Metric(doc="the domain network's static moduli and the wave speeds they give the boundaries and the "
                          "incident wave", keys=NETWORK),
    "adequacy": Metric(doc="the Eq. 1 check of the particle diameter against the input's shortest S wavelength",
                       when=WAVE, keys=ADEQUACY),
    "sample": Metric(doc="the Voronoi-clustered sample as built", keys=STATS),
    "micro": Metric(doc="the bond micro-parameters of the run (material.micro, with material.override)",
                    keys={k: Metric(f.unit, f.doc) for k, f in MICRO_FIELDS.items()}),
    "dt": Metric("s", "time step, dt_safety x dt_critical"),
    "dt_critical": Metric("s", "critical time step of the bonded network (Gershgorin bound over the particles)"),
    "dt_safety": Metric("", "time step over critical time step (run.dt_safety)"),
    "particles": Metric("", "particles of the model, the opening's included"),
    "bonds": Metric("", "bonds of the model"),
    "excavated": Metric("", "particles removed to excavate the opening"),
    "loop_wall_time": Metric("s", "wall time of the dynamic stage's stepping (YADE: its loop, records included; "
                                  "LAMMPS: its runs' Loop time)"),
    "record_wall_time": Metric("s", "wall time of the dynamic stage's records (histories, frames) within its loop",
                               when=on_engines(["yade"])),
    "stage_wall_time": Metric(doc="wall time of each stage, from when the engine announced its end (benchmarks/drift.py)",
                              keys={
        "insitu": Metric("s", "in-situ stage, the engine's start and reading its input included"),
        "relax": Metric("s", "excavation stage", when=OPENING),
        "support": Metric("s", "support installed and the static stage settled with it", when=SUPPORTED),
        "dynamic": Metric("s", "dynamic stage, writing the outputs included")}),
}
