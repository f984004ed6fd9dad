"""Metrics of a 2D dynamic bar: wave speed between two gauges (cross-correlation, checked against
first-arrival picking), amplitude decay and damping ratio; for a free end, fragments and spall."""
import math

import numpy as np
import pandas as pd
from scipy import signal


def lag(t, a, b) -> float:
    """Delay (s) of b behind a from the peak of their cross-correlation, refined by a parabola."""
    dt = float(np.median(np.diff(t)))
    c = signal.correlate(b - b.mean(), a - a.mean(), mode="full")
    k = int(np.argmax(c))
    if 0 < k < c.size - 1:
        den = c[k - 1] - 2 * c[k] + c[k + 1]
        shift = 0.5 * (c[k - 1] - c[k + 1]) / den if den else 0.0
    else:
        shift = 0.0
    return (k - (a.size - 1) + shift) * dt


def first_arrival(t, v, fraction: float = 0.1) -> float:
    """First time |v| exceeds `fraction` of its peak, interpolated between samples (s)."""
    v = np.abs(v)
    level = fraction * v.max()
    k = int(np.argmax(v > level))
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - v[k - 1]) / (v[k] - v[k - 1]) * (t[k] - t[k - 1]))


def tail(t, v, frequency: float) -> float:
    """The most negative velocity within one period after the pulse has passed the gauge (from its first
    arrival + 1/f), over the gauge's peak: a clean pulse has none; for a P pulse it is tension behind it."""
    start = first_arrival(t, v, 0.02) + 1.0 / frequency
    after = (t >= start) & (t <= start + 1.0 / frequency)
    return float(np.min(v[after]) / np.max(v)) if np.any(after) else float("nan")


def metrics(run_dir, params, hist: pd.DataFrame) -> dict:
    case = params["case"]
    wave, right_end, positions = case["input"]["wave"], case["bar"]["right_end"], case["bar"]["gauges"]
    comp = "vx" if wave == "P" else "vy"
    t = hist["t"].to_numpy()
    names = sorted(positions, key=lambda g: positions[g])
    near, far = names[0], names[-1]
    distance = positions[far] - positions[near]
    f = params["case"]["input"]["frequency"]
    a, b = hist[f"{near}_{comp}"].to_numpy(), hist[f"{far}_{comp}"].to_numpy()
    tails = {"tail_near": tail(t, a, f), "tail_far": tail(t, b, f)}
    if right_end == "free":    # keep only the incident pulse at the far gauge, before the reflection returns
        t_end = first_arrival(t, b) + 1.0 / f
        cut = t <= t_end
        a, b, t = a[cut], b[cut], t[cut]
    delay = lag(t, a, b)
    fa = first_arrival(t, b) - first_arrival(t, a)
    speed = distance / delay
    amp_near, amp_far = float(np.max(np.abs(a))), float(np.max(np.abs(b)))
    omega = 2 * math.pi * f
    damping = speed * math.log(amp_near / amp_far) / (omega * distance) if amp_far > 0 else float("nan")
    m = {"wave": wave, "frequency": f, "gauge_distance": distance, "delay": delay, "wave_speed": speed,
         "wave_speed_first_arrival": distance / fa if fa > 0 else float("nan"),
         "amplitude_near": amp_near, "amplitude_far": amp_far, "damping_ratio": damping,
         "ppv": params["case"]["input"]["ppv"], **tails}
    if right_end == "free":
        m.update(spall(run_dir, params, hist))
    return m


