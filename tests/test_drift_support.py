"""Ground support in the drift (issue 23) in the real YADE: installation, the per-bolt and per-stretch answers.

Reference values: the elements' closed forms are tested in tests/test_support.py; here the supported drift's own
bookkeeping is held against what the case states: a bar never pulls harder than its yield force fy A (a perfectly
plastic bar: rockdyn.support.bar_segment), support installed force-free takes (almost) nothing in the static
stage, and the per-stretch capacities spread each bolt's energy capacity (rockdyn.support.bolt_capacity) over its
tributary wall without losing or making any.
"""
import json
import math

import numpy as np
import pandas as pd
import pytest

from rockdyn import load_case, run_case, support
from rockdyn.cases import drift
from rockdyn.cases._drift_support import bolt_of
from rockdyn.engines import metric_table
from rockdyn.errors import ConfigError
from rockdyn.metricdoc import differences

# a small circular drift (a = 1.2 m in 7 m x 7 m, 0.12 m discs, 1 m blocks): about 900 particles, 10-15 s a run
SMALL = ["sample.width=7", "sample.height=7", "sample.mean_radius=0.12", "sample.edge_length=1.0",
         "opening.shape=circle", "opening.radius=1.2", "support.spacing=0.8", "run.frames=2"]
REBAR = SMALL + ["support.bolts=rebar", "support.mesh=true", "name=supported-rebar"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The REBAR drift on an engine, run once per module: (case, run folder, metrics)."""
    base, done = tmp_path_factory.mktemp("supported"), {}

    def on(engine):
        if engine not in done:
            case = load_case("drift", REBAR)
            done[engine] = case, base / engine, run_case(case, base / engine, engine=engine)
        return done[engine]
    return on


@pytest.fixture(scope="module", params=["yade", pytest.param("lammps", marks=pytest.mark.lammps)])
def rebar(request, runs):
    return runs(request.param)


@pytest.mark.yade
def test_support_is_installed_force_free_and_settles(rebar):
    case, out, m = rebar
    assert m["static_steps"]["support_steps"] >= 1000
    hist = pd.read_csv(out / "support_histories.csv")
    fy = case.params["support"]["bolt"]["yield_stress"] * support.bar_area(case.params["support"]["bolt"])
    first = hist.filter(like="_force").iloc[0].to_numpy()
    assert np.all(first < 0.01 * fy), f"bolt loads at the wave's start {first} N, against fy A = {fy:.4g} N"
    capacity = m["bolts"] * support.bolt_capacity(bolt_of(case.params["support"]), case.params["support"]["grout"])["energy"] / 1e3
    assert 0 <= m["support_energy_static"] < 1e-5 * capacity


@pytest.mark.yade
def test_bolts_report_per_bolt_within_the_bar_strength(rebar):
    case, out, m = rebar
    bolts = pd.read_csv(out / "bolts.csv")
    s = case.params["support"]
    assert len(bolts) == m["bolts"] == len(drift.spec(load_case("drift", REBAR))["model"].extra["support"]["bolts"])
    fy = s["bolt"]["yield_stress"] * support.bar_area(s["bolt"]) / 1e3
    assert bolts.peak_load.max() <= fy * (1 + 1e-9)                   # per bolt (the row's force / per)
    assert bolts.peak_load.min() > 0 and bolts.energy.min() >= 0
    assert set(bolts.state) <= {"elastic", "yielded", "ruptured"}
    assert m["bolts_ruptured"] == int((bolts.state == "ruptured").sum())
    assert m["bolt_load_max"] == pytest.approx(bolts.peak_load.max())


@pytest.mark.yade
def test_stretch_capacities_spread_the_bolts_without_loss(rebar):
    case, out, m = rebar
    st = pd.read_csv(out / "stretches.csv")
    spec = drift.spec(load_case("drift", REBAR))["model"].extra["support"]
    area = (st.s_end - st.s_start).iloc[0] * case.params["sample"]["thickness"]
    bolts_energy = spec["capacity"]["energy"] * spec["per"] * len(spec["bolts"])
    nodes = pd.read_csv(out / "support_nodes.csv")
    assert st.bolts.sum() == pytest.approx(len(spec["bolts"]))
    total = (st.capacity * area).sum() * 1e3                           # J
    mesh = total - bolts_energy
    # what is left is the mesh's: its energy per m2 over its length (the nodes' spacing, plate to plate) x T
    mesh_length = (len(nodes[nodes.kind != 0]) - 1) * spec["mesh_segment"]
    assert mesh == pytest.approx(spec["mesh_capacity"] * mesh_length * case.params["sample"]["thickness"], rel=0.02)
    supported = st[st.verdict != "unsupported"]
    demand = supported.demand.to_numpy()
    fs = np.where(demand > 0, (supported.capacity - (supported.support_energy - supported.support_energy_dynamic))
                  / np.where(demand > 0, demand, 1), np.inf)
    assert np.allclose(supported.fs_energy, fs)
    assert set(st.verdict) <= {"holds", "marginal", "fails", "unsupported"}
    assert m["verdict"] in {"holds", "marginal", "fails"}


@pytest.mark.yade
def test_every_supported_metrics_key_is_declared(rebar):
    case, out, m = rebar
    undeclared, missing = differences(metric_table("drift"), json.loads((out / "metrics.json").read_text()), case.params)
    assert not undeclared and not missing, f"undeclared: {sorted(undeclared)}; declared, not written: {sorted(missing)}"


@pytest.mark.yade
@pytest.mark.parametrize("engine", ["yade", pytest.param("lammps", marks=pytest.mark.lammps)])
def test_pretension_is_set_at_installation_and_only_relaxes(tmp_path, engine):
    # yielding bolts (60 kN slider, a 0.5 m toe anchor holding 100 kN at 200 kN/m) pretensioned to 30 kN, no wave:
    # the free length's bars pull exactly 30 kN at installation, and the support stage can only relax it (the plate
    # seats on the wall, the anchor's grout stretches). Measured: four of seven bolts keep 76-85 %, three plates seat
    # into the wall's roughness (one disc per plate) and lose it.
    sets = SMALL + ["support.bolts=yielding", "support.bolt.yield_force=60e3", "support.bolt.slip_length=0.1",
                    "support.bolt.pretension=30e3", "support.grout.shear_strength=200e3", "input.wave=none",
                    "dynamic.duration=0.002", "run.frames=0", "name=pretension"]
    case = load_case("drift", sets)
    spec = drift.spec(case)["model"].extra["support"]
    pre = np.array(spec["bonds"]["pretension"])
    assert np.all(pre[np.array(spec["bonds"]["kind"]) != 0] == 0) and pre.max() == pytest.approx(30e3 * spec["per"])
    out = tmp_path / "pretension"
    run_case(case, out, engine=engine)
    bonds = pd.read_csv(out / "support_bonds.csv")
    free = bonds[pre > 0]
    assert np.allclose(free.peak_tension, 30e3 * spec["per"], rtol=1e-6)
    first = pd.read_csv(out / "support_histories.csv").filter(like="_force").iloc[0].to_numpy() / spec["per"]
    assert np.all((first >= 0) & (first <= 30e3 * (1 + 1e-6))), first
    assert np.all(bonds.plastic == 0)                                   # nothing slid or yielded


@pytest.mark.yade
@pytest.mark.lammps
def test_supported_drift_on_lammps_agrees_with_yade(runs):
    # the same layout, law and stages on both engines (what differs is stated in engines/lammps/drift_support.py:
    # bars' kn at the planned length, plates cleared off the rock as laid out, not as installed). Measured over
    # three samples (packing/Voronoi seeds 1/2, 3/13, 4/14): every bolt in the same state on both; the loaded bolts'
    # (peak above fy A / 4) peak loads within 7.1 %, the support's absorbed energy within 8.6 % (+8.6, +0.1, +0.7 %)
    (case, y_out, y), (_, l_out, lm) = runs("yade"), runs("lammps")
    by, bl = pd.read_csv(y_out / "bolts.csv"), pd.read_csv(l_out / "bolts.csv")
    assert list(bl.state) == list(by.state)
    fy = case.params["support"]["bolt"]["yield_stress"] * support.bar_area(case.params["support"]["bolt"]) / 1e3
    loaded = (by.peak_load > fy / 4).to_numpy()
    assert loaded.any()
    assert np.allclose(bl.peak_load[loaded], by.peak_load[loaded], rtol=0.10)
    assert lm["support_energy_absorbed"] == pytest.approx(y["support_energy_absorbed"], rel=0.15)
    assert lm["verdict"] == y["verdict"]


# Energy balance: the boundary's work is the difference of the wave's flux in and out, so its error scales with the
# wave's energy, not with what the support took: closure is measured against `incident` (rho c int v^2 dt x the
# source side). Measured here: residual / incident = -7.8e-5 supported and -7.9e-5 unsupported on YADE (leapfrog's
# staggering of force and displacement), -7.8e-5 supported on LAMMPS (its terms: the bonds' and contacts'
# `compute pe`, the plugin's rockdyn/ledger and the free-field fix's work); tolerance 2e-4.
BALANCE = 2e-4
ENGINES = ["yade", pytest.param("lammps", marks=pytest.mark.lammps)]


@pytest.mark.yade
@pytest.mark.parametrize("engine", ENGINES)
def test_energy_balance_of_a_supported_drift_closes(tmp_path, engine):
    # unbreakable rock (no bond-break energy to guess) and weak bolts (20 MPa bar, 5 kN/m grout) that the wave makes
    # slip and yield: boundary work = kinetic + strain + friction + support, to the balance's resolution
    case = load_case("drift", REBAR + ["bonds.breakable=false", "support.bolt.yield_stress=20e6",
                                       "support.grout.shear_strength=5e3", "input.ppv=3", "run.frames=0", "name=balance"])
    e = run_case(case, tmp_path / "balance", engine=engine)["energy_balance"]
    assert e["support"] > 0 and e["friction"] > 0 and e["incident"] > 0
    assert abs(e["residual"]) < BALANCE * e["incident"], e


@pytest.mark.yade
@pytest.mark.parametrize("engine", ENGINES)
def test_energy_balance_leaves_at_least_the_broken_bonds_energy(runs, engine):
    # breakable rock: the residual holds the elastic energy of the bonds that broke, at least 0.5 T^2 / kn for each
    # broken in tension
    e = runs(engine)[2]["energy_balance"]
    assert e["residual"] > e["broken_tension_min"] - BALANCE * e["incident"], e


@pytest.mark.yade
def test_support_frames_open_in_paraview_with_the_bolts_and_mesh(rebar):
    import meshio

    case, out, m = rebar
    index = (out / "support.pvd").read_text()
    assert index.count("<DataSet") == case.params["run"]["frames"]
    frame = meshio.read(out / "frames" / "support_f001.vtu")
    spec = drift.spec(load_case("drift", REBAR))["model"].extra["support"]
    assert len(frame.points) == len(spec["nodes"]["kind"])
    kinds = frame.cell_data["kind"][0]
    assert set(kinds) == {0, 2} and len(kinds) == sum(1 for k in spec["bonds"]["kind"] if k != 1)     # bars, mesh
    assert {"state", "tension", "yielded"} <= set(frame.cell_data)


def test_bolt_layout_is_symmetric_about_the_crown_and_stands_in_the_rock():
    sp = drift.spec(load_case("drift", REBAR))
    su, model = sp["model"].extra["support"], sp["model"]
    p = load_case("drift", REBAR).params
    cx, cy = sp["center"]
    heads = np.array([[b["x"], b["y"]] for b in su["bolts"]])
    # a bolt at the crown, then every 0.8 m of arc each way to 120 degrees: 2 floor(1.2 * 2 pi/3 / 0.8) + 1
    assert len(heads) == 2 * math.floor(1.2 * 2 * math.pi / 3 / 0.8) + 1
    mirrored = np.column_stack([2 * cx - heads[:, 0], heads[:, 1]])
    assert np.allclose(np.sort(mirrored, axis=0), np.sort(heads, axis=0), atol=1e-6)
    pos = np.array(su["nodes"]["positions"])
    n_rock = len(model.particles.radius)
    radius = np.array(su["nodes"]["radius"])
    sample = sp["model"].particles
    rock = np.setdiff1d(np.arange(n_rock), model.groups["opening"])
    for b in su["bolts"]:
        head, toe = pos[b["head"] - n_rock], pos[b["toe"] - n_rock]
        assert drift.inside(p["opening"], sp["center"], head[None])[0]                  # the plate in the opening
        assert not drift.inside(p["opening"], sp["center"], toe[None])[0]
        # the bolt's length from its plate's seat on the wall (the plate's radius inside it) to the toe ...
        seat = np.array([b["x"], b["y"]]) - np.array(b["axis"]) * radius[b["head"] - n_rock]
        assert np.hypot(*(toe - seat)) == pytest.approx(p["support"]["bolt"]["length"], rel=1e-9)
        # ... and the plate itself off the rock left after excavation (moved into the opening along the axis)
        gap = np.hypot(*(sample.positions[rock] - head).T) - sample.radius[rock] - radius[b["head"] - n_rock]
        assert gap.min() >= 0
    grout = np.array(su["bonds"]["kind"]) == 1
    partners = np.array(su["bonds"]["j"])[grout]
    assert partners.max() < n_rock and not np.isin(partners, model.groups["opening"]).any()
    # the bar's steel: each node its segment's, the toe half of one (the plate holds the other half at the head)
    steel = sum(m for m, k in zip(su["nodes"]["mass"], su["nodes"]["kind"]) if k == 0)
    b = p["support"]["bolt"]
    assert steel == pytest.approx(len(su["bolts"]) * su["per"] * b["density"] * support.bar_area(b)
                                  * (b["length"] - su["segment"] / 2), rel=1e-9)


def test_plastic_length_of_a_grouted_bar_and_capacities():
    # rockdyn.support: 20 mm bar, fy 500 MPa: fy A = 157.08 kN; s_b 400 kN/m carries it away in 2 fy A / s_b = 0.785 m
    bolt = dict(type="rebar", length=2.4, diameter=0.02, young=200e9, yield_stress=500e6, rupture_strain=0.05)
    grout = {"shear_strength": 400e3}
    assert support.plastic_length(bolt, grout) == pytest.approx(2 * 157079.6 / 400e3, rel=1e-6)
    cap = support.bolt_capacity(bolt, grout)
    lp = support.plastic_length(bolt, grout)
    assert cap["displacement"] == pytest.approx(0.05 * lp)
    assert cap["energy"] == pytest.approx(157079.6 * (0.05 * lp - 0.0025 * lp / 2), rel=1e-6)
    yielding = dict(bolt, type="yielding", yield_force=80e3, slip_length=0.6, anchor_length=0.5)
    cap = support.bolt_capacity(yielding, grout)
    assert cap["energy"] == pytest.approx(80e3 * 0.6 + 80e3 * (80e3 * 1.9 / (200e9 * math.pi * 1e-4)) / 2, rel=1e-9)
    assert support.mesh_capacity({"strength": 50e3, "elongation": 0.1}) == pytest.approx(2500.0)


@pytest.mark.parametrize("sets, field", [
    (["support.mesh=true"], "support.mesh"),                                          # mesh needs bolts
    (["support.bolts=yielding"], "support.bolt.yield_force"),                         # a slider needs its force
    (["support.bolts=rebar", "support.bolt.rupture_strain=0.001"], "support.bolt.rupture_strain"),
    (["support.bolts=rebar", "support.mesh=true", "support.cover=10"], "support.cover"),   # one bolt: no mesh span
    (["support.bolts=yielding", "support.bolt.yield_force=50e3", "support.bolt.slip_length=0.3",
      "support.bolt.anchor_length=3"], "support.bolt.anchor_length"),
    (["support.bolts=rebar", "support.spacing=0.1"], "support.spacing"),
    (["support.bolts=rebar", "support.bolt.pretension=200e3"], "support.bolt.pretension"),     # above fy A = 157 kN
    (["support.shotcrete=true"], "support.shotcrete"),                                # shotcrete needs bolts
    (["support.bolts=rebar", "support.mesh=true", "support.shotcrete=true"], "support.shotcrete"),   # one or the other
    (["support.bolts=rebar", "support.shotcrete=true", "support.shotcrete_properties.poisson=0.5"],
     "support.shotcrete_properties.poisson"),
])
def test_bad_support_input_is_refused_naming_the_field(sets, field):
    with pytest.raises(ConfigError) as err:
        drift.spec(load_case("drift", SMALL + sets))
    assert err.value.field == field


# ---------------------------------------------------------------------------------------------------- shotcrete
SHOTCRETE = SMALL + ["support.bolts=rebar", "support.shotcrete=true", "name=shotcrete"]


def test_shotcrete_layout_bonds_each_node_to_the_rock_and_no_neighbours_overlap():
    # rockdyn.support.shotcrete_segment / adhesion_link: a segment E t w / d (d as laid), cracking at ft t w; each
    # layer node (not the plates) bonded to one rock particle, at the adhesion strength times its share of wall
    sp = drift.spec(load_case("drift", SHOTCRETE))
    su, model = sp["model"].extra["support"], sp["model"]
    layer = load_case("drift", SHOTCRETE).params["support"]["shotcrete_properties"]
    n_rock, T = len(model.particles.radius), model.thickness
    kind, radius = np.array(su["nodes"]["kind"]), np.array(su["nodes"]["radius"])
    pos = np.array(su["nodes"]["positions"])
    B = {k: np.array(v) for k, v in su["bonds"].items()}
    seg = B["kind"] == support.BOND_SHOTCRETE
    i, j = B["i"][seg] - n_rock, B["j"][seg] - n_rock
    d = np.hypot(*(pos[i] - pos[j]).T)
    assert np.all(radius[i] + radius[j] <= 0.9 * d * (1 + 1e-12))
    assert np.allclose(B["kn"][seg], layer["young"] * layer["thickness"] * T / d, rtol=1e-12)
    assert np.allclose(B["ks"][seg], B["kn"][seg] / (2 * (1 + layer["poisson"])), rtol=1e-12)
    assert np.allclose(B["tensile"][seg], layer["tensile_strength"] * layer["thickness"] * T)
    glue = B["kind"] == support.BOND_ADHESION
    layer_nodes = np.nonzero(kind == support.NODE_SHOTCRETE)[0] + n_rock
    assert sorted(B["i"][glue]) == sorted(layer_nodes) and B["j"][glue].max() < n_rock
    assert not np.isin(B["j"][glue], model.groups["opening"]).any()
    assert np.allclose(B["tensile"][glue], layer["adhesion"] * su["shotcrete_segment"] * T)
    # the row runs plate to plate: one segment more than its nodes on each span
    assert seg.sum() == len(layer_nodes) + len(su["bolts"]) - 1


@pytest.fixture(scope="module", params=ENGINES)
def shotcreted(request, tmp_path_factory):
    case = load_case("drift", SHOTCRETE)
    out = tmp_path_factory.mktemp("shotcrete") / request.param
    return case, out, run_case(case, out, engine=request.param)


@pytest.mark.yade
def test_shotcrete_is_installed_force_free_and_cracks_within_its_layer(shotcreted):
    case, out, m = shotcreted
    su = drift.spec(case)["model"].extra["support"]
    assert m["shotcrete_segments"] == sum(1 for k in su["bonds"]["kind"] if k == support.BOND_SHOTCRETE)
    assert 0 <= m["shotcrete_cracked"] <= m["shotcrete_segments"] and 0 <= m["shotcrete_detached"] <= 1
    bonds = pd.read_csv(out / "support_bonds.csv")
    assert m["shotcrete_cracked"] == int(bonds[bonds.kind == support.BOND_SHOTCRETE].state.sum())
    st = pd.read_csv(out / "stretches.csv")
    assert st.shotcrete_cracked.sum() == m["shotcrete_cracked"]
    # force-free at installation: the static stage leaves the layer (and the bolts) next to nothing
    assert 0 <= m["support_energy_static"] < 1e-3
    # ParaView: bars and layer segments as lines between the support's own nodes (the adhesion to the rock not drawn)
    import meshio

    frame = meshio.read(out / "frames" / "support_f001.vtu")
    lines = frame.cells_dict["line"]
    assert lines.min() >= 0 and lines.max() < len(frame.points) == len(su["nodes"]["kind"])
    assert set(frame.cell_data["kind"][0]) == {support.BOND_BAR, support.BOND_SHOTCRETE}


@pytest.mark.yade
def test_energy_balance_of_a_shotcreted_drift_leaves_at_least_the_broken_bonds_energy(shotcreted):
    # the residual holds the elastic energy of the rock and layer bonds that broke: never below 0.5 T^2 / kn of those
    # broken in tension (a layer laid with overlapping nodes made energy when it cracked: -84 kJ/m here)
    e = shotcreted[2]["energy_balance"]
    assert e["residual"] > e["broken_tension_min"] - BALANCE * e["incident"], e


@pytest.mark.yade
@pytest.mark.parametrize("engine", ENGINES)
def test_energy_balance_of_an_unbreakable_shotcreted_drift_closes(tmp_path, engine):
    # rock and layer that never break: boundary work = kinetic + strain + friction + support to the balance's resolution
    case = load_case("drift", SHOTCRETE + ["bonds.breakable=false", "support.shotcrete_properties.tensile_strength=1e12",
                                           "support.shotcrete_properties.adhesion=1e12", "input.ppv=3", "run.frames=0",
                                           "name=balance"])
    e = run_case(case, tmp_path / "balance", engine=engine)["energy_balance"]
    assert e["incident"] > 0
    assert abs(e["residual"]) < BALANCE * e["incident"], e
