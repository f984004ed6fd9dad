"""The checker's static excavation: a bonded disc network with an opening, linear elastic, one direct solve.

Its own assembly of YADE's bond mechanics (2D discs; SI: m, N, N/m, rad). Per disc the dofs are ux, uy
(m) and theta (rad, anticlockwise). A bond joins discs 1 and 2 (the two columns of `pairs`): centres x1,
x2, radii r1, r2, d = |x2 - x1|, unit normal n = (x2 - x1)/d, tangent t = (-n_y, n_x), L = r1 + r2,
overlap pen = L - d (negative for a gap). It measures

    dn = (u2 - u1).n                                    (opening positive)
    ds = alpha (u2 - u1).t - (a1 theta1 + a2 theta2)

with alpha = L/d, a = r (YADE's avoidGranularRatcheting=True, `ratchet`) or alpha = 1, a = b (False), and
puts on disc 2 the force F = N n + S t with N = -kn dn (the bond's normal force, compression positive) and
S = -ks ds (its shear force along t); on disc 1 -F. The forces act at the contact point
xc = x1 + b1 n = x2 - b2 n (arms b1 = r1 - pen/2, b2 = r2 - pen/2), so the torques (xc - x_i) x F_i are
-b1 S on disc 1 and -b2 S on disc 2. A rigid translation, and a rigid rotation (u = w z x (x - x0),
theta = w), give dn = ds = 0 with either form (alpha d = a1 + a2).

Statics: external forces on the disc centres balance the bond forces, K u = f (K is not symmetric with
`ratchet`: alpha and the measuring arms differ from the static arms). Every bond touching a removed disc
(`keep` False) is dropped and the removed discs leave the system.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import ConfigError

GROUND = 1e-9          # ground springs, relative to the mean kn (rotations: times r^2)
REFINE = 3             # passes that take the ground springs' reactions back out of the deformation
REACTION_TOL = 1e-6    # largest unbalanced force f - K u allowed, relative to the largest applied force


def _geometry(positions, radius, pairs, ratchet):
    """Per bond: n, t (m, 2), static arms b1, b2 (m), shear measure alpha and measuring arms a1, a2."""
    i, j = pairs[:, 0], pairs[:, 1]
    dx = positions[j] - positions[i]
    d = np.hypot(dx[:, 0], dx[:, 1])
    n = dx / d[:, None]
    t = np.column_stack([-n[:, 1], n[:, 0]])
    L = radius[i] + radius[j]
    pen = L - d
    b1, b2 = radius[i] - pen / 2, radius[j] - pen / 2
    if ratchet:
        return n, t, b1, b2, L / d, radius[i], radius[j]
    return n, t, b1, b2, np.ones_like(d), b1, b2


def _operators(positions, radius, pairs, ratchet):
    """Sparse maps between the 3n dofs and the m bonds: Bn q = dn, Bs q = ds (kinematics, q = ux, uy, theta
    per disc), and Gn, Gs with Gn N + Gs S the generalised forces of the bonds on the dofs (statics)."""
    n, t, b1, b2, alpha, a1, a2 = _geometry(positions, radius, pairs, ratchet)
    m, size = len(pairs), 3 * len(positions)
    i, j = pairs[:, 0], pairs[:, 1]
    bond = np.repeat(np.arange(m), 6)
    dof = np.column_stack([3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2]).ravel()
    zero = np.zeros(m)

    def rows(values):
        return sp.csr_matrix((np.column_stack(values).ravel(), (bond, dof)), shape=(m, size))

    Bn = rows([-n[:, 0], -n[:, 1], zero, n[:, 0], n[:, 1], zero])
    Bs = rows([-alpha * t[:, 0], -alpha * t[:, 1], -a1, alpha * t[:, 0], alpha * t[:, 1], -a2])
    # force F = N n + S t on disc 2, -F on disc 1, torques -b1 S and -b2 S
    Gn = rows([-n[:, 0], -n[:, 1], zero, n[:, 0], n[:, 1], zero]).T
    Gs = rows([-t[:, 0], -t[:, 1], -b1, t[:, 0], t[:, 1], -b2]).T
    return Bn, Bs, Gn.tocsr(), Gs.tocsr()


def stiffness(positions, radius, pairs, kn, ks, ratchet: bool = True) -> sp.csr_matrix:
    """K (3n x 3n, dofs ux, uy, theta of each disc; N/m, N, N m): the bonds' forces on the discs are -K u."""
    Bn, Bs, Gn, Gs = _operators(np.asarray(positions, float), np.asarray(radius, float), np.asarray(pairs), ratchet)
    # bond forces N = -kn Bn u, S = -ks Bs u; on the dofs Gn N + Gs S = -K u
    return (Gn @ sp.diags(np.asarray(kn, float)) @ Bn + Gs @ sp.diags(np.asarray(ks, float)) @ Bs).tocsr()


