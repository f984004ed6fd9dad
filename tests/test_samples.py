"""Voronoi-clustered samples: dense, reproducible, one cell per particle, joints on cell faces."""
import numpy as np
import pytest
from scipy.spatial import Voronoi

from rockdyn import ConfigError, load_case
from rockdyn.samples import make_sample, voronoi

PARAMS = dict(width=1.0, height=1.0, mean_radius=0.02, radius_spread=0.3, porosity=0.18, packing_seed=3,
              edge_length=0.25, voronoi_seed=2, lloyd=3, bond_gap=0.4)


@pytest.fixture(scope="module")
def sample():
    return make_sample(PARAMS)


def test_reproducible_by_seed(sample):
    again = make_sample(PARAMS)
    assert np.array_equal(again.x, sample.x) and np.array_equal(again.bonds, sample.bonds)
    other = make_sample(dict(PARAMS, packing_seed=4))
    assert not np.array_equal(other.x[:50], sample.x[:50])


def test_packing_is_dense_and_bonded(sample):
    s = sample.stats
    assert s["porosity"] == pytest.approx(0.18, abs=1e-6)
    assert s["max_overlap"] < 0.01 * PARAMS["mean_radius"]          # relaxed: overlaps under 1 % of r
    assert s["coordination"] >= 4.8                                  # issue 3: "about 5 or more"
    assert np.all(sample.x - sample.r >= -1e-9) and np.all(sample.x + sample.r <= 1 + 1e-9)


def _window_coordination_scatter(p, width, height, window=0.5):
    """Standard deviation of the mean coordination number over window x height strips along x."""
    from rockdyn.samples import packing

    bonds = packing.neighbours(p["x"], p["y"], p["r"], 0.4, width, height, periodic_y=True)
    degree = np.bincount(bonds.ravel(), minlength=p["x"].size)
    strip = np.floor(p["x"] / window).astype(int)
    return float(np.std([degree[strip == k].mean() for k in range(int(round(width / window)))]))


def test_squeeze_evens_out_the_packing():
    # A packing minimised straight at porosity 0.18 keeps the clusters and voids of its random start: the mean
    # coordination over 0.5 m strips of a 4 x 0.5 m bar scatters by 0.23 (seed 3; seeds 1-5: 0.15-0.30); squeezed past the target first it
    # scatters by 0.086 (0.04-0.16). Uneven stiffness along a bar gives a wave a coda.
    from rockdyn.samples import packing

    plain = packing.pack(4.0, 0.5, 0.02, 0.3, 0.18, 3, periodic_y=True, squeeze=0.0)
    squeezed = packing.pack(4.0, 0.5, 0.02, 0.3, 0.18, 3, periodic_y=True)
    assert squeezed["max_overlap"] < 0.01 * 0.02
    assert _window_coordination_scatter(squeezed, 4.0, 0.5) < 0.7 * _window_coordination_scatter(plain, 4.0, 0.5)


def test_a_packing_that_does_not_relax_is_refused():
    # a budget of 200 FIRE iterations, which no packing of this size meets (it needs about 480)
    with pytest.raises(ConfigError, match="sample.porosity"):
        make_sample(PARAMS, max_sweeps=200)


def test_a_box_too_small_for_the_porosity_is_refused_with_the_reason():
    # 10 x 20 diameters at porosity 0.18: no seed of 1-10 packs without overlap (largest 0.02-0.05 r), the wall layers
    # are too loose; 0.19 packs every one (benchmarks/packing_seeds.py)
    with pytest.raises(ConfigError, match=r"sample.porosity: .*10 x 20 diameter box is too small"):
        make_sample(dict(PARAMS, width=0.4, height=0.8, packing_seed=1), max_sweeps=3000)
    assert make_sample(dict(PARAMS, width=0.4, height=0.8, packing_seed=1, porosity=0.19)).stats["max_overlap"] <= 0.005 * 0.02


def test_every_particle_in_exactly_one_cell(sample):
    pts = np.column_stack([sample.x, sample.y])
    d = np.linalg.norm(pts[:, None, :] - sample.seeds[None, :, :], axis=2)
    assert np.array_equal(np.argmin(d, axis=1), sample.cell)
    assert sample.cell.shape == sample.x.shape


def test_mean_edge_length_within_ten_percent(sample):
    assert sample.stats["mean_edge_length"] == pytest.approx(PARAMS["edge_length"], rel=0.10)


def test_joint_bonds_cross_cells_and_normals_are_perpendicular_to_the_face(sample):
    ci, cj = sample.cell[sample.bonds[:, 0]], sample.cell[sample.bonds[:, 1]]
    assert np.array_equal(sample.joint, ci != cj)
    vor = Voronoi(voronoi._mirrored(sample.seeds, sample.width, sample.height))
    faces = {}
    for (p, q), ridge in zip(vor.ridge_points, vor.ridge_vertices):
        if -1 not in ridge:
            a, b = vor.vertices[ridge]
            faces[(min(p, q), max(p, q))] = (b - a) / np.linalg.norm(b - a)
    for k in np.nonzero(sample.joint)[0]:
        n = sample.normal[k]
        assert np.linalg.norm(n) == pytest.approx(1.0)
        a, b = sample.face[k]
        face = faces[(min(a, b), max(a, b))]
        assert abs(np.dot(n, face)) < 1e-9


@pytest.mark.parametrize("override, field", [
    (["sample.mean_radius=0"], "sample.mean_radius"),
    (["sample.mean_radius=-0.01"], "sample.mean_radius"),
    (["sample.edge_length=0.1"], "sample.edge_length"),       # < 4 diameters of 0.04 m
    (["sample.porosity=0.1"], "sample.porosity"),
    (["sample.porosity=0.6"], "sample.porosity"),
    (["sample.radius_spread=0.9"], "sample.radius_spread"),
    (["test.confinement=-1e6"], "test.confinement"),
    (["test.type='shear'"], "test.type"),
    (["material.override.joint_tensile_strength=-1"], "material.override.joint_tensile_strength"),
])
def test_bad_sample_parameters_refused(override, field):
    with pytest.raises(ConfigError) as err:
        load_case("ucs", override)
    assert err.value.field == field


def test_the_drift_model_does_not_depend_on_the_blas_threads_or_kernel():
    # drift.toml's whole model (9513 discs, its network's moduli, wave origin and in-situ strain) built in fresh
    # processes (OpenBLAS reads these when numpy loads) with 1 and 2 BLAS threads and two of OpenBLAS's processor
    # kernels. Measured before the fixes: FIRE's np.vdot follows the thread count (more than 10,000 terms are split
    # over the threads) and the direct solve of the moduli the kernel (1e-13 relative); the default drift on LAMMPS
    # then broke 1541 or 1216 bonds by the thread count of its packing
    import os
    import subprocess
    import sys

    code = ("import hashlib, json; from rockdyn import load_case; from rockdyn.cases import drift; "
            "m = drift.build(load_case('drift')); "
            "print(hashlib.sha256(json.dumps(m.to_json(), sort_keys=True).encode()).hexdigest(), len(m.particles.radius))")
    out = {}
    for kernel, threads in (("Haswell", "1"), ("Haswell", "2"), ("Sandybridge", "1")):
        env = dict(os.environ, OPENBLAS_NUM_THREADS=threads, OMP_NUM_THREADS=threads, OPENBLAS_CORETYPE=kernel)
        res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stderr[-2000:]
        out[kernel, threads] = res.stdout.split()
    assert int(out["Haswell", "1"][1]) > 5000          # 2 N > 10,000 coordinates: BLAS would thread its dot products
    assert len({digest for digest, _ in out.values()}) == 1, out
