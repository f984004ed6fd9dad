"""Voronoi-clustered bonded-particle rock samples (2D plane strain, numpy/scipy only).

A sample is a dense disc packing (packing.py) grouped into Voronoi cells (voronoi.py). Bonds
join neighbours within a gap tolerance; a bond inside a cell is intact rock (Table 2), a bond
across a cell boundary is a joint (Table 3) and carries the Voronoi face normal, the unit vector
from its first particle's cell seed to the second's.
"""
from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from scipy.spatial import cKDTree

from ..errors import ConfigError
from ..metricdoc import Metric
from . import packing, voronoi

STATS = {               # Sample.stats, as make_sample fills it (metrics.json "sample", sample.json)
    "particles": Metric("", "particles packed (before any excavation)"),
    "cells": Metric("", "Voronoi cells (blocks)"),
    "cells_with_particles": Metric("", "Voronoi cells holding at least one particle"),
    "mean_edge_length": Metric("m", "mean length of the Voronoi edges inside the sample"),
    "target_edge_length": Metric("m", "the edge length asked for (sample.edge_length)"),
    "periodic_y": Metric("", "true when the sample repeats in y (a plane-wave bar)"),
    "particles_per_cell": Metric("", "particles over the cells holding any"),
    "bonds": Metric("", "bonds, intact rock and joints"),
    "bonds_intra": Metric("", "bonds within a cell: intact rock (Table 2)"),
    "bonds_joint": Metric("", "bonds across a cell face: joints (Table 3)"),
    "porosity": Metric("", "void fraction of the packing's area reached"),
    "coordination": Metric("", "mean bonds per particle, 2 bonds / particles"),
    "packing_sweeps": Metric("", "FIRE iterations of the packing"),
    "max_overlap": Metric("m", "largest overlap of two discs, or of a disc and a wall, after packing"),
    "time_packing": Metric("s", "wall time of the packing"),
    "time_bonding": Metric("s", "wall time of the Voronoi cells and bonds"),
}


@dataclass
class Sample:
    """Particles (x, y, r in m; cell index), cell seeds, bonds (i, j), bond kind (True = joint), joint normals
    and the pair of cells whose face each joint bond crosses. The dimension follows the arrays: a plane-strain
    monolayer of discs (dim 2) unless z is given (spheres, dim 3)."""
    width: float
    height: float
    x: np.ndarray
    y: np.ndarray
    r: np.ndarray
    cell: np.ndarray
    seeds: np.ndarray
    bonds: np.ndarray
    joint: np.ndarray
    normal: np.ndarray
    face: np.ndarray
    stats: dict = field(default_factory=dict)
    z: np.ndarray | None = None

    @property
    def dim(self) -> int:
        """2 for the plane-strain monolayer, 3 when the particles have a z coordinate."""
        return 2 if self.z is None else 3

    @property
    def positions(self) -> np.ndarray:
        """Particle centres (m), shape (n, dim)."""
        return np.column_stack([self.x, self.y] + ([] if self.z is None else [self.z]))

    def save(self, path) -> Path:
        """Write the sample as .npz (arrays) with its statistics as JSON inside."""
        path = Path(path)
        extra = {} if self.z is None else {"z": self.z}
        np.savez_compressed(path, width=self.width, height=self.height, x=self.x, y=self.y, r=self.r,
                            cell=self.cell, seeds=self.seeds, bonds=self.bonds, joint=self.joint,
                            normal=self.normal, face=self.face, stats=json.dumps(self.stats), **extra)
        return path

    @classmethod
    def load(cls, path) -> "Sample":
        d = np.load(path)
        return cls(float(d["width"]), float(d["height"]), d["x"], d["y"], d["r"], d["cell"], d["seeds"],
                   d["bonds"], d["joint"], d["normal"], d["face"], json.loads(str(d["stats"])),
                   d["z"] if "z" in d.files else None)