def spall(run_dir, params, hist) -> dict:
    """Fragments (connected components over intact bonds) and the ejected part at the free end."""
    from ..frames import fragments

    final = pd.read_csv(f"{run_dir}/final.csv")
    bonds = pd.read_csv(f"{run_dir}/bonds.csv")
    n = len(final)
    frag = fragments(n, bonds[["i", "j"]].to_numpy(int), bonds.state.to_numpy() == 0)
    mass = final["mass"].to_numpy()
    vx = final["vx"].to_numpy()
    x0 = params["model"].particles.positions[:, 0]
    length = params["case"]["sample"]["width"]
    ppv = params["case"]["input"]["ppv"]
    rows = []
    for k in range(frag.max() + 1):
        sel = frag == k
        mk = mass[sel].sum()
        v = float(np.dot(mass[sel], vx[sel]) / mk)
        rows.append({"fragment": k, "particles": int(sel.sum()), "mass": float(mk), "velocity": v,
                     "kinetic_energy": 0.5 * float(np.dot(mass[sel], vx[sel] ** 2)),
                     "depth": float(length - np.dot(mass[sel], x0[sel]) / mk),
                     "depth_max": float(length - x0[sel].min())})
    table = pd.DataFrame(rows)
    main = int(frag[np.argmin(x0)])                     # the fragment holding the loaded end
    # 1D theory, joints of no tensile strength: the net stress turns tensile over the whole depth lambda/2 when
    # the peak reaches the free surface, and a slab at depth d leaves with PPV (1 + cos 2 pi d / lambda)
    wavelength = params["network_static"]["cp"] / params["case"]["input"]["frequency"]
    depth = length - x0
    theory = np.where(depth < wavelength / 2, ppv * (1 + np.cos(2 * np.pi * depth / wavelength)), 0.0)
    table["theory_velocity"] = _mass_mean(frag, mass, theory)[table.fragment]
    table["ejected"] = table.fragment.isin(_ejected(table, "velocity", main, ppv))
    theory_ejected = table[table.fragment.isin(_ejected(table, "theory_velocity", main, ppv))]
    near = table[(table.fragment != main) & (table.depth < wavelength)]
    profile = ejection_profile(frag, depth, mass, near.fragment.to_numpy(), near.velocity.to_numpy(), ppv, wavelength / 2)
    table.to_csv(f"{run_dir}/fragments.csv", index=False)
    ej = table[table.ejected]
    return {"fragments": int(len(table)), "ejected_fragments": int(len(ej)),
            "ejected_length": float(ej.depth_max.max()) if len(ej) else 0.0,
            "half_wavelength": 0.5 * wavelength,
            # the theory's velocities on these very fragments, judged the same way: lambda/2 as whole cells
            "theory_ejected_length": float(theory_ejected.depth_max.max()) if len(theory_ejected) else 0.0,
            **profile,
            "ejected_mass": float(ej.mass.sum()),
            "peak_ejection_velocity": float(ej.velocity.max()) if len(ej) else 0.0,
            "free_end_peak_velocity": float(hist["end_vx"].max()),
            # the velocity scatter of the fragments deeper than one wavelength, which the theory leaves at rest
            "deep_velocity_rms": float(np.sqrt(np.mean(table.velocity[table.depth > wavelength] ** 2)))
            if np.any(table.depth > wavelength) else float("nan")}


def ejection_profile(frag, depth, mass, fragments, velocities, ppv: float, half_wavelength: float) -> dict:
    """Where the ejection velocity reaches zero: the 1D theory's profile A (1 + cos(pi d / D)) for d < D, 0 beyond,
    averaged over each fragment's particles (depth d from the free end, m) and fitted to the `velocities` (m/s) of
    `fragments` (mass-weighted least squares). Returns D (m) and A (m/s); the theory has D = lambda/2, A = PPV.

    A velocity threshold cannot measure lambda/2: on the continuous theory, 5 % of the PPV is reached at 0.90 lambda/2,
    and on cell-sized fragments it jumps by whole cells with the velocity scatter of the fragments near lambda/2."""
    from scipy.optimize import least_squares

    if len(fragments) < 2:
        return {"ejection_depth": float("nan"), "ejection_amplitude": float("nan")}
    weight = np.sqrt(np.bincount(frag, mass)[fragments])

    def residual(p):
        a, d = p
        model = _mass_mean(frag, mass, np.where(depth < d, a * (1 + np.cos(np.pi * depth / d)), 0.0))[fragments]
        return (model - velocities) * weight

    fit = least_squares(residual, [ppv, half_wavelength], bounds=([0.0, 1e-3 * half_wavelength], [np.inf, np.inf]))
    return {"ejection_depth": float(fit.x[1]), "ejection_amplitude": float(fit.x[0])}


def _mass_mean(frag, mass, values):
    """Mass-weighted mean of the particles' `values` over each fragment (indexed by fragment id)."""
    return np.bincount(frag, mass * values) / np.bincount(frag, mass)


def _ejected(table, column: str, main: int, ppv: float) -> list:
    """Ejected fragments by `column` (m/s): from the free end inwards, every fragment that moves away from the bar
    faster than 5 % of the PPV, up to the first that does not (joints opened elsewhere, e.g. by the coda, eject
    nothing)."""
    out = []
    for _, row in table.sort_values("depth").iterrows():
        if row.fragment == main or row[column] <= table[column][main] + 0.05 * ppv:
            break
        out.append(int(row.fragment))
    return out
