"""Static suite in the real YADE on a small Voronoi sample (0.5 x 1 m): brittle tension, confinement."""
import numpy as np
import pytest

from rockdyn import load_case, run_case

pytestmark = pytest.mark.yade

# porosity 0.19: a box of 10 x 20 diameters has a large loosely packed wall layer, and at 0.18 its packing does not
# relax (largest overlap 0.02-0.05 r for seeds 1-10: refused, rockdyn.samples.make_sample)
SMALL = ["sample.width=0.5", "sample.height=1.0", "sample.mean_radius=0.025", "sample.porosity=0.19"]


RUN_DIRS = {}


@pytest.fixture(scope="module")
def static_runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("static")
    RUN_DIRS.update({name: d / name for name in ("tension", "ucs", "confined")})
    return {
        # to max_strain (stop_drop 0): the drop measured after the peak is the test's end, not its stop at 30 %
        "tension": run_case(load_case("direct-tension", SMALL + ["test.stop_drop=0.0"]), d / "tension"),
        "ucs": run_case(load_case("ucs", SMALL + ["test.max_strain=4e-3"]), d / "ucs"),
        "confined": run_case(load_case("triaxial", SMALL + ["test.confinement=4e6", "test.max_strain=4e-3"]), d / "confined"),
    }


def test_direct_tension_is_brittle_and_breaks_joints(static_runs):
    m = static_runs["tension"]
    assert m["drop_after_peak"] > 0.8                       # issue 3: stress falls > 80 % after the peak
    assert m["broken_tension_joint"] > 0
    assert m["broken_tension_intra"] == 0                   # Table 2: intact tension cut-off inf
    assert m["peak_stress"] > 0


def test_break_records_agree_and_follow_the_law(static_runs):
    # static2d scans the bonds only when YADE's interaction count or the law's plastic slip moved and keeps the
    # broken counts as bonds break: the last record's counts must be those of bonds.csv. The mode is what the law
    # did: intact rock (tensile strength inf) can only fail in shear, and under compression it does
    import pandas as pd

    for name, m in static_runs.items():
        bonds = pd.read_csv(RUN_DIRS[name] / "bonds.csv")
        last = pd.read_csv(RUN_DIRS[name] / "histories.csv").iloc[-1]
        joint, state = bonds.joint.to_numpy() == 1, bonds.state.to_numpy()
        assert last.broken_tension == (state == 1).sum() and last.broken_shear == (state == 2).sum(), name
        assert last.broken_joint == ((state > 0) & joint).sum() and last.broken_intra == ((state > 0) & ~joint).sum(), name
        assert m["broken_tension_intra"] == 0, name
        assert np.all(bonds.time[state > 0] > 0), name
    assert static_runs["ucs"]["broken_shear_intra"] > 0


def test_peak_strength_rises_with_confinement(static_runs):
    assert static_runs["confined"]["peak_stress"] > static_runs["ucs"]["peak_stress"] + 4e6
    assert static_runs["confined"]["residual_stress"] > static_runs["ucs"]["residual_stress"]


def test_quasi_static_settings_recorded(static_runs):
    for m in static_runs.values():
        assert m["damping"] == 0.2 and m["density_scale"] == 1.0 and m["strain_rate"] > 0
        assert m["sample"]["coordination"] > 4.5


def test_network_solve_gives_the_yade_tension_slope(static_runs):
    # rockdyn.samples.network solves the same discs and bonds statically (no YADE, no time). YADE's slope is
    # a fit over the pre-crack window of a dynamic run at a finite rate; on the 1 x 2 m paper sample the two
    # agree to 0.5 % in E' and 0.4 % in nu' (Table 6 notes), so 2 % and 3 % here.
    from rockdyn.cases import static
    from rockdyn.samples import network

    res = network.model_tension_test(static.build(load_case("direct-tension", SMALL)))
    m = static_runs["tension"]
    assert res["modulus_2d"] == pytest.approx(m["modulus_2d"], rel=0.02)
    assert res["poisson_2d"] == pytest.approx(m["poisson_2d"], rel=0.03)


def test_calibrated_material_meets_its_targets(tmp_path):
    # issue 3: calibrated E within 10 % and tensile strength within 15 % of the targets, re-measured
    # here on the paper sample with the committed calibrated.toml (targets: references/paper.toml)
    from rockdyn.calibration import paper_targets

    targets = paper_targets()
    tension = run_case(load_case("direct-tension"), tmp_path / "tension")
    assert tension["micro"]["joint_tensile_strength"] != 0.5e6     # really the calibrated file
    assert tension["modulus_2d"] == pytest.approx(targets["modulus_2d"], rel=0.10)
    assert tension["peak_stress"] == pytest.approx(targets["tensile_strength"], rel=0.15)


def test_final_frame_reads_back_in_meshio(static_runs, tmp_path):
    import meshio

    from rockdyn.frames import write_frame
    import numpy as np
    bonds = np.array([[0, 1], [1, 2], [2, 3]])
    path = write_frame(tmp_path / "f.vtu", np.column_stack([np.arange(4.0), np.zeros(4)]), np.full(4, 0.1), np.ones((4, 2)),
                       np.array([0, 0, 1, 1]), bonds, np.array([0, 1, 0]), np.array([0, 1, 0]))
    mesh = meshio.read(path)
    assert mesh.points.shape == (4, 3)
    assert list(mesh.point_data["fragment_id"]) == [0, 0, 1, 1]          # the broken bond 1-2 splits it in two
    lines = [c for c in mesh.cells if c.type == "line"][0].data
    assert lines.tolist() == bonds.tolist()
    assert static_runs["ucs"]["fragments"] >= 2                            # the compression test broke the sample
