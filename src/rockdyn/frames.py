"""ParaView frames: particles as vertices and bonds as line cells in .vtu files (meshio), indexed by a .pvd.

Point data: radius (m), velocity (m/s), cell id, fragment id. Cell data on bonds: intact (1/0),
state (0 intact, 1 broken in tension, 2 broken in shear), joint (1 for a joint bond).
"""
from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components


def fragments(n: int, bonds: np.ndarray, intact: np.ndarray) -> np.ndarray:
    """Fragment id of each of n particles: connected components over the intact bonds."""
    b = bonds[np.asarray(intact, dtype=bool)]
    graph = coo_matrix((np.ones(len(b)), (b[:, 0], b[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


def _as_3d(a: np.ndarray) -> np.ndarray:
    """(n, dim) -> (n, 3): a plane's vectors get z = 0."""
    a = np.asarray(a, float)
    return np.column_stack([a, np.zeros((a.shape[0], 3 - a.shape[1]))])


def write_frame(path, positions, r, velocity, cell, bonds, state, joint) -> Path:
    """One frame: particles (vertex cells) and bonds (line cells); positions (m) and velocities (m/s) of
    shape (n, dim), dim 2 or 3."""
    points = _as_3d(positions)
    n = len(points)
    state = np.asarray(state, dtype=int)
    bonds = np.asarray(bonds, dtype=int)
    frag = fragments(n, bonds, state == 0)
    vel = _as_3d(velocity)
    mesh = meshio.Mesh(points, [("vertex", np.arange(n).reshape(-1, 1)), ("line", bonds)],
                       point_data={"radius": np.asarray(r, float), "velocity": vel, "cell_id": np.asarray(cell, int),
                                   "fragment_id": frag},
                       cell_data={"intact": [np.ones(n, int), (state == 0).astype(int)],
                                  "state": [np.zeros(n, int), state],
                                  "joint": [np.zeros(n, int), np.asarray(joint, int)]})
    mesh.write(path)
    return Path(path)


def write_pvd(path, frames: list[tuple[float, str]]) -> Path:
    """A ParaView collection of (time in s, relative .vtu path)."""
    items = "\n".join(f'    <DataSet timestep="{t:.9g}" group="" part="0" file={quoteattr(f)}/>' for t, f in frames)
    Path(path).write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                          f"{items}\n  </Collection>\n</VTKFile>\n")
    return Path(path)


def static_final_frame(run_dir) -> Path:
    """The final state of a static run (final.csv, bonds.csv) as frames/final.vtu and frames.pvd."""
    import pandas as pd

    run_dir = Path(run_dir)
    final = pd.read_csv(run_dir / "final.csv")
    bonds = pd.read_csv(run_dir / "bonds.csv")
    (run_dir / "frames").mkdir(exist_ok=True)
    write_frame(run_dir / "frames" / "final.vtu", final[["x", "y"]].to_numpy(), final.r.to_numpy(),
                final[["vx", "vy"]].to_numpy(), final.cell.to_numpy(int), bonds[["i", "j"]].to_numpy(int),
                bonds.state.to_numpy(int), bonds.joint.to_numpy(int))
    import json
    t = json.loads((run_dir / "done.json").read_text())["simulated_time"]
    return write_pvd(run_dir / "frames.pvd", [(t, "frames/final.vtu")])


def dynamic_frames(run_dir, model) -> Path:
    """frames_raw/*.csv of a dynamic bar run of `model` (rockdyn.model.Model) -> frames/fNNN.vtu and frames.pvd
    (velocity, cell, fragment, bonds)."""
    import pandas as pd

    run_dir = Path(run_dir)
    index = pd.read_csv(run_dir / "frames_raw" / "index.csv")
    (run_dir / "frames").mkdir(exist_ok=True)
    bonds = model.bonds.pairs.astype(int)
    joint = model.bonds.joint.astype(int)
    listed = []
    for t, k in zip(index.time, index.frame.astype(int)):
        tag = f"f{k:03d}"
        p = pd.read_csv(run_dir / "frames_raw" / f"{tag}.csv")
        intact = pd.read_csv(run_dir / "frames_raw" / f"{tag}-bonds.csv").intact.to_numpy(int)
        write_frame(run_dir / "frames" / f"{tag}.vtu", p[["x", "y"]].to_numpy(), model.particles.radius,
                    p[["vx", "vy"]].to_numpy(), model.particles.cell.astype(int), bonds, 1 - intact, joint)
        listed.append((float(t), f"frames/{tag}.vtu"))
    return write_pvd(run_dir / "frames.pvd", listed)
