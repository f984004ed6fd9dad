"""The drift kind on LAMMPS: an opening in the Voronoi rock under in-situ stress, struck by a plane wave, as
yade_scripts/drift2d.py, in one in.lmp with the same stages:

1. in-situ: each boundary particle's share of the in-situ traction (per-particle values read from
   data.lmp) ramped over ramp_steps (the plugin's fix rockdyn/ramp; from the affine start on at once, after one
   step at the velocity field of the in-situ strains, `velocity set`), local damping (fix damping/cundall),
   until the unbalanced force is below insitu.tolerance and the stress region's Love-Weber stress (compute
   stress/atom, pair and bond parts) is within 2 % of the request;
2. excavation: the opening's particles deleted with their bonds; the forces and torques they exerted on
   the wall (each wall particle's force and torque before minus after, damping off) relaxed to zero over
   relax_steps (fix rockdyn/ramp), then to equilibrium again;
   (2b) the ground support, if the case has bolts: installed at the rock's present state and to equilibrium with
   it (rockdyn.engines.lammps.drift_support);
3. dynamic: the free-field viscous boundary of rockdyn.model.FreeFieldBoundary, the plugin's fix
   rockdyn/freefield on the boundary's particles: static force + the plane wave's traction + normal and
   shear Lysmer dashpots on the velocity relative to the free field (a corner particle's two sides summed:
   sum of L n, and C = sum Cn n n + Cs s s), with far-field springs K = sum Kn n n + Ks s s on the displacement
   since the stage began less the free field's (the fix's `spring` keyword), local damping pi D when D > 0; the
   energy balance's terms as YADE's (ENERGY_TERMS, the boundary's work from the fix), from the stage's start at
   rest.

Differences from the YADE script, stated: the unbalanced force is the mean |f| over the mean |normal
bond force| (YADE: over the mean |contact force|), with f after the local damping; the ramp is continuous
(YADE: stepped every 100 steps); a break in the static stages is dated 0, as YADE's.
"""
from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd

from ...model import FreeFieldBoundary, PlaneWave
from . import drift_support, template
from .reader import (atom_dump, bond_state, check_finite, frame, frames, full_state, loop_time, print_table,
                     write_bonds)
from .template import num

PROPERTIES = ("fsx", "fsy", "lnx", "lny", "cxx", "cxy", "cyy", "x0", "y0", "kxx", "kxy", "kyy", "xs", "ys", "spring")
STAGES = ("insitu", "relax", "support", "dynamic")
# the energy balance's held and dissipated terms as LAMMPS prints them (J): elastic energy of the bonds and
# contacts; Coulomb slip of bonds and contacts; the support's plastic flow and grout slip (compute rockdyn/ledger)
ENERGY_TERMS = "$(c_pe_bond+c_pe_pair:%.17g) $(c_ledger[1]+c_ledger[2]:%.17g) $(c_ledger[3]+c_ledger[4]:%.17g)"


def check(model, params) -> None:
    template.check_damping(model, local_damping=True)


def _particle_values(model) -> dict:
    """Per boundary or springline particle (0-based id), in PROPERTIES order: the boundary's summed static force
    (N), sum of L n (m), dashpot tensor C (N s/m), initial position (m), far-field spring tensor K (N/m) and
    room for its position at the dynamic stage's start (m, the fix's to fill) (zeros off the boundary), and the
    number k of its springline gauge spring_<k> plus one (0 in none). The gauges are values, not LAMMPS groups:
    a paper-size drift has more of them than LAMMPS's 32 groups."""
    (ff,) = model.of_type("boundaries", FreeFieldBoundary)
    out = {}
    kn_all = ff.stiffness_n if len(ff.stiffness_n) else np.zeros(len(ff.ids))
    ks_all = ff.stiffness_s if len(ff.stiffness_s) else np.zeros(len(ff.ids))
    for p, n, length, f0, cn, cs, kn, ks in zip(ff.ids, ff.normal, ff.length, ff.static, ff.impedance_n, ff.impedance_s,
                                                 kn_all, ks_all):
        s = np.array([-n[1], n[0]])
        c = cn * np.outer(n, n) + cs * np.outer(s, s)
        k = kn * np.outer(n, n) + ks * np.outer(s, s)
        v = out.setdefault(int(p), np.zeros(10))
        v += [f0[0], f0[1], length * n[0], length * n[1], c[0, 0], c[0, 1], c[1, 1], k[0, 0], k[0, 1], k[1, 1]]
    pos = model.particles.positions
    out = {p: list(v[:7]) + [pos[p, 0], pos[p, 1]] + list(v[7:]) + [0.0, 0.0, 0.0] for p, v in out.items()}
    for k, name in enumerate(_springs(model)):
        for p in model.groups[name]:
            out.setdefault(int(p), [0.0] * len(PROPERTIES))[-1] = float(k + 1)
    return out


