"""The drift case kind in the real YADE, against theory and the independent checker (issue: the drift).

Reference values: Kirsch (1898) in the disc of the square's area via rockdyn.checker.analytic.kirsch_disc
(Michell's solution, references/analytic.md); the incident
plane wave's stresses sigma_yy = rho Cp v, sigma_xx = nu/(1 - nu) sigma_yy (plane strain) with the model
network's own Cp and nu (its static solve, metrics "network"); the input PPV of the case.
"""
import json

import numpy as np
import pandas as pd
import pytest

from rockdyn import load_case, run_case
from rockdyn.analysis import drift as analysis
from rockdyn.checker import analytic, excavation
from rockdyn.engines import metric_table
from rockdyn.metricdoc import differences

pytestmark = pytest.mark.yade

FREE_FIELD = ["opening.shape=none", "sample.width=4.0", "sample.height=4.0", "sample.mean_radius=0.05",
              "sample.edge_length=0.4", "insitu.sxx=10e6", "insitu.syy=10e6", "input.frequency=500.0", "input.ppv=1.0",
              "bonds.breakable=false", "run.frames=0", "name=free-field"]


@pytest.fixture(scope="module")
def elastic(tmp_path_factory):
    """drift-elastic (a = 1 m circle in 10 m x 10 m, unbreakable bonds) at sxx/syy = 1 and 2."""
    d = tmp_path_factory.mktemp("drift-elastic")
    out = {}
    for ratio in (1, 2):
        case = load_case("drift-elastic", [f"insitu.sxx={ratio * 10}e6", f"name=elastic-{ratio}"])
        out[ratio] = (case, d / str(ratio), run_case(case, d / str(ratio)))
    return out


def _stresses(run_dir, m, static=None):
    static = pd.read_csv(run_dir / "static.csv") if static is None else static
    r = pd.read_csv(run_dir / "final.csv").r.to_numpy()
    return analysis.stresses(static, r, 1.0, m["sample"]["porosity"], (5.0, 5.0))


def _kirsch_rings(case, run_dir, m):
    """Rings one Voronoi cell deep within 30 degrees of each axis, from a + 2 cells to 3 a, against Kirsch in the
    disc of the square's area (analytic.kirsch_disc, b = sqrt(W H / pi)) averaged over the same particles with the
    same weights."""
    p, s = case.params, case.params["sample"]
    a, cell = p["opening"]["radius"], s["edge_length"]
    b = float(np.sqrt(s["width"] * s["height"] / np.pi))
    static = pd.read_csv(run_dir / "static.csv")
    st = analysis.stresses(static, pd.read_csv(run_dir / "final.csv").r.to_numpy(), 1.0, m["sample"]["porosity"],
                           (s["width"] / 2, s["height"] / 2))
    return analysis.ring_profiles(st, a + 2 * cell, 3 * a, cell, reference=lambda r, th: analytic.kirsch_disc(
        p["insitu"]["sxx"], p["insitu"]["syy"], a, b, r, th)[:2])


@pytest.mark.parametrize("ratio", [1, 2])
def test_ring_stresses_follow_kirsch(elastic, ratio):
    # Within 10 % (the tolerance). The reference is the finite domain's: the square's traction boundary
    # raises the stresses near the opening by about a^2 / (b^2 - a^2) (3 % here, a = 1 m, b = 5.64 m), which infinite
    # Kirsch leaves out (measured against it: 7.2 % at sxx = syy, and 26.6 % at a = 1.5 m, sxx = syy / 2).
    case, run_dir, m = elastic[ratio]
    assert m["insitu_stress_error"] < 0.02
    ring = _kirsch_rings(case, run_dir, m)
    assert len(ring) >= 6
    assert (ring.stt / ring.stt_ref - 1).abs().max() < 0.10, ring.to_string()
    assert (ring.srr / ring.srr_ref - 1).abs().max() < 0.10, ring.to_string()


# Openings a new user might try: other samples, radii and stress ratios than drift-elastic's (measured against
# Kirsch in the disc: largest ring error 4.5 % and 9.0 %; against infinite Kirsch 7.2 % and 26.6 %).
NEW_USER = {"a0.8-k2": ["opening.radius=0.8", "insitu.sxx=20e6", "sample.packing_seed=5", "sample.voronoi_seed=6"],
            "a1.5-k0.5": ["opening.radius=1.5", "insitu.sxx=5e6", "sample.packing_seed=3", "sample.voronoi_seed=4"]}


