"""Voronoi cells over a rectangle: seeds for a target mean edge length, optional Lloyd relaxation,
cell membership of particles, and the joint normal between two cells."""
from __future__ import annotations

import numpy as np
from scipy.spatial import Voronoi, cKDTree


def _ridges(seeds, width, height, periodic_y=False):
    """Finite Voronoi ridges of the mirrored seeds: seed pairs (m, 2) and end points (m, 2, 2)."""
    vor = Voronoi(_mirrored(seeds, width, height, periodic_y))
    rv = np.asarray(vor.ridge_vertices, dtype=int).reshape(-1, 2)       # 2D: two vertices a ridge, -1 at infinity
    finite = (rv >= 0).all(axis=1)
    pairs, ends = np.asarray(vor.ridge_points)[finite], vor.vertices[rv[finite]]
    return pairs, ends


def mean_edge_length(seeds: np.ndarray, width: float, height: float, periodic_y: bool = False) -> float:
    """Mean length (m) of the Voronoi edges lying wholly inside the rectangle."""
    pairs, ends = _ridges(seeds, width, height, periodic_y)
    n = len(seeds)
    pts = ends.reshape(-1, 2)
    inside = ((pts[:, 0] >= -1e-9) & (pts[:, 0] <= width + 1e-9) & (pts[:, 1] >= -1e-9) & (pts[:, 1] <= height + 1e-9)).reshape(-1, 2)
    keep = (pairs[:, 0] < n) & (pairs[:, 1] < n) & inside.all(axis=1)
    if not keep.any():
        return float("nan")
    d = ends[keep, 0] - ends[keep, 1]
    return float(np.mean(np.hypot(d[:, 0], d[:, 1])))


def edges(seeds: np.ndarray, width: float, height: float, periodic_y: bool = False) -> np.ndarray:
    """Voronoi edges clipped to the rectangle by mirroring: array (m, 2, 2) of end points (m)."""
    pairs, ends = _ridges(seeds, width, height, periodic_y)
    n = len(seeds)
    return ends[(pairs[:, 0] < n) & (pairs[:, 1] < n)].reshape(-1, 2, 2)


def _mirrored(seeds, width, height, periodic_y=False):
    """Seeds plus their mirror images in the four sides (or, periodic in y, their images shifted by
    the period): the tessellation then closes on the box. The first len(seeds) points are the seeds."""
    x, y = seeds[:, 0], seeds[:, 1]
    if periodic_y:
        below, above = np.column_stack([x, y - height]), np.column_stack([x, y + height])
    else:
        below, above = np.column_stack([x, -y]), np.column_stack([x, 2 * height - y])
    return np.vstack([seeds, np.column_stack([-x, y]), np.column_stack([2 * width - x, y]), below, above])


def tessellate(width: float, height: float, edge_length: float, seed: int, lloyd: int = 0,
               tolerance: float = 0.03, periodic_y: bool = False) -> np.ndarray:
    """Seeds (k, 2) whose tessellation of the rectangle has mean edge length ~ edge_length (m).

    The seed count is adjusted (secant steps on the edge length, which scales as 1/sqrt(count))
    until within `tolerance`; each trial uses the same random stream (`seed`), then `lloyd`
    Lloyd iterations move the seeds to their cell centroids (more uniform blocks).
    """
    # Poisson-Voronoi: mean edge 2/(3 sqrt(density)); relaxed cells are closer to hexagons
    count = max(2, int(round(width * height * (2 / (3 * edge_length)) ** 2)))
    best = None
    for _ in range(25):
        seeds = _seeds(width, height, count, seed, lloyd, periodic_y)
        got = mean_edge_length(seeds, width, height, periodic_y)
        if not np.isfinite(got):      # no edge wholly inside the box (a few cells spanning it): more seeds
            count += 1
            continue
        if best is None or abs(got - edge_length) < abs(best[1] - edge_length):
            best = (seeds, got)
        if abs(got / edge_length - 1) <= tolerance:
            break
        new = max(2, int(round(count * (got / edge_length) ** 2)))
        count = new if new != count else count + (1 if got > edge_length else -1)
    if best is None:
        raise ValueError(f"no Voronoi tessellation of {width} x {height} m has an edge inside it")
    return best[0]


def _seeds(width, height, count, seed, lloyd, periodic_y=False):
    rng = np.random.default_rng(seed)
    seeds = np.column_stack([rng.uniform(0, width, count), rng.uniform(0, height, count)])
    if lloyd:
        probe = np.column_stack([rng.uniform(0, width, 400 * count), rng.uniform(0, height, 400 * count)])
        for _ in range(lloyd):
            owner = cells_of(probe, seeds, width, height, periodic_y)
            for axis in (0, 1):
                total = np.bincount(owner, probe[:, axis], count)
                hits = np.bincount(owner, minlength=count)
                seeds[:, axis] = np.where(hits > 0, total / np.maximum(hits, 1), seeds[:, axis])
            if periodic_y:   # centroid of a cell straddling the period: recompute on unwrapped probes
                d = probe[:, 1] - seeds[owner, 1]
                d -= height * np.round(d / height)
                seeds[:, 1] = np.mod(seeds[:, 1] + np.bincount(owner, d, count) / np.maximum(np.bincount(owner, minlength=count), 1), height)
    return seeds


def cells_of(points: np.ndarray, seeds: np.ndarray, width: float = 1.0, height: float = 1.0,
             periodic_y: bool = False) -> np.ndarray:
    """Index of the Voronoi cell holding each point (its nearest seed, minimum image in y if periodic)."""
    if periodic_y:
        return cKDTree(seeds, boxsize=[3 * width, height]).query(points)[1]
    return cKDTree(seeds).query(points)[1]


def adjacent_pairs(seeds: np.ndarray, width: float, height: float, periodic_y: bool = False) -> np.ndarray:
    """Pairs (a, b), a < b, of cells sharing a Voronoi face inside the rectangle (or across the y period):
    array (m, 2), sorted, unique."""
    pairs, _ = _ridges(seeds, width, height, periodic_y)
    n = len(seeds)
    if periodic_y:   # images 3n..5n are the seeds shifted by -/+ the period
        pairs = np.where(pairs >= 3 * n, (pairs - 3 * n) % n, pairs)
    pairs = pairs[(pairs[:, 0] < n) & (pairs[:, 1] < n) & (pairs[:, 0] != pairs[:, 1])]
    return np.unique(np.sort(pairs, axis=1), axis=0)