def _springs(model) -> list[str]:
    """The springline gauges (spring_<k>) the model records, in order."""
    gauges = model.recorders[0].groups
    return [g for g in gauges if g.startswith("spring_") and len(model.groups.get(g, []))]


def _volume(model, ids) -> float:
    """Summed bulk volume (m^3) of particles `ids`: pi r^2 T / (1 - porosity), as analysis.drift.bulk_volume."""
    r = model.particles.radius[np.asarray(ids, int)]
    return float(np.sum(math.pi * r * r * model.thickness / (1 - model.extra["porosity"])))


def _wave_force(model, wave) -> list[str]:
    """The free-field boundary's dynamic force: the plugin's fix rockdyn/freefield (rockdyn_bond.cpp) on the
    boundary's particles, the static force + the plane wave's traction -sigma.n L T (sigma = rho c v A,
    compression positive) + the dashpots C (vin pol - v), with tau = t - t0 - (k . x0 - origin) / c and vin the
    pulse at tau (Eq. 10's single 1 - cos pulse, or `cycles` sine cycles). The fix computes it as the atom-style
    variables it replaces did (fix addforce of fx_ff, fy_ff), to the last bit, on the boundary's particles only."""
    T = model.thickness
    k, pol = np.asarray(wave.direction, float), np.asarray(wave.polarisation, float)
    if wave.wave == "P":
        A = wave.lateral * np.eye(2) + (1 - wave.lateral) * np.outer(k, k)
    else:
        A = np.outer(k, pol) + np.outer(pol, k)
    zc = wave.density * wave.speed
    values = [k[0], k[1], pol[0], pol[1], wave.speed, wave.origin, wave.ppv, wave.frequency, wave.cycles, zc * T,
              A[0, 0], A[0, 1], A[1, 0], A[1, 1]]
    note = "# free field: t0 kx ky polx poly speed (m/s) origin (m) ppv (m/s) frequency (Hz) cycles rho*c*T A00 A01 A10 A11"
    column = ""
    if "free_field_column" in model.extra:
        # the damped free field: the 1D column beside the model (drift2d.py's Column), probed at the centre's place
        ffc = model.extra["free_field_column"]
        probe = float(np.dot(model.extra["stages"]["center"], k)) - wave.origin
        column = " column " + " ".join(num(v) for v in (ffc["spacing"], ffc["length"], wave.density, model.run.damping, probe))
        note += ", then column spacing length (m) rho (kg/m3) alpha probe (m)"
    return [note, "fix             free_field boundary rockdyn/freefield v_t0 " + " ".join(num(v) for v in values) + column
            + _spring_keyword(model)]


def _spring_keyword(model) -> str:
    """The fix's trailing `spring` keyword when the boundary has far-field springs (d_kxx d_kxy d_kyy)."""
    (ff,) = model.of_type("boundaries", FreeFieldBoundary)
    return " spring" if len(ff.stiffness_n) else ""


def _groups(model) -> list[str]:
    names = [g for g, ids in model.groups.items() if len(ids) and not g.startswith("spring_")]
    return [template.group(g, model.groups[g]) for g in names]