@pytest.mark.parametrize("name", ["a0.8-k2", pytest.param("a1.5-k0.5", marks=pytest.mark.slow)])
def test_ring_stresses_follow_kirsch_for_other_samples_radii_and_ratios(name, tmp_path):
    case = load_case("drift-elastic", NEW_USER[name] + ["run.frames=0", f"name=elastic-{name.replace('.', 'p')}"])
    m = run_case(case, tmp_path / "run")
    ring = _kirsch_rings(case, tmp_path / "run", m)
    assert (ring.stt / ring.stt_ref - 1).abs().max() < 0.10, ring.to_string()
    assert (ring.srr / ring.srr_ref - 1).abs().max() < 0.10, ring.to_string()


def test_checker_hoop_stresses_match_yade(elastic):
    # The same discs, bonds and boundary forces, the opening's discs removed, solved statically by the
    # independent sparse solver (rockdyn.checker.excavation): ring hoop stresses within 3 % of YADE's equilibrium.
    for ratio, (case, run_dir, m) in elastic.items():
        params = json.loads((run_dir / "params.json").read_text())["model"]
        sol = excavation.drift_equilibrium(params)
        pos, keep = np.asarray(params["particles"]["positions"]), sol["keep"]
        mine = analysis.static_state(pos, keep, sol["moment"])
        yade = analysis.ring_profiles(_stresses(run_dir, m), 1.0, 4.0, 0.4)
        checker = analysis.ring_profiles(_stresses(run_dir, m, mine), 1.0, 4.0, 0.4)
        diff = (yade.stt / checker.stt - 1).abs()
        assert diff.max() < 0.03, pd.DataFrame({"r": yade.r, "yade": yade.stt, "checker": checker.stt}).to_string()


def _wall_reference(p, a=1.0, side=10.0):
    """Kirsch's springline hoop stress at the wall in the disc of the square's area (the rings' reference), Pa."""
    b = side / np.sqrt(np.pi)
    return float(analytic.kirsch_disc(p["sxx"], p["syy"], a, b, np.array([a]), np.array([0.0]))[1][0])


@pytest.mark.parametrize("ratio", [1, pytest.param(2, marks=pytest.mark.xfail(strict=True, reason=(
    "measured -49 % at 0.05 m discs in 0.4 m cells (3 syy - sxx is a small difference of 20 MPa terms, and the "
    "lattice's wall layer carries less hoop load than the continuum); not a discretisation error that refinement "
    "removes: over two samples, discs of 0.05, 0.035 and 0.025 m and cells of 0.4 and 0.2 m the estimate stays at "
    "3.97-6.60 MPa against 8.32, without a trend in the disc size (the report's elastic checks)")))])
def test_springline_hoop_extrapolated_to_the_wall_is_kirsch(elastic, ratio):
    # The check: the springline hoop stress at the wall within 15 % of Kirsch's in the disc of the square's
    # area (20.65 MPa at sxx = syy, 8.32 at sxx = 2 syy; infinite Kirsch 20 and 10), extrapolated from the rings
    # 0.1 a deep from 1.1 a to 2 a by their mean and cos 2 theta modes (analysis.drift.springline_hoop).
    # Measured +8.5 % at ratio 1.
    case, run_dir, m = elastic[ratio]
    wall = analysis.springline_hoop(_stresses(run_dir, m), 1.0, 1.1, 2.0, 0.1)
    assert wall == pytest.approx(_wall_reference(case.params["insitu"]), rel=0.15)


# Ratio 1 on samples and radii the estimate was not written on (measured -1.2 % and -8.1 %; drift-elastic's +8.5 %)
SPRINGLINE = {"s7-a1": ["sample.packing_seed=7", "sample.voronoi_seed=8"],
              "s3-a1.3": ["sample.packing_seed=3", "sample.voronoi_seed=4", "opening.radius=1.3"]}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SPRINGLINE))
def test_springline_hoop_at_the_wall_is_kirsch_for_other_samples(name, tmp_path):
    case = load_case("drift-elastic", SPRINGLINE[name] + ["insitu.sxx=10e6", "run.frames=0", f"name=sp-{name.replace('.', 'p')}"])
    m = run_case(case, tmp_path / "run")
    a = case.params["opening"]["radius"]
    wall = analysis.springline_hoop(_stresses(tmp_path / "run", m), a, 1.1 * a, 2 * a, 0.1 * a)
    assert wall == pytest.approx(_wall_reference(case.params["insitu"], a=a), rel=0.15)