def make_sample(p: dict, periodic_y: bool = False, max_sweeps: int = 5000) -> Sample:
    """Build a sample from validated [sample] parameters (see config.SAMPLE_FIELDS); with `periodic_y`
    the packing, the cells and the bonds repeat with period `height` in y (plane-wave bars). A packing
    that does not relax within `max_sweeps` is a ConfigError naming sample.porosity, and a sample without any bond
    one naming sample.bond_gap, before any run.  `max_sweeps`: FIRE iterations allowed for the packing."""
    w, h = p["width"], p["height"]
    t0 = time.perf_counter()            # wall times of the two phases, for the bench (stats time_packing, time_bonding)
    pk = packing.pack(w, h, p["mean_radius"], p["radius_spread"], p["porosity"], p["packing_seed"], periodic_y=periodic_y,
                      max_sweeps=max_sweeps)
    if not pk["converged"]:
        d = 2 * p["mean_radius"]
        raise ConfigError("sample.porosity", f"the discs of packing seed {p['packing_seed']} did not reach porosity {p['porosity']:g} "
                          f"without overlap in {pk['sweeps']} FIRE iterations (largest overlap {pk['max_overlap'] / p['mean_radius']:.2g} "
                          f"of the mean radius, allowed 0.005): a {w / d:.3g} x {h / d:.3g} diameter box is too small for it (the "
                          f"walls loosen the layers along them); raise the porosity (0.19 packs 10 x 20 diameters), widen the "
                          f"sample (15 x 30 diameters pack at 0.18) or try another sample.packing_seed")
    x, y, r = pk["x"], pk["y"], pk["r"]
    t1 = time.perf_counter()
    seeds = voronoi.tessellate(w, h, p["edge_length"], p["voronoi_seed"], p["lloyd"], periodic_y=periodic_y)
    cell = voronoi.cells_of(np.column_stack([x, y]), seeds, w, h, periodic_y)
    bonds = packing.neighbours(x, y, r, p["bond_gap"], w, h, periodic_y)
    if not len(bonds):
        raise ConfigError("sample.bond_gap", f"bonds no pair of the {x.size} particles (no surface gap <= {p['bond_gap']:g} x "
                                             f"the mean radius of the pair): raise it (default 0.4)")
    ci, cj = cell[bonds[:, 0]], cell[bonds[:, 1]]
    joint = ci != cj
    # the face a joint bond crosses: that of its two cells, or, for a bond reaching across a
    # Voronoi vertex into a cell that is not a face neighbour, the face nearest its midpoint
    adjacent = voronoi.adjacent_pairs(seeds, w, h, periodic_y)

    def image(d):           # minimum image in y
        if periodic_y:
            d = d.copy()
            d[..., 1] -= h * np.round(d[..., 1] / h)
        return d

    fi, fj = ci.copy(), cj.copy()
    p0 = np.column_stack([x[bonds[:, 0]], y[bonds[:, 0]]])
    mid = p0 + 0.5 * image(np.column_stack([x[bonds[:, 1]], y[bonds[:, 1]]]) - p0)
    ncell = len(seeds)
    faces = adjacent[:, 0] * ncell + adjacent[:, 1]           # sorted: unique pairs a < b

    def is_face(a, b):
        return np.isin(np.minimum(a, b) * ncell + np.maximum(a, b), faces, assume_unique=False)

    far = np.nonzero(joint & ~is_face(ci, cj))[0]
    if far.size:
        tree = cKDTree(seeds, boxsize=[3 * w, h]) if periodic_y else cKDTree(seeds)
        a, b = tree.query(np.mod(mid[far], [3 * w, h]) if periodic_y else mid[far], k=2)[1].T
        ok = is_face(a, b)
        forward = np.einsum("ij,ij->i", image(seeds[b] - seeds[a]), mid[far] - p0[far]) > 0
        fi[far[ok]] = np.where(forward, a, b)[ok]
        fj[far[ok]] = np.where(forward, b, a)[ok]
    face = np.column_stack([fi, fj])
    d = image(seeds[fj] - seeds[fi])
    norm = np.hypot(d[:, 0], d[:, 1])
    normal = np.where(joint[:, None], d / np.where(norm > 0, norm, 1.0)[:, None], 0.0)
    counts = np.bincount(cell, minlength=len(seeds))
    stats = {
        "particles": int(x.size), "cells": int(len(seeds)), "cells_with_particles": int(np.count_nonzero(counts)),
        "mean_edge_length": voronoi.mean_edge_length(seeds, w, h, periodic_y), "target_edge_length": p["edge_length"],
        "periodic_y": periodic_y,
        "particles_per_cell": float(x.size / max(1, np.count_nonzero(counts))),
        "bonds": int(len(bonds)), "bonds_intra": int(np.count_nonzero(~joint)), "bonds_joint": int(np.count_nonzero(joint)),
        "porosity": pk["porosity"], "coordination": float(2 * len(bonds) / x.size),
        "packing_sweeps": pk["sweeps"], "max_overlap": pk["max_overlap"],
        "time_packing": t1 - t0, "time_bonding": time.perf_counter() - t1,   # s: packing; Voronoi cells and bonds
    }
    return Sample(w, h, x, y, r, cell, seeds, bonds, joint, normal, face, stats)


def plot(sample: Sample, path, title: str = "") -> Path:
    """Fig 3 equivalent: particles coloured by cell, Voronoi joints drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.patches import Circle

    fig, ax = plt.subplots(figsize=(4 + 4 * sample.width / sample.height, 8))
    rng = np.random.default_rng(0)
    colours = rng.permutation(len(sample.seeds)) % 20
    discs = PatchCollection([Circle((a, b), c) for a, b, c in zip(sample.x, sample.y, sample.r)],
                            cmap="tab20", linewidths=0)
    discs.set_array(colours[sample.cell])
    ax.add_collection(discs)
    ax.add_collection(LineCollection(voronoi.edges(sample.seeds, sample.width, sample.height), colors="k", linewidths=1.2))
    ax.set_xlim(0, sample.width)
    ax.set_ylim(0, sample.height)
    ax.set_aspect("equal")
    s = sample.stats
    ax.set_title(title or f"{s['particles']} particles, {s['cells']} cells, mean edge {s['mean_edge_length']:.3f} m, z = {s['coordination']:.2f}",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
