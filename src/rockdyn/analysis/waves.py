"""Metrics of a 1D wave run (wave1d): incident, reflected and transmitted amplitudes, joint state.

Windows come from the lattice's own travel times: the incident wave at the incident gauge ends
half-way between its tail and the arrival of the first reflection (from the first interface,
joint or free end to the right of the gauge); the transmitted wave is read until a reflection
from beyond the transmitted gauge could return (the whole record behind a viscous end).
Sign convention: compression positive (P); for S, the sense of the incident pulse is positive.
"""
import numpy as np
import pandas as pd

from . import signals

FILTER_FACTOR = 5.0   # low-pass cutoff = 5 f for the filtered transmitted stress


def travel_time(lat: dict, x0: float, x1: float) -> float:
    """Time (s) for the wave to travel from x0 to x1 along the chain (long-wave speeds)."""
    dx = lat["spacing"]
    c = np.asarray(lat["bond_speed"])
    centres = (np.arange(c.size) + 0.5) * dx
    lo, hi = min(x0, x1), max(x0, x1)
    inside = np.clip(np.minimum(centres + dx / 2, hi) - np.maximum(centres - dx / 2, lo), 0, None)
    return float(np.sum(inside / c))


def windows(lat: dict) -> dict:
    """Time windows (s) for incident, reflected and transmitted waves."""
    period = 1.0 / lat["input"]["frequency"]
    xi = lat["gauges"]["incident"]["position"]
    xt = lat["gauges"]["transmitted"]["position"]
    ahead = [r for r in lat["reflectors"] if r > xi]
    t_inc = travel_time(lat, 0.0, xi)
    out = {"incident_arrival": t_inc, "period": period}
    if ahead:
        t_ref = travel_time(lat, 0.0, ahead[0]) + travel_time(lat, xi, ahead[0])
        split = 0.5 * (t_inc + period + t_ref)
        out.update(incident=(0.0, split), reflected=(split, t_ref + 1.5 * period), reflected_arrival=t_ref,
                   separated=bool(t_ref > t_inc + period))
    else:
        out.update(incident=(0.0, t_inc + 1.5 * period), reflected=None, separated=True)
    t_tr = travel_time(lat, 0.0, xt)
    beyond = [r for r in lat["reflectors"] if r > xt]
    t_back = travel_time(lat, 0.0, beyond[0]) + travel_time(lat, xt, beyond[0]) if beyond else np.inf
    out.update(transmitted=(0.0, t_back), transmitted_arrival=t_tr)
    return out


def metrics(lat: dict, hist: pd.DataFrame, bonds: pd.DataFrame | None = None) -> dict:
    """All metrics of one run, SI units, snake_case keys."""
    t = hist["t"].to_numpy()
    w = windows(lat)
    m = {"wave": lat["wave"], "frequency": lat["input"]["frequency"], "ppv": lat["input"]["ppv"],
         "windows_separated": w["separated"]}
    for q in ("strain", "stress", "v"):
        key = {"v": "velocity"}.get(q, q)
        m[f"incident_{key}"] = signals.signed_peak(t, hist[f"incident_{q}"], *w["incident"])
        m[f"reflected_{key}"] = signals.signed_peak(t, hist[f"incident_{q}"], *w["reflected"]) if w["reflected"] else 0.0
        m[f"transmitted_{key}"] = signals.signed_peak(t, hist[f"transmitted_{q}"], *w["transmitted"])
    for key in ("strain", "stress", "velocity"):
        m[f"transmission_{key}"] = m[f"transmitted_{key}"] / m[f"incident_{key}"]
        m[f"reflection_{key}"] = m[f"reflected_{key}"] / m[f"incident_{key}"]
    f = lat["input"]["frequency"]
    filtered = signals.lowpass(t, hist["transmitted_stress"].to_numpy(), FILTER_FACTOR * f)
    m["transmitted_stress_filtered"] = signals.signed_peak(t, filtered, *w["transmitted"])
    m["filter_cutoff"] = FILTER_FACTOR * f
    m["end_velocity"] = signals.signed_peak(t, hist["end_v"])
    if lat["joint"] is not None:
        m.update(_joint_metrics(lat, hist, bonds, w))
    return m


def _joint_metrics(lat, hist, bonds, w):
    t = hist["t"].to_numpy()
    f = lat["input"]["frequency"]
    normal = hist["joint_normal_stress"].to_numpy()
    shear = hist["joint_shear_stress"].to_numpy()
    t_fail = signals.first_time(t, hist["joint_broken"])
    before = t < t_fail if t_fail is not None else np.ones_like(t, dtype=bool)
    out = {
        "joint_broken": t_fail is not None,
        "failure_time": t_fail,
        "joint_peak_compression": float(max(0.0, normal[before].max(initial=0.0))),
        "joint_peak_tension": float(max(0.0, -normal[before].min(initial=0.0))),
        "joint_peak_shear_stress": float(shear[before].max(initial=0.0)),
        "joint_final_opening": float(hist["joint_opening"].to_numpy()[-1]),
        "joint_bond": lat["joint"]["bond"],
        "tensile_strength_used": lat["joint"]["tensile_strength"],
        "joint_bond_span": [lat["joint"]["bond"] * lat["spacing"], (lat["joint"]["bond"] + 1) * lat["spacing"]],
    }
    if t_fail is not None:
        k = np.nonzero(before)[0][-1]   # last sample with the joint intact
        out["failure_stress_normal"] = float(-normal[k])
        out["failure_stress_shear"] = float(shear[k])
    if bonds is not None:
        broken = bonds.index[bonds["intact"] < 0.5].tolist()
        out["broken_bonds"] = [int(b) for b in broken]
        out["split_at_joint"] = bool(broken == [lat["joint"]["bond"]] and out["joint_final_opening"] > 0)
    if lat["right_end"] == "free":                  # a block beyond the joint at a free end (Sec. 5.4)
        out.update(_ejection(lat, hist, t_fail))
    freqs = np.array([0.25, 0.5, 1.0, 1.5]) * f   # the pulse's spectrum vanishes at 2f
    ratio = signals.spectral_ratio(t, hist["transmitted_v"], hist["incident_v"], freqs,
                                   window_out=w["transmitted"], window_in=w["incident"])
    out["spectral_frequencies"] = freqs.tolist()
    out["spectral_transmission"] = ratio.tolist()
    return out


def _ejection(lat, hist, t_fail) -> dict:
    """The block beyond the joint at a free end: ejected or not, its velocity after separation, and the
    deceleration (from its momentum history) that the joint had to supply at failure (Sec. 5.4, Figs 17-20)."""
    t = hist["t"].to_numpy()
    v = hist["block_v"].to_numpy()
    j = lat["joint"]
    out = {"block_mass": j["block_mass"], "block_length": j["block_length"], "joint_area": j["area"],
           "free_surface_velocity": float(hist["end_v"].max())}
    ejected = t_fail is not None and v[-1] > 0
    out["ejected"] = bool(ejected)
    if t_fail is None:
        out.update(ejection_velocity=0.0, acceleration_at_failure=None)
        return out
    k = int(np.searchsorted(t, t_fail))
    lo = max(0, k - 3)
    acc = -float(np.polyfit(t[lo:k], v[lo:k], 1)[0]) if k - lo >= 2 else float("nan")   # deceleration positive
    tail = v[int(0.9 * v.size):]
    out.update(ejection_velocity=float(tail.mean()) if ejected else 0.0, acceleration_at_failure=acc,
               block_force_at_failure=j["block_mass"] * acc)
    return out
