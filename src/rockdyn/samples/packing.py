"""Dense random monolayer packings of discs (2D plane strain), reproducible by seed.

Method: FIRE minimisation (Bitzek et al. 2006, Phys. Rev. Lett. 97, 170201; the semi-implicit
FIRE 2.0 of Guenole et al. 2020, Comput. Mater. Sci. 175, 109584) of the harmonic overlap energy
U = 1/2 sum over pairs of overlap^2 (plus the same for a disc crossing a wall), on a Verlet
neighbour list (cKDTree, skin 0.5 r) so that each iteration is O(N) and vectorised.

Discs are placed at random with their final radii scaled up to a porosity `squeeze` below the
target: above jamming, so the minimum is a compressed packing with contacts everywhere and the
clusters and voids of the random start even out under pressure. `squeeze_iterations` FIRE steps
bring it near that minimum; the discs are then set to their final size and minimised until the
largest overlap (pair or wall) is below `tolerance` of the mean radius. Without the squeeze, the first
overlap-free state keeps the random start's voids: in a 4 x 0.5 m bar the coordination of 0.5 m
strips scatters about twice as much (tests/test_samples.py), and a P pulse crossing an uneven bar
leaves a coda.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

# FIRE 2.0 parameters (Guenole et al. 2020, Table 1), time in units of sqrt(m / k) with unit mass
# and unit overlap stiffness, lengths in mean radii
_DT0, _DTMAX, _DTMIN = 0.1, 0.5, 0.002
_N_DELAY, _F_INC, _F_DEC, _ALPHA0, _F_ALPHA = 20, 1.1, 0.5, 0.25, 0.99
_SKIN = 0.5


def pack(width: float, height: float, mean_radius: float, spread: float, porosity: float,
         seed: int, tolerance: float = 5e-3, max_sweeps: int = 5000, periodic_y: bool = False,
         squeeze: float = 0.06, squeeze_sweeps: int = 400) -> dict:
    """Positions x, y and radii r (m) of a dense disc packing filling width x height (m).

    Radii are uniform in mean_radius * [1 - spread, 1 + spread]; `porosity` is the 2D void
    fraction of the rectangle. With `periodic_y` the packing repeats with period `height` in y
    (plane-wave bars). `squeeze`: porosity below the target at which the discs are first minimised
    for `squeeze_sweeps` FIRE iterations (0: minimised straight at the target). Returns x, y, r, the
    achieved porosity, the FIRE iterations used (`sweeps`, at most `max_sweeps` in all), whether the
    final minimisation converged (largest overlap below `tolerance` of the mean radius) and that
    overlap (m).
    """
    rng = np.random.default_rng(seed)
    n = int(round((1 - porosity) * width * height / (np.pi * mean_radius ** 2 * (1 + spread ** 2 / 3))))
    base = mean_radius * rng.uniform(1 - spread, 1 + spread, size=n)
    base *= np.sqrt((1 - porosity) * width * height / np.sum(np.pi * base ** 2))   # exact solid area
    pts = np.column_stack([rng.uniform(0, width, n), rng.uniform(0, height, n)])
    order = np.lexsort((pts[:, 0], np.floor(pts[:, 1] / (4 * mean_radius))))       # neighbours close in memory
    pts, base = pts[order] / mean_radius, base[order] / mean_radius                # lengths in mean radii
    box = _Box(width / mean_radius, height / mean_radius, periodic_y)
    used = 0
    if squeeze > 0:
        grown = base * np.sqrt((1 - porosity + squeeze) / (1 - porosity))
        used, _ = _fire(pts, grown, box, min(squeeze_sweeps, max_sweeps), tolerance=0.0)
    while True:
        extra, _ = _fire(pts, base, box, max_sweeps - used, 0.5 * tolerance)
        used += extra
        box.clamp(pts, base)           # soft walls: discs that cross one (by tolerance / 2 at most) are moved inside
        x, y, r = pts[:, 0] * mean_radius, pts[:, 1] * mean_radius, base * mean_radius
        worst = _max_overlap(x, y, r, width, height, periodic_y)
        if worst <= tolerance * mean_radius or used >= max_sweeps or extra == 0:
            break
    achieved = 1 - np.sum(np.pi * r ** 2) / (width * height)
    order = np.lexsort((x, np.floor(y / (2 * mean_radius))))   # spatial order: row bands, then x
    return {"x": x[order], "y": y[order], "r": r[order], "porosity": float(achieved), "sweeps": int(used),
            "converged": bool(worst <= tolerance * mean_radius), "max_overlap": worst}


class _Box:
    """The rectangle [0, w] x [0, h] (any length unit: mean radii in FIRE, m outside): walls on every side, or
    periodic in y."""

    def __init__(self, w, h, periodic_y):
        self.w, self.h, self.periodic_y = w, h, periodic_y

    def pairs(self, pts, cutoff):
        """Pairs (i, j) closer than cutoff, across the y period too."""
        if self.periodic_y:   # the x period is three widths, which no pair spans
            shifted = np.column_stack([np.clip(pts[:, 0] + self.w, 0, 3 * self.w * (1 - 1e-12)), np.mod(pts[:, 1], self.h)])
            return cKDTree(shifted, boxsize=[3 * self.w, self.h]).query_pairs(cutoff, output_type="ndarray")
        return cKDTree(pts).query_pairs(cutoff, output_type="ndarray")

    def wrap_y(self, dy):
        """Minimum image of y differences when periodic."""
        return dy - self.h * np.round(dy / self.h) if self.periodic_y else dy

    def clamp(self, pts, r):
        """Move every disc wholly inside the box (into the first period when periodic)."""
        np.clip(pts[:, 0], r, self.w - r, out=pts[:, 0])
        if self.periodic_y:
            np.mod(pts[:, 1], self.h, out=pts[:, 1])
        else:
            np.clip(pts[:, 1], r, self.h - r, out=pts[:, 1])

    def near_walls(self, pts, r, reach):
        """Indices of the discs within `reach` of a wall."""
        x, y = pts[:, 0], pts[:, 1]
        near = (x - r < reach) | (x + r > self.w - reach)
        if not self.periodic_y:
            near |= (y - r < reach) | (y + r > self.h - reach)
        return np.nonzero(near)[0]

    def walls(self, pts, r, force, near):
        """Add the wall forces on the discs `near` the walls to `force`; returns the largest wall penetration."""
        worst = 0.0
        axes = (0,) if self.periodic_y else (0, 1)
        rn = r[near]
        for axis, size in zip(axes, (self.w, self.h)):
            c = pts[near, axis]
            low, high = rn - c, c + rn - size
            force[near, axis] += np.maximum(low, 0.0) - np.maximum(high, 0.0)
            worst = max(worst, float(low.max(initial=0.0)), float(high.max(initial=0.0)))
        return worst


def _fire(pts, r, box, iterations, tolerance):
    """Minimise the overlap energy of discs of radii r at pts (moved in place) with FIRE 2.0 for at
    most `iterations` steps, or until the largest overlap is at most `tolerance`. Returns the steps
    taken and the largest overlap (mean radii) at the last evaluation."""
    n = len(r)
    v = np.zeros_like(pts)
    force = np.empty_like(pts)
    dt, alpha, positive = _DT0, _ALPHA0, 0
    cutoff = 2 * r.max() + _SKIN
    anchor = None
    worst = np.inf
    for step in range(iterations):
        if anchor is None or np.max(np.abs(pts - anchor)) > 0.5 * _SKIN:    # Verlet list with a skin
            pairs = box.pairs(pts, cutoff)
            anchor = pts.copy()
            i, j = pairs[:, 0].copy(), pairs[:, 1].copy()
            rsum = r[i] + r[j]
            near = box.near_walls(pts, r, _SKIN)
        x, y = pts[:, 0], pts[:, 1]
        dx, dy = x[j] - x[i], box.wrap_y(y[j] - y[i])
        dist = np.sqrt(dx * dx + dy * dy)
        overlap = rsum - dist
        force[:] = 0.0
        wall = box.walls(pts, r, force, near)
        worst = max(float(overlap.max()) if overlap.size else 0.0, wall)
        if worst <= tolerance:
            return step, worst
        push = np.maximum(overlap, 0.0) / np.maximum(dist, 1e-12)         # on j, away from i, per unit of d
        for axis, d in ((0, dx), (1, dy)):
            w = push * d
            force[:, axis] += np.bincount(j, w, n) - np.bincount(i, w, n)
        if _dot(force, v) > 0:
            positive += 1
            if positive > _N_DELAY:
                dt, alpha = min(dt * _F_INC, _DTMAX), alpha * _F_ALPHA
        else:
            positive = 0
            dt, alpha = max(dt * _F_DEC, _DTMIN), _ALPHA0
            pts -= 0.5 * dt * v       # FIRE 2.0: step back half a step, stop
            v[:] = 0.0
        v += dt * force                                    # semi-implicit Euler, unit mass
        fnorm = np.sqrt(_dot(force, force))
        if fnorm > 0:                                      # steer the velocity towards the force
            v *= 1 - alpha
            v += (alpha * np.sqrt(_dot(v, v)) / ((1 - alpha) * fnorm)) * force
        pts += dt * v
    return iterations, worst


def _dot(a, b) -> float:
    """Sum of a * b over all elements by numpy's own pairwise sum, not BLAS: np.vdot's result follows the BLAS
    library's threads and kernels (OpenBLAS splits more than 10,000 terms over its threads), and a fracturing run
    on the packing forks on its last digits; this one is the same on any machine and thread count."""
    return float(np.sum(a * b))


def _max_overlap(x, y, r, width=1.0, height=1.0, periodic_y=False) -> float:
    """Largest pair overlap or wall penetration (m)."""
    wall = max(0.0, float(np.max(r - x)), float(np.max(x + r - width)))
    if not periodic_y:
        wall = max(wall, float(np.max(r - y)), float(np.max(y + r - height)))
    i, j, dist = _pair_distances(x, y, r, 2 * r.max(), _Box(width, height, periodic_y))
    return float(max(wall, (r[i] + r[j] - dist).max())) if i.size else wall


def neighbours(x, y, r, gap: float, width: float = 1.0, height: float = 1.0, periodic_y: bool = False) -> np.ndarray:
    """Pairs (i, j), i < j, whose surface gap is at most `gap` times the mean of their radii (m/m);
    across the y period too when `periodic_y`."""
    i, j, dist = _pair_distances(x, y, r, 2 * r.max() * (1 + gap), _Box(width, height, periodic_y))
    if not i.size:
        return np.zeros((0, 2), dtype=int)
    keep = dist - r[i] - r[j] <= gap * 0.5 * (r[i] + r[j])
    out = np.column_stack([np.minimum(i, j), np.maximum(i, j)])[keep]
    return out[np.lexsort((out[:, 1], out[:, 0]))]


def _pair_distances(x, y, r, cutoff, box):
    """Pairs (i, j) of centres closer than cutoff in `box` and their distances (minimum image in y)."""
    pairs = box.pairs(np.column_stack([x, y]), cutoff)
    i, j = pairs[:, 0], pairs[:, 1]
    return i, j, np.hypot(x[j] - x[i], box.wrap_y(y[j] - y[i]))
