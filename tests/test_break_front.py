"""rockdyn.analysis.drift.break_front: where a drift's dynamic breaks lie as they happen (issue 22, sec. 2's flag).

Reference: constructed break sets whose answer is known by construction, a front moving out from the opening at a
set speed, and breaks spread over the domain from the start. Exact comparisons (the function sorts and counts).
"""
import numpy as np

from rockdyn.analysis.drift import FRONT_BINS, break_front

BOUND = 3.0      # m: a break farther than this from the outline is nearer the boundary than the opening


def _front(time, depth, mask=None):
    mask = np.ones(len(time), bool) if mask is None else mask
    return break_front(np.asarray(time, float), np.asarray(depth, float), np.asarray(depth) < BOUND, mask)


def test_a_front_from_the_opening_reaches_the_far_field_last():
    rng = np.random.default_rng(4)
    time = rng.permutation(np.linspace(0.01, 0.05, 800))            # s, shuffled: the function orders them
    depth = 100.0 * (time - 0.01)                                    # a front at 100 m/s from the wall: 0 -> 4 m
    f = _front(time, depth)
    assert len(f["time"]) == len(f["depth_median"]) == len(f["far_field_share"]) == FRONT_BINS
    assert f["time"] == sorted(f["time"]) and f["time"][-1] == time.max()
    assert f["far_field_share"][:5] == [0.0] * 5 and f["far_field_share"][-1] == 1.0
    near = [d for d in f["depth_median"] if d is not None]
    assert near == sorted(near) and near[0] < 0.3 and f["depth_median"][-1] is None


def test_a_wave_breaking_the_far_field_breaks_it_from_the_first_eighth():
    rng = np.random.default_rng(5)
    time = rng.uniform(0.0, 0.02, 800)
    depth = rng.uniform(0.0, 6.0, 800)                               # half the breaks beyond BOUND, at any time
    f = _front(time, depth)
    assert min(f["far_field_share"]) > 0.3 and max(f["far_field_share"]) < 0.7


def test_only_the_masked_breaks_count_and_too_few_give_empty_lists():
    time, depth = np.linspace(0.0, 1.0, 20), np.linspace(0.0, 6.0, 20)
    mask = np.zeros(20, bool)
    mask[:FRONT_BINS - 1] = True
    assert _front(time, depth, mask) == {"time": [], "depth_median": [], "far_field_share": []}
    mask[:10] = True                                                  # depths 0 .. 2.8 m: none far
    f = _front(time, depth, mask)
    assert f["time"][-1] == time[9] and f["far_field_share"] == [0.0] * FRONT_BINS