def bond_forces(positions, radius, pairs, kn, ks, u, theta, ratchet: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(N, S) per bond (N): normal force, compression positive, and shear force along t, of the force
    N n + S t the bond puts on the second disc of its pair, for displacements u (n, 2) m and rotations theta (n,) rad."""
    Bn, Bs, _, _ = _operators(np.asarray(positions, float), np.asarray(radius, float), np.asarray(pairs), ratchet)
    q = np.column_stack([np.asarray(u, float), np.asarray(theta, float)]).ravel()
    return -np.asarray(kn, float) * (Bn @ q), -np.asarray(ks, float) * (Bs @ q)


def solve(positions, radius, pairs, kn, ks, forces, keep, ratchet: bool = True) -> dict:
    """Static equilibrium of the kept discs under external forces (n, 2) N on their centres.

    positions (n, 2) m, radius (n,) m, pairs (m, 2) int, kn and ks (m,) N/m, keep (n,) bool.
    The forces are a pure traction load (they must balance). The rigid-body modes (and any mechanism,
    e.g. a disc held by a single bond) are taken out by ground springs g on every kept dof, GROUND times the
    mean kn (times r^2 on theta): (K + g) q = f. Their reactions g q would act as a small body force on the
    deformation, so the solve is repeated REFINE times with the previous reactions added to the load,
    (K + g) q' = f + g q (same LU factors), which converges to K q = f with q's rigid-body part left where
    the first pass put it (that part changes no bond force). `reaction` is then the largest force the
    bonds do not carry, max |f - K q| (moments / r) over max |f|; above REACTION_TOL the solve refuses
    (ConfigError: the forces do not balance or they load a mechanism).

    Returns u (n, 2) m, theta (n,) rad, normal and shear (m,) N (see bond_forces; 0 for dropped bonds),
    bonded (m,) bool (the bonds kept), moment (n, 3) N m, columns xx, yy, xy of
    S_p = -sum over the disc's bonds of sym(f_p (x) (xc - x_p)) (f_p the bond's force on disc p; stress
    times volume, compression positive: `stress`), and reaction. Removed discs get zeros.
    """
    positions, radius = np.asarray(positions, float), np.asarray(radius, float)
    pairs, keep = np.asarray(pairs, int).reshape(-1, 2), np.asarray(keep, bool)
    kn, ks, forces = np.asarray(kn, float), np.asarray(ks, float), np.asarray(forces, float)
    n_all = len(positions)
    if np.any(forces[~keep] != 0):
        raise ConfigError("forces", f"{int(np.any(forces[~keep] != 0, axis=1).sum())} removed discs carry external forces")
    bonded = keep[pairs[:, 0]] & keep[pairs[:, 1]]
    kept = np.flatnonzero(keep)
    index = np.full(n_all, -1)
    index[kept] = np.arange(len(kept))
    x, r, bp = positions[kept], radius[kept], index[pairs[bonded]]
    kn_b, ks_b = kn[bonded], ks[bonded]

    K = stiffness(x, r, bp, kn_b, ks_b, ratchet)
    k0 = GROUND * (kn_b.mean() if len(kn_b) else 1.0)
    ground = k0 * np.column_stack([np.ones_like(r), np.ones_like(r), r * r]).ravel()
    f = np.column_stack([forces[kept], np.zeros(len(kept))]).ravel()
    lu = spla.splu((K + sp.diags(ground)).tocsc())
    q = lu.solve(f)
    for _ in range(REFINE):
        q = lu.solve(f + ground * q)
    if not np.all(np.isfinite(q)):
        raise ConfigError("pairs", "the network's stiffness matrix is singular even with ground springs")
    react = (f - K @ q).reshape(-1, 3)
    react[:, 2] /= r
    scale = np.abs(forces[kept]).max() if len(kept) else 0.0
    reaction = float(np.abs(react).max() / scale) if scale > 0 else 0.0
    if reaction > REACTION_TOL:
        raise ConfigError("forces", f"the ground springs react {reaction:.3g} of the largest applied force "
                          f"(> {REACTION_TOL:g}): the forces do not balance or they load a mechanism")

    q = q.reshape(-1, 3)
    u, theta = np.zeros((n_all, 2)), np.zeros(n_all)
    u[kept], theta[kept] = q[:, :2], q[:, 2]
    N, S = bond_forces(x, r, bp, kn_b, ks_b, q[:, :2], q[:, 2], ratchet)
    normal, shear = np.zeros(len(pairs)), np.zeros(len(pairs))
    normal[bonded], shear[bonded] = N, S

    # each disc of a bond: S_p = b_p sym(F (x) n), F = N n + S t the force on disc 2 (derivation in the module doc)
    nv, tv, b1, b2 = _geometry(x, r, bp, ratchet)[:4]
    sym = np.column_stack([N * nv[:, 0] ** 2 + S * tv[:, 0] * nv[:, 0],
                           N * nv[:, 1] ** 2 + S * tv[:, 1] * nv[:, 1],
                           N * nv[:, 0] * nv[:, 1] + S * (tv[:, 0] * nv[:, 1] + tv[:, 1] * nv[:, 0]) / 2])
    mom = np.zeros((len(kept), 3))
    np.add.at(mom, bp[:, 0], b1[:, None] * sym)
    np.add.at(mom, bp[:, 1], b2[:, None] * sym)
    moment = np.zeros((n_all, 3))
    moment[kept] = mom
    return {"u": u, "theta": theta, "normal": normal, "shear": shear, "bonded": bonded, "moment": moment,
            "reaction": reaction}


def stress(moment, radius, porosity: float, thickness: float, area=None) -> np.ndarray:
    """Love-Weber stress per disc (n, 3) Pa, xx, yy, xy, compression positive: S_p / V_p with the disc's
    share of the bulk volume V_p = pi r^2 T / (1 - porosity), or V_p = area T (area per disc, m^2, scalar or
    (n,)) when `area` is given (then radius and porosity are unused)."""
    if area is None:
        volume = np.pi * np.asarray(radius, float) ** 2 * thickness / (1 - porosity)
    else:
        volume = np.broadcast_to(np.asarray(area, float) * thickness, (len(moment),))
    return np.asarray(moment, float) / volume[:, None]


def polar(positions, center, stress) -> np.ndarray:
    """Stresses (n, 3) xx, yy, xy rotated to radial, hoop and shear (rr, tt, rt) about `center` (m):
    the angle phi of each disc from the x axis, e_r = (cos phi, sin phi), e_t = (-sin phi, cos phi)."""
    dx = np.asarray(positions, float) - np.asarray(center, float)
    phi = np.arctan2(dx[:, 1], dx[:, 0])
    c, s = np.cos(phi), np.sin(phi)
    sxx, syy, sxy = np.asarray(stress, float).T
    return np.column_stack([sxx * c * c + syy * s * s + 2 * sxy * c * s,
                            sxx * s * s + syy * c * c - 2 * sxy * c * s,
                            (syy - sxx) * c * s + sxy * (c * c - s * s)])


def drift_equilibrium(model: dict) -> dict:
    """The static equilibrium after excavation of a drift run's model (params.json's "model", plain lists): its
    discs and bond springs, the boundary's in-situ forces (FreeFieldBoundary "static", summed per disc), the
    opening's discs (group "opening") removed. `solve`'s result plus `keep` (n,) bool."""
    pos = np.asarray(model["particles"]["positions"], float)
    (boundary,) = [b for b in model["boundaries"] if b["type"] == "FreeFieldBoundary"]
    forces = np.zeros_like(pos)
    np.add.at(forces, np.asarray(boundary["ids"], int), np.asarray(boundary["static"], float))
    keep = np.ones(len(pos), bool)
    keep[np.asarray(model["groups"]["opening"], int)] = False
    law = model["bonds"]["law"]
    out = solve(pos, np.asarray(model["particles"]["radius"], float), np.asarray(model["bonds"]["pairs"], int),
                np.asarray(law["kn"], float), np.asarray(law["ks"], float), forces, keep)
    out["keep"] = keep
    return out
