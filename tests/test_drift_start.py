"""The drift's affine start reaches the same static state as the ramp from rest, in fewer steps (issue 22, sec. 1).

insitu.start = "affine" strains the packing to the in-situ stress by the network's own plane-strain moduli in one
step of the affine velocity field (the bonds take its shear part from the velocities), then steps to equilibrium
with the boundary forces on at once; "rest" ramps the forces from the unstrained packing, the route before.
Reference: the "rest" route on the same sample. Tolerances: ring stresses within 1 % (the issue's), static broken
bonds within the seed scatter of the rest route (the issue's).
"""
import numpy as np
import pandas as pd
import pytest

from rockdyn import load_case, run_case
from rockdyn.analysis import drift as analysis

pytestmark = pytest.mark.yade

SMALL = ["opening.shape=circle", "opening.radius=0.6", "sample.width=4.0", "sample.height=4.0", "sample.mean_radius=0.05",
         "sample.edge_length=0.4", "insitu.sxx=20e6", "insitu.syy=10e6", "run.frames=0"]


def _rings(run_dir, m):
    static = pd.read_csv(run_dir / "static.csv")
    r = pd.read_csv(run_dir / "final.csv").r.to_numpy()
    return analysis.ring_profiles(analysis.stresses(static, r, 1.0, m["sample"]["porosity"], (2.0, 2.0)), 0.6, 1.8, 0.2)


def test_the_affine_start_gives_the_ring_stresses_of_the_ramp_from_rest(tmp_path):
    # Unbreakable bonds (the elastic state), sxx = 2 syy, the wave off: only the static stages differ.
    runs = {}
    for start in ("rest", "affine"):
        case = load_case("drift", SMALL + ["bonds.breakable=false", "input.wave=none", "dynamic.duration=1e-4",
                                           f"insitu.start={start}", f"name={start}"])
        runs[start] = (tmp_path / start, run_case(case, tmp_path / start))
    rest, affine = (_rings(*runs[k]) for k in ("rest", "affine"))
    assert len(rest) >= 8
    for c in ("stt", "srr"):
        err = (affine[c] / rest[c] - 1).abs()
        assert err.max() < 0.01, pd.DataFrame({"r": rest.r, "rest": rest[c], "affine": affine[c]}).to_string()
    steps = {k: runs[k][1]["static_steps"]["insitu_steps"] for k in runs}
    assert steps["affine"] <= steps["rest"] / 2, steps


@pytest.mark.slow
def test_the_affine_start_breaks_the_bonds_of_the_ramp_from_rest_within_seed_scatter(tmp_path):
    # Breakable bonds, two samples (Voronoi and packing seeds 2 and 1, the default, and 4 and 4).
    broken = {"rest": [], "affine": []}
    for voronoi, packing in ((2, 1), (4, 4)):
        for start in broken:
            case = load_case("drift", SMALL + ["input.wave=none", "dynamic.duration=1e-4", f"sample.voronoi_seed={voronoi}",
                                               f"sample.packing_seed={packing}", f"insitu.start={start}",
                                               f"name={start}-{voronoi}"])
            broken[start].append(run_case(case, tmp_path / f"{start}-{voronoi}")["static_broken_bonds"])
    rest, affine = np.array(broken["rest"]), np.array(broken["affine"])
    scatter = rest.max() - rest.min()
    assert scatter > 0 and np.all(np.abs(affine - rest) <= scatter), broken
    assert abs(np.mean(affine - rest)) <= np.std(rest), broken