def _spring_stress(model, name, k) -> list[str]:
    """An equal-style variable syy_<name> (Pa, compression positive): the Love-Weber syy of the particles of
    springline gauge k (d_spring = k + 1)."""
    V = _volume(model, model.groups[name])
    return [f"variable        myy_{name} atom c_moment[2]*(d_spring=={k + 1})",
            f"compute         myy_{name} all reduce sum v_myy_{name}",
            f"variable        syy_{name} equal -c_myy_{name}/{num(V)}"]


def _stress(model, name) -> list[str]:
    """Equal-style variables s<c>_<name> (Pa, compression positive) of a group's Love-Weber stress."""
    V = _volume(model, model.groups[name])
    out = []
    for c, col in (("xx", 1), ("yy", 2), ("xy", 4)):
        out.append(f"compute         m{c}_{name} {name} reduce sum c_moment[{col}]")
        out.append(f"variable        s{c}_{name} equal -c_m{c}_{name}/{num(V)}")
    return out


def _stage_loop(name: str, model, condition: str) -> list[str]:
    """Step in chunks of 100 until `condition` (a LAMMPS if-expression) holds; fail past insitu.max_steps."""
    S = model.extra["stages"]
    return [
        "run             0 post no      # set up the stage's new fixes (the loop's runs skip the setup: pre no)",
        f"variable        {name}_start equal $(step)",
        f"label           {name}_loop",
        "run             100 pre no post no",
        f"variable        {name}_done equal step-v_{name}_start",
        f'if "{condition}" then "jump SELF {name}_end"',
        f'if "${{{name}_done}} > {int(S["max_steps"])}" then &\n'
        f'    "print \'rockdyn: stage {name} did not reach equilibrium (unbalanced force $(v_unbalanced) > tolerance '
        f'{S["tolerance"]:g}) in {int(S["max_steps"])} steps: raise insitu.max_steps or insitu.damping\'" "quit 1"',
        f"jump            SELF {name}_loop",
        f"label           {name}_end",
        f'print           "rockdyn-stage {name} steps=${{{name}_done}} unbalanced=$(v_unbalanced)" append stages.txt screen yes',
    ]