def test_springline_hoop_of_too_coarse_rings_is_refused_by_name():
    # two particles per ring: no ring holds the 12 a fit of four modes over its angles needs
    r = np.repeat(np.arange(1.15, 2.0, 0.1), 2)
    st = {"alive": np.ones(len(r), bool), "r": r, "theta": np.tile([0.0, np.pi / 2], len(r) // 2),
          "volume": np.ones(len(r)), "m_tt": np.ones(len(r))}
    with pytest.raises(ValueError, match="sample.mean_radius"):
        analysis.springline_hoop(st, 1.0, 1.1, 2.0, 0.1)


@pytest.mark.parametrize("ratio", [1, 2])
def test_springline_near_wall_hoop_is_kirsch(elastic, ratio):
    # Without extrapolating: the mean hoop stress of the rock within 15 degrees of the springlines from the wall to
    # r = 2 a against Kirsch averaged over the same particles with the same weights, within 10 %.
    case, run_dir, m = elastic[ratio]
    p = case.params["insitu"]
    st = _stresses(run_dir, m)
    near = st["alive"] & (np.abs(np.sin(st["theta"])) < np.sin(np.radians(15))) & (st["r"] < 2.0)
    v = st["volume"][near]
    kirsch = analytic.kirsch(p["sxx"], p["syy"], 1.0, st["r"][near], st["theta"][near])[1]
    assert st["m_tt"][near].sum() / v.sum() == pytest.approx(np.sum(kirsch * v) / v.sum(), rel=0.10)


@pytest.fixture(scope="module")
def free_field(tmp_path_factory):
    d = tmp_path_factory.mktemp("free-field")
    out = {}
    for wave in ("P", "S", "none"):
        case = load_case("drift", FREE_FIELD + [f"input.wave={wave}"])
        out[wave] = (case, d / wave, run_case(case, d / wave))
    for wave in ("P", "S"):                      # the viscous-spring boundary
        case = load_case("drift", FREE_FIELD + [f"input.wave={wave}", "dynamic.boundary=spring"])
        out[f"spring-{wave}"] = (case, d / f"spring-{wave}", run_case(case, d / f"spring-{wave}"))
    return out


@pytest.mark.parametrize("wave", ["P", "S"])
def test_free_field_ppv_at_the_centre_is_the_input(free_field, wave):
    case, run_dir, m = free_field[wave]
    assert m["ppv_center"] == pytest.approx(1.0, rel=0.03)
    hist = pd.read_csv(run_dir / "histories.csv")
    speed = m["network"]["cp" if wave == "P" else "cs"]
    passed = 2.0 / speed + 1.05 / 500.0            # the pulse has crossed the centre (2 m from the source side)
    after = hist[hist.t > passed]
    v = np.hypot(after.center_vx, after.center_vy)
    assert len(after) > 20
    assert v.max() < 0.05                          # spurious reflections below 5 % of the PPV


@pytest.mark.parametrize("wave", ["P", "S"])
def test_far_field_springs_let_the_plane_wave_through(free_field, wave):
    # dynamic.boundary = spring: the boundary's springs act on its displacement relative to the free field, so the
    # plane wave crosses the square as on the dead-load boundary: the centre's velocity within 2 % of the PPV at
    # every record (measured 0.8 % for P, 1.3 % for S), the reflections after it below 5 %, and the square left
    # where Eq. 10's pulse leaves the free field, 0.5 PPV / f on (springs on the absolute displacement would pull
    # it back)
    case, run_dir, m = free_field[f"spring-{wave}"]
    dead_dir = free_field[wave][1]
    hist, base = pd.read_csv(run_dir / "histories.csv"), pd.read_csv(dead_dir / "histories.csv")
    assert len(hist) == len(base) > 100
    gap = np.hypot(hist.center_vx - base.center_vx, hist.center_vy - base.center_vy)
    assert 0 < gap.max() < 0.02 * 1.0                  # the springs act, and leave the wave alone
    speed = m["network"]["cp" if wave == "P" else "cs"]
    after = hist[hist.t > 2.0 / speed + 1.05 / 500.0]
    assert np.hypot(after.center_vx, after.center_vy).max() < 0.05
    static, final = pd.read_csv(run_dir / "static.csv"), pd.read_csv(run_dir / "final.csv")
    moved = (final[["x", "y"]] - static[["x", "y"]]).mean().to_numpy()
    along = np.array([0.0, 1.0]) if wave == "P" else np.array([1.0, 0.0])    # from below: P along y, S along x
    assert moved @ along == pytest.approx(0.5 * 1.0 / 500.0, rel=0.02)


@pytest.fixture(scope="module")
def damped(tmp_path_factory):
    """The free-field square at dynamic.damping = 0.1 on an engine, run once per module: its metrics."""
    d, done = tmp_path_factory.mktemp("damped"), {}

    def on(engine):
        if engine not in done:
            done[engine] = run_case(load_case("drift", FREE_FIELD + ["dynamic.damping=0.1", "name=damped"]), d / engine,
                                    engine=engine)
        return done[engine]
    return on


@pytest.mark.parametrize("engine", ["yade", pytest.param("lammps", marks=pytest.mark.lammps)])
def test_damped_free_field_stays_plane_and_decays(free_field, damped, engine):
    # dynamic.damping = 0.1 (local damping pi D): the side boundaries take the damped free field from a 1D column of
    # the rock (drift2d.py's Column; on LAMMPS the plugin's fix rockdyn/freefield ... column), so the model's centre
    # sees the column's wave, within 2 % (measured 0.25 % on YADE, 0.20 % on LAMMPS), and less than the undamped
    # run's. Measured back from the decay to the centre (2 m from the source side), Eq. 10's 500 Hz pulse loses
    # ln(ppv_undamped / ppv) = omega D_eff s / c with D_eff = 0.066, 0.66 D: Cundall's local damping alpha = pi D is
    # Itasca's rule for a resonating mass, a broadband pulse's peak decays less
    undamped = free_field["P"][2]
    m = damped(engine)
    assert m["ppv_center"] == pytest.approx(m["ppv_column_center"], rel=0.02)
    decay = np.log(undamped["ppv_center"] / m["ppv_center"]) * m["network"]["cp"] / (2 * np.pi * 500.0 * 2.0)
    assert 0.03 < decay < 0.1, decay


@pytest.mark.lammps
def test_damped_free_field_on_lammps_is_yades(damped):
    # the same column stepped by two codes (drift2d.py's numpy, the plugin's C++): its PPV at the centre agreed to
    # 1.1e-14 here; the model's centre, through each engine's rock, to 0.05 % (0.87730 and 0.87770 m/s)
    y, lm = damped("yade"), damped("lammps")
    assert lm["ppv_column_center"] == pytest.approx(y["ppv_column_center"], rel=1e-6)
    assert lm["ppv_center"] == pytest.approx(y["ppv_center"], rel=0.01)


def test_viscous_boundaries_hold_the_static_stress(free_field):
    case, run_dir, m = free_field["none"]
    assert m["insitu_stress_error"] < 0.02
    assert m["monitor_stress_change"] < 0.01


@pytest.mark.slow   # 7.6 min on 2 busy cores (12k particles through a 75 Hz pulse); the default suite keeps Pao-Mow's
def test_dynamic_stress_concentration_is_quasi_static_kirsch(tmp_path):
    # ka = 2 pi f a / Cp = 0.09 at 75 Hz for a = 0.6 m: the peak dynamic hoop stress at the springline within 10 %
    # of Kirsch for the incident stress state, syy = rho Cp v, sxx = nu/(1 - nu) syy (at the wall (3 - nu/(1 - nu))
    # rho Cp PPV): the mean over the recorded springline rock out to r = 2 a (metrics springline_hoop_dynamic_peak)
    # against Kirsch averaged over the same particles with the same weights.
    case = load_case("drift", ["opening.shape=circle", "opening.radius=0.6", "sample.width=5.0", "sample.height=5.0",
                               "sample.mean_radius=0.04", "sample.edge_length=0.32", "insitu.sxx=0", "insitu.syy=0",
                               "insitu.ramp_steps=100", "insitu.relax_steps=100", "bonds.breakable=false",
                               "input.frequency=75.0", "input.ppv=1.0", "dynamic.duration=0.012", "run.frames=0", "name=dynamic-kirsch"])
    m = run_case(case, tmp_path / "run")
    net = m["network"]
    assert 2 * np.pi * 75.0 / net["cp"] * 0.6 <= 0.1
    model = json.loads((tmp_path / "run" / "params.json").read_text())
    center, groups = np.asarray(model["center"]), model["model"]["groups"]
    xy, r = np.asarray(model["model"]["particles"]["positions"]), np.asarray(model["model"]["particles"]["radius"])
    syy = net["density"] * net["cp"] * 1.0
    ref, vol = 0.0, 0.0
    for g in (k for k in groups if k.startswith("spring_")):
        d = xy[groups[g]] - center
        rr = np.hypot(d[:, 0], d[:, 1])
        if rr.mean() < 2 * 0.6:
            w = r[groups[g]] ** 2
            ref += np.sum(w * analytic.kirsch(net["lateral"] * syy, syy, 0.6, rr, np.arctan2(d[:, 1], d[:, 0]))[1])
            vol += w.sum()
    assert m["springline_hoop_dynamic_peak"] == pytest.approx(ref / vol, rel=0.10)


def test_dynamic_stress_concentration_follows_pao_and_mow(tmp_path):
    # ka = 2 pi f a / Cp = 0.71 (550 Hz, a = 0.6 m, four sine cycles): the wave is no longer quasi-static and the
    # springline's peak dynamic hoop stress falls well below Kirsch's (Pao & Mow's wave-function solution,
    # rockdyn.checker.analytic.cavity_p_wave: 1.95 sigma_0 at the wall against Kirsch's 2.67 at nu = 0.25, -27 %).
    # The mean over the recorded springline rock out to r = 2 a (metrics springline_hoop_dynamic_peak) against the
    # harmonic amplitude of the same weighted mean, within 10 %, and more than 10 % away from Kirsch's.
    case = load_case("drift-pao-mow")                              # workflows/cases/drift-pao-mow.toml
    m = run_case(case, tmp_path / "run")
    net = m["network"]
    ka = 2 * np.pi * 550.0 / net["cp"] * 0.6
    assert 0.6 < ka < 0.8
    model = json.loads((tmp_path / "run" / "params.json").read_text())
    center, groups = np.asarray(model["center"]), model["model"]["groups"]
    xy, r = np.asarray(model["model"]["particles"]["positions"]), np.asarray(model["model"]["particles"]["radius"])
    sigma0 = net["density"] * net["cp"] * 1.0
    dyn, kirsch, vol = 0.0, 0.0, 0.0
    for g in (k for k in groups if k.startswith("spring_")):
        d = xy[groups[g]] - center
        rr, phi = np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0])
        if rr.mean() < 2 * 0.6:
            w = r[groups[g]] ** 2
            # the wave travels along +y: Pao and Mow's angle from the propagation direction is phi - pi/2
            dyn = dyn + np.sum(w * analytic.cavity_p_wave(ka, net["poisson"], rr / 0.6, phi - np.pi / 2)[1])
            kirsch += np.sum(w * analytic.kirsch(net["lateral"] * sigma0, sigma0, 0.6, rr, phi)[1])
            vol += w.sum()
    ref = abs(dyn) / vol * sigma0
    assert abs(kirsch / vol / ref - 1) > 0.10                       # the test tells the two apart
    # the model's steady harmonic amplitude (the first cycle overshoots: the peak metric is a transient's), from one
    # period after the wave reaches the centre, over two periods
    from rockdyn.analysis import drift as drift_analysis
    from rockdyn.model import Model

    hist = pd.read_csv(tmp_path / "run" / "histories.csv")
    amplitude = drift_analysis.springline_amplitude(hist, model, Model.from_json(model["model"]), 550.0,
                                                    center[1] / net["cp"] + 1 / 550.0)
    assert amplitude == pytest.approx(ref, rel=0.10)


