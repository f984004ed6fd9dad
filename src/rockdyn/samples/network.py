"""Static linear elasticity of a bonded-particle network, solved directly (scipy.sparse), no YADE.

The same discs and bond springs YADE integrates in time, written as one stiffness matrix: each disc
has in-plane displacements ux, uy (m) and a rotation theta (rad); a bond of normal n (disc 1 to 2),
tangent t = z x n, centre distance d, radii r1 + r2 = L carries

    normal force  kn dn,   dn = (u2 - u1) . n                                     (opening > 0)
    shear force   ks dt,   dt = alpha (u2 - u1) . t - (a1 theta1 + a2 theta2)

applied at the contact point (torque arms b = r - pen/2, pen = L - d). YADE's default
Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=True) measures shear with alpha = L/d and arms a = r;
with it off, alpha = 1 and a = b. Either way a rigid rotation leaves the bond unloaded.

`stiffness_matrix` takes the dimension from the positions (n, 2) or (n, 3): 2D is `stiffness` below, 3D the
same mechanics written with vectors (6 dofs per sphere; checked against the 2D form, rigid motions and the
simple cubic lattice in tests/test_dimension.py).

Used to read the static moduli of the very network a dynamic run uses (Table 6): a wave speed
differs from sqrt(M/rho) of its own network only by dynamics, not by sample or boundary effects.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import connected_components


def stiffness(x, y, r, bonds, kn, ks, period_y: float | None = None, ratchet: bool = True) -> sp.csr_matrix:
    """Stiffness matrix K (3N x 3N; dofs ux, uy, theta of each disc): forces on the discs = -K u."""
    i, j = bonds[:, 0], bonds[:, 1]
    dx, dy = x[j] - x[i], y[j] - y[i]
    if period_y:
        dy = dy - period_y * np.round(dy / period_y)
    d = np.hypot(dx, dy)
    n = np.column_stack([dx / d, dy / d])
    t = np.column_stack([-n[:, 1], n[:, 0]])
    L = r[i] + r[j]
    pen = L - d
    b1, b2 = r[i] - pen / 2, r[j] - pen / 2
    alpha, a1, a2 = (L / d, r[i], r[j]) if ratchet else (np.ones_like(d), b1, b2)
    nb = len(i)
    dof = lambda p, c: 3 * p + c  # noqa: E731
    cols = np.column_stack([dof(i, 0), dof(i, 1), dof(i, 2), dof(j, 0), dof(j, 1), dof(j, 2)])
    # relative displacements as rows over the six dofs of the bond
    dn = np.column_stack([-n[:, 0], -n[:, 1], np.zeros(nb), n[:, 0], n[:, 1], np.zeros(nb)])
    dt = np.column_stack([-alpha * t[:, 0], -alpha * t[:, 1], -a1, alpha * t[:, 0], alpha * t[:, 1], -a2])
    # generalised forces the bond puts on the six dofs, per unit dn and dt (statics: arms b)
    fn = np.column_stack([n[:, 0], n[:, 1], np.zeros(nb), -n[:, 0], -n[:, 1], np.zeros(nb)])
    ft = np.column_stack([t[:, 0], t[:, 1], b1, -t[:, 0], -t[:, 1], b2])
    # force on the dofs = kn dn fn + ks dt ft = -K u   ->   K = -(kn fn dn^T + ks ft dt^T)
    block = -(kn[:, None, None] * fn[:, :, None] * dn[:, None, :] + ks[:, None, None] * ft[:, :, None] * dt[:, None, :])
    rows = np.repeat(cols, 6, axis=1)
    cc = np.tile(cols, (1, 6))
    size = 3 * len(x)
    return sp.csr_matrix((block.reshape(nb, 36).ravel(), (rows.ravel(), cc.ravel())), shape=(size, size))


def rotation_dofs(dim: int) -> int:
    """Rotational degrees of freedom per particle: 1 for a disc in the plane, 3 for a sphere."""
    return 1 if dim == 2 else 3


def stiffness_matrix(positions, r, bonds, kn, ks, period: float | None = None, ratchet: bool = True) -> sp.csr_matrix:
    """The network's stiffness matrix, the dimension taken from positions (n, dim): per particle dim
    translations then its rotations (2D: ux, uy, theta; 3D: ux, uy, uz, theta_x, theta_y, theta_z).
    2D is `stiffness` (the solve the Table 6 runs use); 3D the same bond mechanics written with vectors."""
    positions = np.asarray(positions, float)
    if positions.shape[1] == 2:
        return stiffness(positions[:, 0], positions[:, 1], r, bonds, kn, ks, period, ratchet)
    return _vector_stiffness(positions, r, bonds, kn, ks, ratchet)


def _vector_stiffness(positions, r, bonds, kn, ks, ratchet: bool = True) -> sp.csr_matrix:
    """The bond mechanics of `stiffness` for any dimension (no periodic cell). Per bond, the relative
    displacement of the contact, a dim-vector, is B_k u over the bond's two particles: the normal part
    n n^T (u2 - u1), the tangential part alpha P (u2 - u1) (P = I - n n^T) and the rotations' a n x theta
    (2D: theta e_z, n x e_z = -t); the bond resists it with D = kn n n^T + ks P and puts the forces on the
    dofs through B_s, the same with alpha = 1 and the static arms b: K = sum B_s^T D B_k."""
    x = np.asarray(positions, float)
    i, j = bonds[:, 0], bonds[:, 1]
    nb, dim = len(i), x.shape[1]
    rot = rotation_dofs(dim)
    d_vec = x[j] - x[i]
    d = np.linalg.norm(d_vec, axis=1)
    n = d_vec / d[:, None]
    L = r[i] + r[j]
    pen = L - d
    b1, b2 = r[i] - pen / 2, r[j] - pen / 2
    alpha, a1, a2 = (L / d, r[i], r[j]) if ratchet else (np.ones_like(d), b1, b2)
    eye = np.broadcast_to(np.eye(dim), (nb, dim, dim))
    nn = n[:, :, None] * n[:, None, :]
    proj = eye - nn
    if dim == 2:
        cross = np.stack([n[:, 1], -n[:, 0]], axis=1)[:, :, None]          # n x (theta e_z) per unit theta
    else:
        cross = np.zeros((nb, 3, 3))                                       # [n]x: n x theta
        cross[:, 0, 1], cross[:, 0, 2] = -n[:, 2], n[:, 1]
        cross[:, 1, 0], cross[:, 1, 2] = n[:, 2], -n[:, 0]
        cross[:, 2, 0], cross[:, 2, 1] = -n[:, 1], n[:, 0]

    def b_matrix(al, arm1, arm2):
        trans = nn + al[:, None, None] * proj
        return np.concatenate([-trans, arm1[:, None, None] * cross, trans, arm2[:, None, None] * cross], axis=2)

    bk, bs = b_matrix(alpha, a1, a2), b_matrix(np.ones_like(d), b1, b2)
    stiff = kn[:, None, None] * nn + ks[:, None, None] * proj
    block = np.einsum("bki,bkl,blj->bij", bs, stiff, bk)
    per = dim + rot
    local = np.arange(per)
    cols = np.concatenate([per * i[:, None] + local, per * j[:, None] + local], axis=1)
    rows = np.repeat(cols, 2 * per, axis=1)
    cc = np.tile(cols, (1, 2 * per))
    size = per * len(x)
    return sp.csr_matrix((block.reshape(nb, -1).ravel(), (rows.ravel(), cc.ravel())), shape=(size, size))


# significant digits a modulus from a direct solve is handed to a run with (`for_runs`): SuperLU's dense kernels are
# the BLAS library's, chosen for the processor, and move the solve's last digits (1e-13 relative between OpenBLAS's
# Haswell and Sandybridge kernels, measured on the drift); a run takes its wave speeds and in-situ strain from these
# moduli and a fracturing run forks on their last digits, so they are rounded far below the seed scatter (percents)
# and far above round-off. The solves themselves (bar_moduli, block_moduli) stay exact to round-off.
MODULUS_DIGITS = 8


def for_runs(moduli: dict) -> dict:
    """The moduli (Pa) of bar_moduli or block_moduli rounded to MODULUS_DIGITS significant digits, the same on
    any processor and BLAS library."""
    return {k: float(f"{v:.{MODULUS_DIGITS}g}") for k, v in moduli.items()}


def solve(K: sp.csr_matrix, prescribed: dict[int, float]) -> tuple[np.ndarray, np.ndarray]:
    """Displacements u with the dofs in `prescribed` held at their values and every other dof free
    of external force; returns u and the reactions R = K u (N, N m) the supports must apply. A part of the network
    that no prescribed dof reaches (an unbonded disc's rotation, a loose cluster) carries no force, so its
    displacement is undetermined: it is held at zero rather than left to make the system singular."""
    size = K.shape[0]
    fixed = np.array(sorted(prescribed), dtype=int)
    parts = connected_components(K != 0, directed=False)[1]
    floating = ~np.isin(parts, parts[fixed])
    free = np.setdiff1d(np.arange(size)[~floating], fixed)
    u = np.zeros(size)
    u[fixed] = [prescribed[k] for k in fixed]
    Kff = K[free][:, free].tocsc()
    rhs = -(K[free][:, fixed] @ u[fixed])
    u[free] = spla.spsolve(Kff, rhs)
    return u, K @ u


def bar_moduli(x, y, r, bonds, kn, ks, period_y: float, thickness: float, left: np.ndarray, right: np.ndarray, ratchet: bool = True,
               strain: float = 1e-6) -> dict:
    """Constrained modulus M and shear modulus G (Pa) of a bar periodic in y: the particles of the end
    bands follow u_x = strain x (M) or u_y = strain x (G), their other displacement held at zero (uniaxial
    strain, simple shear); the rest of the bar settles; the modulus is the right band's reaction over
    period_y * thickness * strain."""
    K = stiffness(x, y, r, bonds, kn, ks, period_y, ratchet)
    ends = np.concatenate([left, right])
    out = {}
    for name, comp, other in (("constrained", 0, 1), ("shear", 1, 0)):
        held = {3 * p + comp: strain * x[p] for p in ends}
        held.update({3 * p + other: 0.0 for p in ends})
        u, R = solve(K, held)
        force = np.sum(R[3 * right + comp])        # what the support applies to hold the right band there
        out[name] = force / (period_y * thickness * strain)
    return out


def tension_test(x, y, r, bonds, kn, ks, width: float, thickness: float, bottom, top, left, right,
                 ratchet: bool = True, strain: float = 1e-6) -> dict:
    """The direct-tension test of static2d, statically: grips (bottom, top) held in x and rotation,
    the top one moved up by strain * grip distance. Slope E' (Pa) and Poisson's ratio nu' from the
    grip force and the mean x of the edge particles, both as the YADE run reads them."""
    K = stiffness(x, y, r, bonds, kn, ks, None, ratchet)
    gauge = np.mean(y[top]) - np.mean(y[bottom])
    held = {}
    for p in bottom:
        held.update({3 * p: 0.0, 3 * p + 1: 0.0, 3 * p + 2: 0.0})
    for p in top:
        held.update({3 * p: 0.0, 3 * p + 1: strain * gauge, 3 * p + 2: 0.0})
    u, R = solve(K, held)
    force = 0.5 * (np.sum(R[3 * top + 1]) - np.sum(R[3 * bottom + 1]))
    lateral = (np.mean(u[3 * right]) - np.mean(u[3 * left])) / (np.mean(x[right]) - np.mean(x[left]))
    return {"modulus_2d": force / (width * thickness * strain), "poisson_2d": -lateral / strain}


def model_tension_test(model, **kw) -> dict:
    """tension_test on a static case's model (rockdyn.model.Model): its discs, bonds, grips and edges."""
    P, B, G = model.particles, model.bonds, model.groups
    return tension_test(P.positions[:, 0], P.positions[:, 1], P.radius, B.pairs, B.law["kn"], B.law["ks"], model.size[0],
                        model.thickness, G["bottom_grip"], G["top_grip"], G["left_edge"], G["right_edge"], **kw)


def block_moduli(x, y, r, bonds, kn, ks, boundary: np.ndarray, volume: float, ratchet: bool = True,
                 strain: float = 1e-6, ground: float = 0.0) -> dict:
    """Constrained modulus M (uniaxial strain along y) and shear modulus G (simple shear) (Pa) of a block whose
    `boundary` particles follow the affine field (u = strain (0, y), then u = strain (y, 0)); the rest settle.
    The mean stress is the boundary reactions' virtual work over the bulk `volume` (m^3):
    sigma_ij V = sum R_i x_j (exact for any network in equilibrium). `ground` > 0 ties every dof to its place
    by that share of the mean diagonal stiffness: a fractured network's mechanisms (a disc or chain hanging by
    one bond) then carry no load instead of making the system singular."""
    K = stiffness(x, y, r, bonds, kn, ks, None, ratchet)
    if ground > 0:
        K = (K + ground * abs(K.diagonal()).mean() * sp.identity(K.shape[0], format="csr")).tocsr()
    out = {}
    for name, comp, (i, j) in (("constrained", 1, (1, 1)), ("shear", 0, (0, 1))):
        held = {3 * p + comp: strain * y[p] for p in boundary}
        held.update({3 * p + 1 - comp: 0.0 for p in boundary})
        _, R = solve(K, held)
        xy = (x, y)
        out[name] = float(np.sum(R[3 * boundary + i] * xy[j][boundary])) / (volume * strain)
    return out