def write(model, params, run_dir) -> None:
    S = model.extra["stages"]
    G = model.groups
    (run_dir / "frames_raw").mkdir(exist_ok=True)
    supported = "support" in model.extra
    support_law = drift_support.law(model) if supported else None
    coeffs = template.write_data(model, run_dir / "data.lmp", params["case"].get("name", "drift"), extra=_particle_values(model),
                                 nodes=drift_support.nodes(model) if supported else None, more_laws=support_law)
    sxx, syy = model.extra["insitu"]
    scale = max(sxx, syy)
    wave = (model.of_type("loads", PlaneWave) or [None])[0]
    gauge_rec, frame_rec = model.recorders
    springs = _springs(model)
    velocity_gauges = [g for g in gauge_rec.groups if not g.startswith("spring_") and len(G.get(g, []))]
    L = [template.header(model, coeffs, PROPERTIES, support=supported), "group           rock type 1",
         "group           balance type 1     # the unbalanced force's particles: the rock, and the support once in",
         template.integrator(model, "rock"), ""]
    if supported:
        L += drift_support.contacts(model)
    L += _groups(model)
    L += ["", "# stress moments of the particles (N m): pair and bond parts of the virial, no kinetic part",
          "compute         moment all stress/atom NULL pair bond",
          "variable        fmag atom sqrt(fx*fx+fy*fy)",
          "compute         fmean balance reduce ave v_fmag",
          "compute         bond_force all bond/local force",
          "compute         bmean all reduce aveabs c_bond_force inputs local",
          "variable        unbalanced equal c_fmean/(c_bmean+1e-300)"]
    L += _stress(model, "stress_region")
    L += [f"variable        ex equal abs(v_sxx_stress_region-{num(sxx)})/{num(scale if scale > 0 else 1.0)}",
          f"variable        ey equal abs(v_syy_stress_region-{num(syy)})/{num(scale if scale > 0 else 1.0)}",
          "variable        insitu_error equal ternary(v_ex>v_ey,v_ex,v_ey)"]
    L += ["thermo          100",
          "thermo_style    custom step time ke v_unbalanced v_insitu_error c_breaks[1] c_breaks[2]",
          "thermo_modify   norm no flush yes", "",
          "# ---- stage 1: in-situ stress, ramped over ramp_steps (or at once from the affine start), local damping, "
          "to equilibrium"]
    ex, ey = S["prestrain"]
    ramp = int(S["ramp_steps"])
    L += ["# the boundary's static force ramped up: (step - 1) / ramp_steps of d_fsx, d_fsy, then all of it"
          if ramp else "# the boundary's static force, all of it from the start (the affine start)",
          f"fix             insitu boundary rockdyn/ramp up {1 if ramp else 0} {ramp} d_fsx d_fsy NULL",
          f"fix             local all damping/cundall {num(S['damping'])} {num(S['damping'])}"]
    if ex or ey:
        # the affine start (as drift2d.py): one step at the velocity field of the in-situ strains about the centre,
        # then all at rest; the bonds, force-free at the unstrained distances, take the shear part from the velocities
        cx, cy = S["center"]
        L += [f"variable        vx_affine atom -{num(ex)}*(x-{num(cx)})/dt",
              f"variable        vy_affine atom -{num(ey)}*(y-{num(cy)})/dt",
              "velocity        all set v_vx_affine v_vy_affine 0.0",
              "run             1",
              "velocity        all set 0.0 0.0 0.0",
              "set             group all omega 0.0 0.0 0.0"]
    L += _stage_loop("insitu", model, f"${{insitu_done}} >= {int(S['ramp_steps'])} && ${{unbalanced}} < "
                                      f"{S['tolerance']!r} && ${{insitu_error}} < 0.02")
    L += ['print           "rockdyn-insitu-stress $(v_sxx_stress_region) $(v_syy_stress_region) $(v_sxy_stress_region)" '
          "append stages.txt screen no",
          "write_dump      all custom frames_raw/s_insitu.dump id xu yu zu vx vy vz fx fy fz mass modify sort id "
          "format float %.17g",
          "rockdyn_write_bonds frames_raw/s_insitu-bonds.txt"]
    if len(G["opening"]):
        L += ["", "# ---- stage 2: excavation; the wall's forces from the opening relaxed over relax_steps",
              "unfix           local",
              "run             0 post no",
              "fix             before wall store/state 0 fx fy tqz",
              "delete_atoms    group opening bond yes compress no",
              "run             0 post no",
              "fix             after wall store/state 0 fx fy tqz",
              "variable        excavated_at equal $(step)",
              "# the wall's lost forces and torques, 1 - (step - excavated_at) / relax_steps of them, then none",
              f"fix             relax wall rockdyn/ramp down ${{excavated_at}} {int(S['relax_steps'])} "
              "f_before[1]-f_after[1] f_before[2]-f_after[2] f_before[3]-f_after[3]",
              f"fix             local all damping/cundall {num(S['damping'])} {num(S['damping'])}"]
        L += _stage_loop("relax", model, f"${{relax_done}} >= {int(S['relax_steps'])} && ${{unbalanced}} < {S['tolerance']!r}")
        L += ["unfix           relax"]
    if supported:
        L += drift_support.install(model, support_law, len(template.bond_types(model.bonds.law)[1]))
        L += _stage_loop("support", model, f"${{support_done}} >= 1000 && ${{unbalanced}} < {S['tolerance']!r}")
    L += ["write_dump      all custom frames_raw/s_static.dump id xu yu zu vx vy vz fx fy fz mass c_moment[1] c_moment[2] "
          "c_moment[4] modify sort id format float %.17g",
          "rockdyn_write_bonds frames_raw/s_static-bonds.txt",
          "", "# ---- stage 3: dynamic; free-field viscous boundary, material damping pi D",
          "unfix           local", "unfix           insitu",
          "velocity        all set 0.0 0.0 0.0",
          "set             group all omega 0.0 0.0 0.0",
          "variable        t0 equal $(time)",
          'print           "rockdyn-dynamic-t0 ${t0}" append stages.txt screen no',
          "# the energy balance's terms (J): elastic energy of bonds and contacts, what slip, plastic flow and grout",
          "# dissipated (compute rockdyn/ledger), the boundary's work (fix free_field's f_free_field[1]); their",
          "# values at rest at the stage's start (a run 0 tallies the energies)",
          "compute         pe_bond all pe bond",
          "compute         pe_pair all pe pair",
          "compute         ledger all rockdyn/ledger",
          "thermo_style    custom step time ke c_pe_bond c_pe_pair c_breaks[1] c_breaks[2]",
          "run             0 post no",
          f'print           "rockdyn-energy-start {ENERGY_TERMS}" append stages.txt screen no']
    if wave is not None:
        L += _wave_force(model, wave)
    else:                                   # the static force and the dashpots: fs - C v
        L.append("fix             free_field boundary rockdyn/freefield" + _spring_keyword(model))
    if model.run.damping:
        L.append(f"fix             material all damping/cundall {num(model.run.damping)} {num(model.run.damping)}")
    # histories: as YADE's recorders see a step (leapfrog velocities half a step on)
    wall_speed = "$(c_wall_speed)" if len(G["wall"]) else "0.0"
    values, columns = ["$(step)", "$(time-v_t0)", "$(ke+c_spin)", wall_speed, "$(c_breaks[1]+c_breaks[2])"], \
        ["step", "t", "kinetic_energy", "wall_speed_max", "breaks"]
    L += ["compute         spin all erotate/sphere",
          "variable        speed atom sqrt((vx+0.5*dt*fx/mass)^2+(vy+0.5*dt*fy/mass)^2)"]
    if len(G["wall"]):
        L.append("compute         wall_speed wall reduce max v_speed")
    for g in velocity_gauges:
        for c in "xy":
            L.append(template.group_velocity(f"{g}_v{c}", g, c))
            values.append(f"$(v_{g}_v{c})")
            columns.append(f"{g}_v{c}")
    for k, g in enumerate(springs):
        L += _spring_stress(model, g, k)
    L += _stress(model, "monitor")
    for g in springs:
        values.append(f"$(v_syy_{g})")
        columns.append(f"{g}_syy")
    values += ["$(v_sxx_monitor)", "$(v_syy_monitor)"]
    columns += ["monitor_sxx", "monitor_syy"]
    values += [f"$(f_free_field[1]:%.17g)", ENERGY_TERMS]
    columns += ["boundary_work", "strain_energy", "friction_dissipation", "support_dissipation"]
    if wave is not None and "free_field_column" in model.extra:
        values.append("$(f_free_field:%.17g)")
        columns.append("column_center_v")
    if supported:
        lines, more, names = drift_support.recorders(model)
        L += lines
        values += more
        columns += names
    (run_dir / "histories.columns").write_text(" ".join(columns) + "\n")
    L.append(f'fix             record all print {gauge_rec.every} "{" ".join(values)}" file histories.txt screen no')
    L += ['print           "rockdyn-stage dynamic start" append stages.txt screen yes',
          "variable        dynamic_start equal $(step)",
          template.progress(model.run.steps, start="v_dynamic_start"), template.run_with_frames(model, list(frame_rec.times)), "",
          template.final_state()]
    (run_dir / "in.lmp").write_text("\n".join(L) + "\n")
    (run_dir / "stages.txt").write_text("")


