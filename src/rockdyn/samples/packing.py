"""Dense random monolayer packings of discs (2D plane strain), reproducible by seed.

Method: radius growth with overlap relaxation. Discs start at random positions with radii scaled
down; the scale grows in steps towards the target porosity and, at each step, overlaps are
relaxed by moving every overlapping pair apart along its centre line (neighbours from a cKDTree)
and keeping discs inside the rectangle. Just below the target the discs are squeezed: grown past it,
to `squeeze` lower porosity, for a fixed number of sweeps, then set to their final size and relaxed
until the largest overlap is below `tolerance` of the mean radius. A packing grown straight to its
target stops at the first overlap-free state, below jamming, and keeps the clusters and voids of its
random start: in an 8 x 0.5 m bar the mean coordination over 0.5 m strips scatters by 0.23 (0.07
squeezed), and a P pulse crossing it is followed by velocities down to -10 % of its peak (-4 %
squeezed). The squeeze lets the pressure even out, as in a jammed packing.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def pack(width: float, height: float, mean_radius: float, spread: float, porosity: float,
         seed: int, tolerance: float = 5e-3, max_sweeps: int = 20000, periodic_y: bool = False,
         squeeze: float = 0.06, squeeze_sweeps: int = 3000) -> dict:
    """Positions x, y and radii r (m) of a dense disc packing filling width x height (m).

    Radii are uniform in mean_radius * [1 - spread, 1 + spread]; `porosity` is the 2D void
    fraction of the rectangle. With `periodic_y` the packing repeats with period `height` in y
    (plane-wave bars). `squeeze`: porosity below the target at which the discs are relaxed for
    `squeeze_sweeps` sweeps before the last step (0: grown straight to the target). Returns x, y, r and
    the achieved porosity, the sweeps used (at most `max_sweeps` in all) and whether the final relaxation
    converged (largest overlap below `tolerance` of the mean radius).
    """
    rng = np.random.default_rng(seed)
    shape = rng.uniform(1 - spread, 1 + spread, size=1_000_000)
    mean_sq = np.mean(shape ** 2) * mean_radius ** 2
    n = int(round((1 - porosity) * width * height / (np.pi * mean_sq)))
    base = mean_radius * rng.uniform(1 - spread, 1 + spread, size=n)
    base *= np.sqrt((1 - porosity) * width * height / np.sum(np.pi * base ** 2))   # exact solid area
    x = rng.uniform(0, width, n)
    y = rng.uniform(0, height, n)
    sweeps = 0
    pts = np.column_stack([x, y])
    skin = 0.5 * mean_radius
    pairs, anchor = None, None
    squeezed = np.sqrt((1 - porosity + squeeze) / (1 - porosity))
    steps = [(s, max_sweeps) for s in np.linspace(0.6, 0.95, 8)] + [(squeezed, squeeze_sweeps), (1.0, max_sweeps)]
    for scale, limit in steps:
        r = base * scale
        converged = False
        for _ in range(min(limit, max_sweeps - sweeps)):
            if pairs is None or np.max(np.abs(pts - anchor)) > 0.5 * skin:   # Verlet list with a skin
                pairs = _tree(pts, width, height, periodic_y).query_pairs(2 * r.max() + skin, output_type="ndarray")
                anchor = pts.copy()
            sweeps += 1
            if _relax(pts, r, pairs, width, height, periodic_y) < tolerance * mean_radius:
                converged = True
                break
    r = base
    x, y = pts[:, 0], pts[:, 1]
    achieved = 1 - np.sum(np.pi * r ** 2) / (width * height)
    order = np.lexsort((x, np.floor(y / (2 * mean_radius))))   # spatial order: row bands, then x
    return {"x": x[order], "y": y[order], "r": r[order], "porosity": float(achieved), "sweeps": sweeps, "converged": converged,
            "max_overlap": float(_max_overlap(x, y, r, width, height, periodic_y))}


def _tree(pts, width, height, periodic_y):
    """Neighbour search; periodic in y only: the x period is three widths, which no pair spans."""
    return cKDTree(pts, boxsize=[3 * width, height]) if periodic_y else cKDTree(pts)


def _delta(pts, i, j, height, periodic_y):
    """Vectors from i to j, minimum image in y when periodic."""
    d = pts[j] - pts[i]
    if periodic_y:
        d[:, 1] -= height * np.round(d[:, 1] / height)
    return d


def _relax(pts, r, pairs, width, height, periodic_y=False) -> float:
    """One sweep: push overlapping pairs apart (a little over half the overlap each), clamp to the
    box. Returns the largest overlap or wall penetration before the sweep (m)."""
    n = r.size
    worst = 0.0
    if pairs.size:
        i, j = pairs[:, 0], pairs[:, 1]
        d = _delta(pts, i, j, height, periodic_y)
        dist = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)
        overlap = r[i] + r[j] - dist
        hit = overlap > 0
        if np.any(hit):
            worst = float(overlap[hit].max())
            i, j, d = i[hit], j[hit], d[hit]
            f = (0.55 * overlap[hit] / dist[hit])
            for axis in (0, 1):
                w = f * d[:, axis]
                pts[:, axis] += np.bincount(j, w, n) - np.bincount(i, w, n)
    lo, hi_x, hi_y = r, width - r, height - r
    wall = max(np.max(lo - pts[:, 0]), np.max(pts[:, 0] - hi_x), 0.0)
    np.clip(pts[:, 0], lo, hi_x, out=pts[:, 0])
    if periodic_y:
        np.mod(pts[:, 1], height, out=pts[:, 1])
    else:
        wall = max(wall, np.max(lo - pts[:, 1]), np.max(pts[:, 1] - hi_y))
        np.clip(pts[:, 1], lo, hi_y, out=pts[:, 1])
    return max(worst, float(wall))


def _max_overlap(x, y, r, width=1.0, height=1.0, periodic_y=False) -> float:
    pts = np.column_stack([x, y])
    pairs = _tree(pts, width, height, periodic_y).query_pairs(2 * r.max(), output_type="ndarray")
    if not pairs.size:
        return 0.0
    d = np.hypot(*_delta(pts, pairs[:, 0], pairs[:, 1], height, periodic_y).T)
    return float(max(0.0, (r[pairs[:, 0]] + r[pairs[:, 1]] - d).max()))


def neighbours(x, y, r, gap: float, width: float = 1.0, height: float = 1.0, periodic_y: bool = False) -> np.ndarray:
    """Pairs (i, j), i < j, whose surface gap is at most `gap` times the mean of their radii (m/m);
    across the y period too when `periodic_y`."""
    pts = np.column_stack([x, y])
    pairs = _tree(pts, width, height, periodic_y).query_pairs(2 * r.max() * (1 + gap), output_type="ndarray")
    if not pairs.size:
        return np.zeros((0, 2), dtype=int)
    i, j = pairs[:, 0], pairs[:, 1]
    dist = np.hypot(*_delta(pts, i, j, height, periodic_y).T)
    keep = dist - r[i] - r[j] <= gap * 0.5 * (r[i] + r[j])
    out = np.column_stack([np.minimum(i, j), np.maximum(i, j)])[keep]
    return out[np.lexsort((out[:, 1], out[:, 0]))]
