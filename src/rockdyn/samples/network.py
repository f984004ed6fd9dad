"""Static linear elasticity of a bonded-particle network, solved directly (scipy.sparse), no YADE.

The same discs and bond springs YADE integrates in time, written as one stiffness matrix: each disc
has in-plane displacements ux, uy (m) and a rotation theta (rad); a bond of normal n (disc 1 to 2),
tangent t = z x n, centre distance d, radii r1 + r2 = L carries

    normal force  kn dn,   dn = (u2 - u1) . n                                     (opening > 0)
    shear force   ks dt,   dt = alpha (u2 - u1) . t - (a1 theta1 + a2 theta2)

applied at the contact point (torque arms b = r - pen/2, pen = L - d). YADE's default
Ig2_Sphere_Sphere_ScGeom(avoidGranularRatcheting=True) measures shear with alpha = L/d and arms a = r;
with it off, alpha = 1 and a = b. Either way a rigid rotation leaves the bond unloaded.

Used to read the static moduli of the very network a dynamic run uses (Table 6): a wave speed
differs from sqrt(M/rho) of its own network only by dynamics, not by sample or boundary effects.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla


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


def solve(K: sp.csr_matrix, prescribed: dict[int, float]) -> tuple[np.ndarray, np.ndarray]:
    """Displacements u with the dofs in `prescribed` held at their values and every other dof free
    of external force; returns u and the reactions R = K u (N, N m) the supports must apply."""
    size = K.shape[0]
    fixed = np.array(sorted(prescribed), dtype=int)
    free = np.setdiff1d(np.arange(size), fixed)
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
