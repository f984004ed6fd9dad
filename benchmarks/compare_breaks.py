"""Compare the break records of two static runs of the same case (e.g. before and after a change of static2d.py).

  python benchmarks/compare_breaks.py RUN_A RUN_B
Prints: bonds whose state (0 intact, 1 tension, 2 shear) or break time differ (bonds.csv), the largest difference
of each histories.csv column (rows matched by index), and every metrics.json number that moved.
"""
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd


def flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flat(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


def main(a, b):
    a, b = Path(a), Path(b)
    ba, bb = pd.read_csv(a / "bonds.csv"), pd.read_csv(b / "bonds.csv")
    if not (ba[["i", "j"]].to_numpy() == bb[["i", "j"]].to_numpy()).all():
        raise SystemExit("the runs have different bonds: not the same sample")
    state = ba.state.to_numpy() != bb.state.to_numpy()
    both = (ba.state.to_numpy() > 0) & (bb.state.to_numpy() > 0)
    time = both & (ba.time.to_numpy() != bb.time.to_numpy())
    print(f"bonds {len(ba)}: broken A {int((ba.state > 0).sum())} (tension {int((ba.state == 1).sum())}, shear {int((ba.state == 2).sum())}), "
          f"B {int((bb.state > 0).sum())} (tension {int((bb.state == 1).sum())}, shear {int((bb.state == 2).sum())})")
    moves = pd.crosstab(ba.state[state], bb.state[state]).to_dict() if state.any() else {}
    print(f"  state differs: {int(state.sum())} {moves}; broken in both with a different time: {int(time.sum())}")
    ha, hb = pd.read_csv(a / "histories.csv"), pd.read_csv(b / "histories.csv")
    n = min(len(ha), len(hb))
    print(f"histories: rows A {len(ha)}, B {len(hb)}")
    for c in ha.columns:
        d = np.abs(ha[c].to_numpy()[:n] - hb[c].to_numpy()[:n])
        scale = np.abs(ha[c].to_numpy()[:n]).max() or 1.0
        if d.max() > 0:
            print(f"  {c:16s} max |A-B| {d.max():.4g} (relative to max |A| {d.max() / scale:.3g}), rows differing {int((d > 0).sum())}")
    ma, mb = flat(json.loads((a / "metrics.json").read_text())), flat(json.loads((b / "metrics.json").read_text()))
    skip = ("wall_time", "run_dir", "started", "finished")
    for k in sorted(set(ma) | set(mb)):
        va, vb = ma.get(k), mb.get(k)
        if any(s in k for s in skip) or va == vb:
            continue
        print(f"  metric {k}: {va!r} -> {vb!r}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