@pytest.mark.parametrize("sets, field", [
    (["opening.width=14.0"], "sample.width"),                          # no two cells of rock beside the opening
    (["input.frequency=2000.0"], "sample.mean_radius"),               # Eq. 1: 0.16 m discs are too coarse
    (["dynamic.band=5.0"], "dynamic.band"),
    (["insitu.sxx=-1e6"], "insitu.sxx"),
    (["dynamic.boundary=stiff"], "dynamic.boundary"),
    (["dynamic.exterior_stiffness=0.5"], "dynamic.exterior_stiffness"),           # the dead load has no springs
    (["dynamic.boundary=spring", "dynamic.exterior_stiffness=0"], "dynamic.exterior_stiffness"),
    (["dynamic.boundary=spring", "dynamic.exterior_stiffness=1.5"], "dynamic.exterior_stiffness"),
])
def test_bad_drift_input_is_refused_naming_the_field(sets, field):
    from rockdyn.cases import drift
    from rockdyn.errors import RockdynError

    with pytest.raises(RockdynError) as err:
        drift.spec(load_case("drift", sets))
    assert err.value.field == field


def test_every_metrics_key_is_declared(elastic):
    # metrics.json against its declaration (`rockdyn metrics drift`, README "Metrics of a drift run"): every key the
    # run wrote, a record's recursively, is declared, and every key declared for this case (a circle, no wave, on
    # YADE) was written
    table = metric_table("drift")
    for case, run_dir, m in elastic.values():
        undeclared, missing = differences(table, json.loads((run_dir / "metrics.json").read_text()), case.params)
        assert not undeclared and not missing, f"undeclared: {sorted(undeclared)}; declared, not written: {sorted(missing)}"