def read(model, params, run_dir) -> dict:
    n = len(model.particles.radius)
    pairs = model.bonds.pairs
    G = model.groups
    stages = (run_dir / "stages.txt").read_text()
    info = {}
    for name, steps, unbalanced in re.findall(r"rockdyn-stage (\w+) steps=(\S+) unbalanced=(\S+)", stages):
        info[f"{name}_steps"], info[f"{name}_unbalanced"] = int(float(steps)), float(unbalanced)
    (measured,) = re.findall(r"rockdyn-insitu-stress (\S+) (\S+) (\S+)", stages)
    info["insitu_stress"] = [float(v) for v in measured]
    (t0,) = [float(v) for v in re.findall(r"rockdyn-dynamic-t0 (\S+)", stages)]
    (start,) = re.findall(r"rockdyn-energy-start (\S+) (\S+) (\S+)", stages)
    info["energy_start"] = dict(zip(("strain_energy", "friction_dissipation", "support_dissipation"), map(float, start)))

    # bonds: the stage each broke in (0 in-situ, 1 relaxation, 2 dynamic), -1 for the excavated's
    raw = run_dir / "frames_raw"
    after_insitu, _ = bond_state(raw / "s_insitu-bonds.txt", pairs)
    after_static, _ = bond_state(raw / "s_static-bonds.txt", pairs)
    state, when = bond_state(run_dir / "final_bonds.txt", pairs)
    gone = np.zeros(n, bool)
    gone[G["opening"]] = True
    removed = gone[pairs[:, 0]] | gone[pairs[:, 1]]
    state = np.where(removed, -1, state)            # as YADE's ledger: a bond of an excavated particle is removed
    stage = np.where(after_insitu != 0, 0, np.where(after_static != 0, 1, 2))
    stage = np.where(state > 0, stage, 0)
    h = print_table(run_dir / "histories.txt", (run_dir / "histories.columns").read_text().split())
    time = np.where((state > 0) & (stage == 2), np.nan_to_num(when) - t0, 0.0)
    joint = model.bonds.joint
    write_bonds(run_dir, model, state, time=time, stage=stage)
    info["insitu_broken"] = int((after_insitu > 0).sum())
    static = (state > 0) & (stage <= 1)
    info["static_broken"] = {f"{mode}_{kind}": int((static & (state == code) & sel).sum())
                             for mode, code in (("tension", 1), ("shear", 2)) for kind, sel in (("joint", joint), ("intra", ~joint))}

    # histories: the bonds broken so far (the plugin's running count includes the static stages')
    hist = h.drop(columns=["step"])
    hist["broken"] = hist.pop("breaks")
    check_finite(hist, ["kinetic_energy", "monitor_syy"])
    support_columns = [c for c in hist.columns if c.startswith(("bolt", "mesh_fn"))]
    hist.drop(columns=support_columns).to_csv(run_dir / "histories.csv", index=False)

    # static.csv: positions at excavation and at equilibrium, stress moments (compression positive), alive
    insitu = full_state(atom_dump(raw / "s_insitu.dump"), model)
    dump = atom_dump(raw / "s_static.dump")
    st = full_state(dump, model)
    moments = np.zeros((n, 3))
    dump = dump[dump["id"] <= n]                     # the rock's (the support's nodes follow it)
    ids = dump["id"].to_numpy(int) - 1
    for k, col in enumerate(("c_moment[1]", "c_moment[2]", "c_moment[4]")):
        moments[ids, k] = -dump[col].to_numpy()
    pd.DataFrame({"x_excavated": insitu.x, "y_excavated": insitu.y, "x": np.where(st.alive, st.x, insitu.x),
                  "y": np.where(st.alive, st.y, insitu.y), "alive": st.alive, "mxx": moments[:, 0],
                  "myy": moments[:, 1], "mxy": moments[:, 2]}).to_csv(run_dir / "static.csv", index=False)
    for tag in ("s_insitu", "s_static"):
        frame(run_dir, model, tag)
    frames(run_dir, model, list(model.recorders[1].times))
    if "support" in model.extra:
        tags = ["s_static"] + [path.stem for path in sorted(raw.glob("f[0-9][0-9][0-9].dump"))]
        drift_support.save(run_dir, model, hist[["t"] + support_columns], stages, tags)
    end = full_state(atom_dump(run_dir / "final.dump"), model)
    p = model.particles
    end = end.assign(x=np.where(end.alive, end.x, insitu.x), y=np.where(end.alive, end.y, insitu.y))
    end[["x", "y", "vx", "vy"]].assign(r=p.radius, cell=p.cell, mass=p.mass, alive=end.alive).to_csv(
        run_dir / "final.csv", index=False)
    info["loop_wall_time"] = loop_time(run_dir / "log.lammps", after="rockdyn-stage dynamic start")
    steps = sum(info.get(f"{s}_steps", 0) for s in STAGES[:-1]) + model.run.steps     # all stages, as YADE's
    info.update(steps=steps, simulated_time=steps * model.run.dt, bonds_broken=int((state > 0).sum()))
    return info
