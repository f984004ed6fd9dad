"""The checker's static excavation (rockdyn.checker.excavation) and Kirsch (checker.analytic.kirsch), no YADE.

A hexagonal lattice of touching discs (spacing d, area sqrt(3)/2 d^2 per disc), every disc bonded to its
6 neighbours, is isotropic in the plane: under uniform boundary tractions it carries the applied stress,
and around a hole it follows Kirsch (whose stresses do not depend on the elastic constants).

Boundary loads: each outer disc gets the traction on its exposed cell facets, -T (d/sqrt 3) sigma.n_out
over the directions of its missing neighbours (its share of the boundary of the discs' hexagonal cells).
Nominal shares (h = sqrt(3)/2 d per row on the sides, d per disc on top and bottom) load the zigzag side
edges and the corners with O(sigma d T) forces the homogeneous lattice does not need; their 1/r fields
shift the centre's stress by 1.0 % at 40 x 40 spacings and 0.6 % at 80 x 80 (measured), while the facet
loads give the applied stress to 1e-13 (sxx = syy) and 0.15 % (sxx = 2 syy) at 40 x 40.

Hole of radius a = 5 d, bins of r in [a + 2d, 3a] within 15 degrees of the x axis. Two effects, both
measured while writing this test (hoop error vs Kirsch, sxx = syy, innermost to outermost bin):
- the finite square: its traction boundary at L/2 instead of infinity raises the stress by about the Lame
  factor 1/(1 - (a/R)^2), R ~ 0.55 L: 5-6 % at L = 40 d (errors 10.3, 9.0, 8.2, 7.8 %: the first bin fails
  10 %), 1.3 % at L = 80 d (5.2, 4.2, 3.5, 2.9 %), 0.6 % at L = 120 d (4.3, 3.3, 2.6, 2.1 %);
- discreteness at the wall: the wall discs miss bonds, so the lattice's hole acts as a Kirsch hole of
  radius a_e ~ a + d/3 (fitted: a_e = 5.32 d at L = 120 d, the same from every bin), +2 (a_e - a)/a * a^2/r^2
  on s_tt / p, 4 % at r = 8 d; it stays as L grows.
Hence the 80 x 80 domain here.
"""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from rockdyn.checker import analytic, excavation
from rockdyn.errors import ConfigError

D, T = 0.02, 0.02                   # spacing (m), thickness (m)
KN = 1e8                            # N/m
KS = 0.5 * KN
AREA = np.sqrt(3) / 2 * D * D       # lattice area per disc (m^2)
SYY = 1e6                           # Pa


def hex_lattice(spacings: int):
    """Triangular lattice ~ spacings x spacings d: positions (n, 2), bonded pairs. An odd number of rows
    puts the top and bottom rows at the same offset (no net moment from the top/bottom loads)."""
    ncol, nrow = spacings + 1, int(round(spacings / (np.sqrt(3) / 2))) | 1
    j, i = np.divmod(np.arange(ncol * nrow), ncol)
    x = np.column_stack([(i + (j % 2) / 2) * D, j * np.sqrt(3) / 2 * D])
    return x, np.array(sorted(cKDTree(x).query_pairs(1.01 * D)))


def facet_forces(x, pairs, sxx, syy):
    """External forces (n, 2) N of the uniform traction (sxx, syy, compression positive) on the exposed
    facets of the discs' hexagonal cells (one facet, length d/sqrt 3, per missing neighbour)."""
    dirs = np.array([[np.cos(k * np.pi / 3), np.sin(k * np.pi / 3)] for k in range(6)])
    have = np.zeros((len(x), 6), bool)
    dx = x[pairs[:, 1]] - x[pairs[:, 0]]
    k = np.round(np.arctan2(dx[:, 1], dx[:, 0]) / (np.pi / 3)).astype(int) % 6
    have[pairs[:, 0], k] = True
    have[pairs[:, 1], (k + 3) % 6] = True
    outward = (~have).astype(float) @ dirs
    return -T * D / np.sqrt(3) * outward @ np.diag([sxx, syy])


def lattice_solve(spacings, sxx, syy, hole=None):
    x, pairs = hex_lattice(spacings)
    c = x.mean(axis=0)
    keep = np.ones(len(x), bool) if hole is None else np.hypot(*(x - c).T) >= hole
    res = excavation.solve(x, np.full(len(x), D / 2), pairs, np.full(len(pairs), KN), np.full(len(pairs), KS),
                           facet_forces(x, pairs, sxx, syy), keep)
    return x, c, keep, res, excavation.stress(res["moment"], None, None, T, area=AREA)


def test_rigid_motions_load_no_bond():
    rng = np.random.default_rng(3)
    x, pairs = hex_lattice(8)
    x = x + rng.normal(0, 0.02 * D, x.shape)                       # gaps and overlaps: b, alpha != 1
    r = D / 2 * (1 + rng.uniform(-0.1, 0.1, len(x)))
    kn, ks = np.full(len(pairs), KN), np.full(len(pairs), KS)
    x0, w = x.mean(axis=0) + [0.3 * D, -0.2 * D], 1e-3
    for ratchet in (True, False):
        K = excavation.stiffness(x, r, pairs, kn, ks, ratchet)
        scale = abs(K).max() * 1e-3 * D
        for u, th in ((np.tile([1e-3 * D, -2e-3 * D], (len(x), 1)), np.zeros(len(x))),
                      (w * np.column_stack([-(x[:, 1] - x0[1]), x[:, 0] - x0[0]]), np.full(len(x), w))):
            N, S = excavation.bond_forces(x, r, pairs, kn, ks, u, th, ratchet)
            assert np.abs(N).max() < 1e-12 * KN * 1e-3 * D and np.abs(S).max() < 1e-12 * KN * 1e-3 * D
            q = np.column_stack([u, th]).ravel()
            assert np.abs(K @ q).max() < 1e-12 * scale
    # with ratchet the matrix is not symmetric; without, it is (alpha = 1, measuring arms = static arms)
    K = excavation.stiffness(x, r, pairs, kn, ks, ratchet=True)
    assert abs(K - K.T).max() > 1e-6 * abs(K).max()
    K = excavation.stiffness(x, r, pairs, kn, ks, ratchet=False)
    assert abs(K - K.T).max() < 1e-12 * abs(K).max()