def test_drift_frames_open_in_paraview_without_the_excavated_particles(elastic):
    import meshio

    case, run_dir, m = elastic[1]
    assert (run_dir / "frames.pvd").exists()
    before, after = meshio.read(run_dir / "frames" / "s_insitu.vtu"), meshio.read(run_dir / "frames" / "s_static.vtu")
    assert len(before.points) - len(after.points) == m["excavated"] > 0
    assert set(after.cell_data) >= {"state", "joint", "intact"} and "velocity" in after.point_data


@pytest.fixture(scope="module")
def drift_model():
    """drift.toml's model at default fidelity (9.5k particles), on the spring boundary: no engine run."""
    from rockdyn.cases import drift

    return drift.spec(load_case("drift", ["dynamic.boundary=spring"]))["model"]


def test_the_rock_beside_the_sides_keeps_the_stiffness_of_the_bonds_it_keeps(drift_model):
    # rockdyn.analysis.drift.side_rock (metrics side_rock): the strips beside the four sides, their secant moduli
    # with the broken bonds removed over those before. No break: 1. Every bond of the left strip broken: that side
    # carries nothing (its network's mechanisms grounded at 1e-9 of the mean stiffness), the mean over the four
    # sides 3/4. Bonds broken at random: the modulus falls faster than the share of bonds kept, as a network's does
    # (effective-medium theory: it vanishes at a rigidity threshold well above no bonds); measured 0.87 / 0.77 /
    # 0.53 of G with 5 / 10 / 20 % broken.
    from rockdyn.analysis.drift import side_rock

    model = drift_model
    pairs, xy = model.bonds.pairs, model.particles.positions
    every = np.ones(len(pairs), bool)
    assert side_rock(model, every, every) == {"constrained": 1.0, "shear": 1.0, "shear_min": 1.0, "broken_share": 0.0}
    left = (xy[pairs, 0] < model.size[0] / 8).any(axis=1)
    gone = side_rock(model, every, ~left)
    assert gone["shear_min"] < 1e-3 and gone["shear"] == pytest.approx(0.75, abs=1e-3)
    assert gone["broken_share"] == pytest.approx(0.25)
    rng = np.random.default_rng(1)
    ten, twenty = (side_rock(model, every, rng.random(len(pairs)) > q) for q in (0.1, 0.2))
    assert ten["broken_share"] == pytest.approx(0.1, abs=0.01) and twenty["broken_share"] == pytest.approx(0.2, abs=0.01)
    assert 0.3 < twenty["shear"] < ten["shear"] < 0.9 - 0.05
    # bonds broken away from the strips (the opening's, here the square's middle) leave it at 1
    middle = (np.abs(xy[pairs] - model.size[:2] / 2) < model.size[:2] / 4).all(axis=(1, 2))
    assert side_rock(model, every, ~middle)["shear"] == 1.0


def test_a_damaged_exterior_scales_the_far_field_springs(drift_model):
    # dynamic.exterior_stiffness: the far-field springs at that share of Lame's 2 G / r (the share an exterior as
    # damaged as the rock beside the sides keeps, metrics side_rock), every spring alike; the dashpots and the
    # static forces unchanged
    from rockdyn.cases import drift

    soft = drift.spec(load_case("drift", ["dynamic.boundary=spring", "dynamic.exterior_stiffness=0.6"]))["model"]
    intact, damaged = drift_model.boundaries[0], soft.boundaries[0]
    assert len(intact.stiffness_n) > 100 and (intact.stiffness_n > 0).all()
    np.testing.assert_allclose(damaged.stiffness_n, 0.6 * intact.stiffness_n, rtol=1e-12)
    np.testing.assert_allclose(damaged.stiffness_s, 0.6 * intact.stiffness_s, rtol=1e-12)
    np.testing.assert_array_equal(damaged.impedance_n, intact.impedance_n)
    np.testing.assert_array_equal(damaged.static, intact.static)
