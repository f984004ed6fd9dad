"""Voronoi cells over a rectangle: seeds for a target mean edge length, optional Lloyd relaxation,
cell membership of particles, and the joint normal between two cells."""
from __future__ import annotations

import numpy as np
from scipy.spatial import Voronoi, cKDTree


def mean_edge_length(seeds: np.ndarray, width: float, height: float) -> float:
    """Mean length (m) of the Voronoi edges lying wholly inside the rectangle."""
    vor = Voronoi(_mirrored(seeds, width, height))
    n = len(seeds)
    lengths = []
    for (p, q), ridge in zip(vor.ridge_points, vor.ridge_vertices):
        if -1 in ridge or (p >= n and q >= n):
            continue
        a, b = vor.vertices[ridge[0]], vor.vertices[ridge[1]]
        inside = lambda v: -1e-9 <= v[0] <= width + 1e-9 and -1e-9 <= v[1] <= height + 1e-9  # noqa: E731
        if p < n and q < n and inside(a) and inside(b):
            lengths.append(np.hypot(*(a - b)))
    return float(np.mean(lengths)) if lengths else float("nan")


def edges(seeds: np.ndarray, width: float, height: float) -> np.ndarray:
    """Voronoi edges clipped to the rectangle by mirroring: array (m, 2, 2) of end points (m)."""
    vor = Voronoi(_mirrored(seeds, width, height))
    n = len(seeds)
    out = []
    for (p, q), ridge in zip(vor.ridge_points, vor.ridge_vertices):
        if -1 in ridge or not (p < n and q < n):
            continue
        out.append(vor.vertices[ridge])
    return np.array(out).reshape(-1, 2, 2)


def _mirrored(seeds, width, height):
    """Seeds plus their mirror images in the four sides: the tessellation then closes on the box."""
    x, y = seeds[:, 0], seeds[:, 1]
    return np.vstack([seeds, np.column_stack([-x, y]), np.column_stack([2 * width - x, y]),
                      np.column_stack([x, -y]), np.column_stack([x, 2 * height - y])])


def tessellate(width: float, height: float, edge_length: float, seed: int, lloyd: int = 0,
               tolerance: float = 0.03) -> np.ndarray:
    """Seeds (k, 2) whose tessellation of the rectangle has mean edge length ~ edge_length (m).

    The seed count is adjusted (secant steps on the edge length, which scales as 1/sqrt(count))
    until within `tolerance`; each trial uses the same random stream (`seed`), then `lloyd`
    Lloyd iterations move the seeds to their cell centroids (more uniform blocks).
    """
    # Poisson-Voronoi: mean edge 2/(3 sqrt(density)); relaxed cells are closer to hexagons
    count = max(2, int(round(width * height * (2 / (3 * edge_length)) ** 2)))
    best = None
    for _ in range(25):
        seeds = _seeds(width, height, count, seed, lloyd)
        got = mean_edge_length(seeds, width, height)
        if best is None or abs(got - edge_length) < abs(best[1] - edge_length):
            best = (seeds, got)
        if abs(got / edge_length - 1) <= tolerance:
            break
        new = max(2, int(round(count * (got / edge_length) ** 2)))
        count = new if new != count else count + (1 if got > edge_length else -1)
    return best[0]


def _seeds(width, height, count, seed, lloyd):
    rng = np.random.default_rng(seed)
    seeds = np.column_stack([rng.uniform(0, width, count), rng.uniform(0, height, count)])
    if lloyd:
        probe = np.column_stack([rng.uniform(0, width, 400 * count), rng.uniform(0, height, 400 * count)])
        for _ in range(lloyd):
            owner = cKDTree(seeds).query(probe)[1]
            for axis in (0, 1):
                total = np.bincount(owner, probe[:, axis], count)
                hits = np.bincount(owner, minlength=count)
                seeds[:, axis] = np.where(hits > 0, total / np.maximum(hits, 1), seeds[:, axis])
    return seeds


def cells_of(points: np.ndarray, seeds: np.ndarray) -> np.ndarray:
    """Index of the Voronoi cell holding each point (its nearest seed)."""
    return cKDTree(seeds).query(points)[1]


def adjacent_pairs(seeds: np.ndarray, width: float, height: float) -> set:
    """Pairs (a, b), a < b, of cells sharing a Voronoi face inside the rectangle."""
    vor = Voronoi(_mirrored(seeds, width, height))
    n = len(seeds)
    return {(min(p, q), max(p, q)) for (p, q), ridge in zip(vor.ridge_points, vor.ridge_vertices)
            if -1 not in ridge and p < n and q < n}
