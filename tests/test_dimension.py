"""Dimension from shape: the functions that turn a sample into a model (bond areas, masses, inertia, the
time step, frames) read the dimension from the sample's arrays. A tiny 3D bonded sample goes through the
same functions as the 2D ones and meets hand values (no 3D case exists yet: the engines are 2D)."""
import math

import meshio
import numpy as np
import pytest

from rockdyn.cases._bonded import critical_dt, inertia_factor, particle_mass
from rockdyn.frames import write_frame
from rockdyn.materials import bond_table, table_micro
from rockdyn.samples import Sample

R = 0.01          # m
RHO = 2700.0      # kg/m3


def _cube_of_spheres():
    """8 touching spheres of radius R on a cube of side 2R, bonded along its 12 edges (simple cubic packing:
    solid fraction pi/6)."""
    corners = np.array([(i, j, k) for i in (0, 1) for j in (0, 1) for k in (0, 1)], float) * 2 * R
    bonds = np.array([(a, b) for a in range(8) for b in range(a + 1, 8)
                      if np.isclose(np.linalg.norm(corners[a] - corners[b]), 2 * R)])
    n = len(corners)
    return Sample(4 * R, 4 * R, corners[:, 0], corners[:, 1], np.full(n, R), np.zeros(n, int), np.zeros((1, 2)),
                  bonds, np.zeros(len(bonds), bool), np.zeros((len(bonds), 2)), np.zeros((len(bonds), 2), int),
                  stats={"porosity": 1 - math.pi / 6}, z=corners[:, 2])


def _square_of_discs(thickness):
    """The same in 2D: 4 touching discs on a square of side 2R (solid fraction pi/4)."""
    xy = np.array([(0, 0), (1, 0), (0, 1), (1, 1)], float) * 2 * R
    bonds = np.array([(0, 1), (0, 2), (1, 3), (2, 3)])
    return Sample(4 * R, 4 * R, xy[:, 0], xy[:, 1], np.full(4, R), np.zeros(4, int), np.zeros((1, 2)), bonds,
                  np.zeros(4, bool), np.zeros((4, 2)), np.zeros((4, 2), int), stats={"porosity": 1 - math.pi / 4})


def test_dimension_follows_the_arrays():
    assert _cube_of_spheres().dim == 3 and _cube_of_spheres().positions.shape == (8, 3)
    assert _square_of_discs(1.0).dim == 2 and _square_of_discs(1.0).positions.shape == (4, 2)


def test_masses_fill_the_bulk_volume():
    # simple cubic: each sphere's mass is rho times its cube (2R)^3; square discs: rho (2R)^2 T
    assert particle_mass(_cube_of_spheres(), RHO, None) == pytest.approx(np.full(8, RHO * (2 * R) ** 3), rel=1e-12)
    assert particle_mass(_square_of_discs(0.5), RHO, 0.5) == pytest.approx(np.full(4, RHO * (2 * R) ** 2 * 0.5), rel=1e-12)
    assert inertia_factor(3) == 0.4 and inertia_factor(2) == 0.5


def test_bond_areas_and_stiffness_by_hand():
    micro = table_micro()
    b3 = bond_table(_cube_of_spheres(), micro, None)
    assert b3["area"] == pytest.approx(np.full(12, math.pi * R * R), rel=1e-12)                 # contact disc pi r^2
    assert b3["kn"] == pytest.approx(np.full(12, micro["bond_modulus"] * math.pi * R * R / (2 * R)), rel=1e-12)
    b2 = bond_table(_square_of_discs(0.5), micro, 0.5)
    assert b2["area"] == pytest.approx(np.full(4, 2 * R * 0.5), rel=1e-12)                      # contact width x T


def test_time_step_uses_the_sphere_inertia():
    # a corner sphere has 3 bonds: rotations bound the step at 2 / sqrt(2 x 3 ks / (0.4 m)) when ks is large
    s = _cube_of_spheres()
    m = particle_mass(s, RHO, None)
    bonds = {"kn": np.full(12, 1.0), "ks": np.full(12, 1.0)}
    assert critical_dt(s, bonds, m) == pytest.approx(2 / math.sqrt(2 * 3 / (0.4 * m[0])), rel=1e-12)


def test_a_3d_frame_reads_back(tmp_path):
    s = _cube_of_spheres()
    path = write_frame(tmp_path / "cube.vtu", s.positions, s.r, np.ones((8, 3)), s.cell, s.bonds,
                       np.zeros(12, int), np.zeros(12, int))
    mesh = meshio.read(path)
    assert np.allclose(mesh.points, s.positions) and np.allclose(mesh.point_data["velocity"], 1.0)


def test_network_stiffness_in_vectors_is_the_2d_solve():
    # the vector form of the bond mechanics (any dimension) against the 2D solve the Table 6 runs use
    from rockdyn.samples import network

    rng = np.random.default_rng(3)
    xy = rng.uniform(0, 0.2, (40, 2))
    r = rng.uniform(0.01, 0.02, 40)
    i, j = np.triu_indices(40, 1)
    near = np.linalg.norm(xy[i] - xy[j], axis=1) < 1.2 * (r[i] + r[j])
    bonds = np.column_stack([i[near], j[near]])
    kn, ks = rng.uniform(1e8, 2e8, len(bonds)), rng.uniform(1e7, 5e7, len(bonds))
    for ratchet in (True, False):
        plane = network.stiffness(xy[:, 0], xy[:, 1], r, bonds, kn, ks, ratchet=ratchet).toarray()
        vector = network._vector_stiffness(xy, r, bonds, kn, ks, ratchet=ratchet).toarray()
        assert np.allclose(vector, plane, rtol=1e-12, atol=1e-12 * np.abs(plane).max())


def test_3d_network_rigid_motions_and_cubic_modulus():
    # rigid translations and rotations load no bond; uniaxial strain of the simple cubic cube gives
    # sigma_xx = kn eps / (2R) exactly (4 bonds of stiffness kn across a (4R)^2 face, each stretched 2R eps)
    from rockdyn.samples import network

    s = _cube_of_spheres()
    kn, ks = np.full(12, 2e8), np.full(12, 5e7)
    K = network.stiffness_matrix(s.positions, s.r, s.bonds, kn, ks).toarray()
    p = s.positions - s.positions.mean(axis=0)
    for axis in range(3):
        shift = np.zeros((8, 6))
        shift[:, axis] = 1.0
        assert np.allclose(K @ shift.ravel(), 0.0, atol=1e-6)
        spin = np.zeros((8, 6))
        w = np.eye(3)[axis]
        spin[:, :3], spin[:, 3:] = np.cross(w, p), w
        assert np.allclose(K @ spin.ravel(), 0.0, atol=1e-6 * kn[0] * R)
    eps = 1e-6
    x = s.positions[:, 0]
    held = {6 * k + c: (eps * x[k] if c == 0 else 0.0) for k in range(8) for c in range(6)}   # the affine field ux = eps x
    u, reaction = network.solve(network.stiffness_matrix(s.positions, s.r, s.bonds, kn, ks), held)
    right = np.nonzero(np.isclose(x, x.max()))[0]
    sigma = reaction[6 * right].sum() / (4 * R) ** 2
    assert sigma == pytest.approx(kn[0] * eps / (2 * R), rel=1e-9)
