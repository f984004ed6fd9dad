"""Helpers shared by rockdyn's YADE scripts. Runs inside YADE's Python: yade, numpy, stdlib only.

The run directory holds params.json (read here), the case script, this file, histories and,
written last, done.json. A run that dies leaves no done.json, so it never looks complete.
"""
import json
import math
import os
import sys
import time

from yade import O
import yade.config

START = time.time()


def run_dir():
    """The run directory: argv[1] if given, else the current directory."""
    return os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.getcwd()


def load_params():
    with open(os.path.join(run_dir(), "params.json")) as fh:
        return json.load(fh)


def write_atomic(name, text):
    """Write a file in the run directory via a temporary name, so it is whole or absent."""
    path = os.path.join(run_dir(), name)
    with open(path + ".part", "w") as fh:
        fh.write(text)
    os.replace(path + ".part", path)


def save_table(name, columns):
    """Save equal-length columns {name: list} as CSV with a header line."""
    keys = list(columns)
    n = len(columns[keys[0]]) if keys else 0
    lines = [",".join(keys)]
    for r in range(n):
        lines.append(",".join(repr(float(columns[k][r])) for k in keys))
    write_atomic(name, "\n".join(lines) + "\n")


class Progress:
    """Prints iteration, simulated time, percent and ETA every `period` seconds of wall time."""

    def __init__(self, total_steps, period=5.0):
        self.total = max(1, int(total_steps))
        self.period = period
        self.last = 0.0
        self.first_iter = O.iter

    def __call__(self):
        now = time.time()
        if now - self.last < self.period and O.iter < self.total:
            return
        self.last = now
        done = max(0, O.iter - self.first_iter)
        frac = min(1.0, done / self.total)
        wall = now - START
        eta = wall * (1 - frac) / frac if frac > 0 else float("nan")
        print("rockdyn-progress iter=%d time=%.6g s done=%.1f%% eta=%.0f s" % (O.iter, O.time, 100 * frac, eta), flush=True)


def check_finite(values, what):
    """Stop the run (no done.json) when a recorded value is NaN or infinite: a numerical blow-up."""
    for v in values:
        if not math.isfinite(v):
            raise RuntimeError("numerical blow-up: %s is %r at iter %d, time %g s" % (what, v, O.iter, O.time))


class EnergyGuard:
    """Stop the run (no done.json) when the kinetic energy grows without input: once the input is over
    (time > input_end, s) the energy of an undamped or viscous-bounded body can only stay or fall, so
    more than `factor` times the largest energy seen while the input lasted is a numerical blow-up."""

    def __init__(self, input_end, factor=10.0):
        self.input_end, self.factor, self.peak = input_end, factor, 0.0

    def __call__(self, ke):
        if O.time <= self.input_end:
            self.peak = max(self.peak, ke)
        elif self.peak > 0 and ke > self.factor * self.peak:
            raise RuntimeError("numerical blow-up: kinetic energy %.4g J at time %g s is %.1f times its peak while the "
                               "input lasted (%.4g J), with no input since %g s" % (ke, O.time, ke / self.peak, self.peak, self.input_end))


def finish(extra=None):
    """Write done.json last: YADE version, steps, simulated time, wall time."""
    info = {"yade_version": yade.config.version, "steps": O.iter, "simulated_time": O.time,
            "wall_time": time.time() - START, "threads": int(os.environ.get("OMP_NUM_THREADS", "0") or 0)}
    info.update(extra or {})
    write_atomic("done.json", json.dumps(info, indent=2))
    print("rockdyn-done steps=%d time=%.6g s wall=%.2f s" % (O.iter, O.time, info["wall_time"]), flush=True)


def bond_sample(B, skip=()):
    """Make the bonds of a bonded-particle sample in one step at a tiny time step, then set each
    bond's stiffness and strengths (B: lists i, j, kn, ks, tensile, cohesion, tan_friction).

    Needs labelled engines ip2 (setCohesionNow=True), ig2 and aabb with equal, enlarged detection
    factors; pairs that touched but are not in B are erased; bonds start force-free (unp = pen).
    Resets the factors to 1 and returns the number of bonds made.
    """
    import builtins
    index = {(i, j): k for k, (i, j) in enumerate(zip(B["i"], B["j"]))}
    O.dt = 1e-12
    O.step()
    made = 0
    for inter in O.interactions:
        if inter.id1 in skip or inter.id2 in skip:
            continue
        k = index.get((min(inter.id1, inter.id2), max(inter.id1, inter.id2)))
        if k is None:                  # a neighbour pair beyond the bond gap: no bond
            O.interactions.erase(inter.id1, inter.id2)
            continue
        ph = inter.phys
        ph.kn, ph.ks = B["kn"][k], B["ks"][k]
        ph.normalAdhesion, ph.shearAdhesion = B["tensile"][k], B["cohesion"][k]
        ph.tangensOfFrictionAngle = B["tan_friction"][k]
        ph.fragile = True              # brittle: cohesion and tension lost at strength, friction kept
        ph.unpMax = -1.0               # no limit on plastic normal displacement
        ph.unp = inter.geom.penetrationDepth
        made += 1
    if made != len(B["i"]):
        raise RuntimeError("made %d bonds, expected %d (raise the detection factor)" % (made, len(B["i"])))
    builtins.ip2.setCohesionNow = False
    builtins.ig2.interactionDetectionFactor = 1.0
    builtins.aabb.aabbEnlargeFactor = 1.0
    return made