def test_one_bond_signs():
    # disc 2 right of disc 1; pull disc 2 to the right: the bond (in tension) pulls it back, N < 0
    x, r, pairs = np.array([[0.0, 0.0], [D, 0.0]]), np.full(2, D / 2), np.array([[0, 1]])
    N, S = excavation.bond_forces(x, r, pairs, [KN], [KS], [[0, 0], [1e-6, 0]], [0, 0])
    assert N[0] == pytest.approx(-KN * 1e-6) and S[0] == 0
    # move disc 2 up (+t): shear force on it along -t
    N, S = excavation.bond_forces(x, r, pairs, [KN], [KS], [[0, 0], [0, 1e-6]], [0, 0])
    assert N[0] == 0 and S[0] == pytest.approx(-KS * 1e-6)
    # a compressed pair: positive compression stress on both discs
    f = np.array([[KN * 1e-6, 0.0], [-KN * 1e-6, 0.0]])
    res = excavation.solve(x, r, pairs, [KN], [KS], f, [True, True])
    assert res["normal"][0] == pytest.approx(KN * 1e-6, rel=1e-9)
    assert res["moment"][:, 0] == pytest.approx([KN * 1e-6 * D / 2] * 2, rel=1e-9)
    assert np.abs(res["moment"][:, 1:]).max() < 1e-9 * res["moment"][0, 0]


def test_unbalanced_forces_are_refused():
    x, pairs = hex_lattice(6)
    f = facet_forces(x, pairs, SYY, SYY)
    f[0] += [SYY * D * T, 0]
    with pytest.raises(ConfigError, match="forces"):
        excavation.solve(x, np.full(len(x), D / 2), pairs, np.full(len(pairs), KN), np.full(len(pairs), KS),
                         f, np.ones(len(x), bool))


@pytest.mark.parametrize("ratio", [1, 2])
def test_lattice_carries_the_applied_stress(ratio):
    sxx = ratio * SYY
    x, c, _, res, s = lattice_solve(40, sxx, SYY)
    assert res["reaction"] < 1e-9
    central = np.all(np.abs(x - c) < 10 * D, axis=1)
    mean = s[central].mean(axis=0)
    assert mean[0] == pytest.approx(sxx, rel=0.01)
    assert mean[1] == pytest.approx(SYY, rel=0.01)
    assert abs(mean[2]) < 1e-6 * SYY


@pytest.mark.parametrize("ratio", [1, 2])
def test_hoop_stress_along_the_springline_is_kirsch(ratio):
    sxx, a = ratio * SYY, 5 * D
    x, c, keep, res, s = lattice_solve(80, sxx, SYY, hole=a)
    assert res["reaction"] < 1e-9
    assert np.all(res["normal"][~res["bonded"]] == 0) and np.all(res["moment"][~keep] == 0)
    polar = excavation.polar(x, c, s)
    r = np.hypot(*(x - c).T)
    theta = np.arctan2(x[:, 1] - c[1], x[:, 0] - c[0])
    sector = keep & (np.abs(np.sin(theta)) < np.sin(np.radians(15)))
    edges = np.arange(a + 2 * D, 3 * a + 0.5 * D, 2 * D)
    for lo, hi in zip(edges[:-1], edges[1:]):
        b = sector & (r >= lo) & (r < hi)
        assert b.sum() >= 15
        expected = analytic.kirsch(sxx, SYY, a, r[b], theta[b])[1].mean()
        assert polar[b, 1].mean() == pytest.approx(expected, rel=0.10), (lo / D, hi / D)


def test_kirsch():
    a = 2.0
    for sxx, syy in ((3e6, 1e6), (1e6, 3e6), (2e6, 2e6)):
        rr, tt, rt = analytic.kirsch(sxx, syy, a, a, np.linspace(0, 2 * np.pi, 13))
        assert np.abs(rr).max() < 1e-9 * sxx and np.abs(rt).max() < 1e-9 * sxx
        assert analytic.kirsch(sxx, syy, a, a, 0.0)[1] == pytest.approx(3 * syy - sxx)         # springline
        assert analytic.kirsch(sxx, syy, a, a, np.pi / 2)[1] == pytest.approx(3 * sxx - syy)   # crown
        th = np.linspace(0, np.pi, 7)
        far = np.column_stack(analytic.kirsch(sxx, syy, a, 1e4 * a, th))
        pts = np.column_stack([np.cos(th), np.sin(th)])
        rotated = excavation.polar(pts, [0, 0], np.tile([sxx, syy, 0.0], (len(th), 1)))
        assert far == pytest.approx(rotated, rel=1e-6, abs=1e-6 * sxx)
