"""The independent 1D lattice solver: lumped masses on springs, explicit central differences.

It reads the same case file as the YADE path and nothing else of it: its own material
resolution, its own lattice, its own time step (exact highest eigenfrequency of the chain),
its own integrator and its own read-out of peaks. Supported: viscous (Lysmer) ends, stress
input across a viscous boundary (Eq. 7), material interfaces, one spring joint (elastic,
brittle or perfectly plastic in tension and shear; inclined joints elastic only), free ends.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.linalg import eigvalsh_tridiagonal
from scipy.ndimage import gaussian_filter1d

from ..errors import AdequacyError, ConfigError
from ..references import paper
from . import analytic


@dataclass
class CheckResult:
    """Histories (every time step) and metrics of one checker run."""
    histories: pd.DataFrame
    metrics: dict


def _material(spec) -> dict:
    values = paper()["materials"][spec] if isinstance(spec, str) else spec
    rho = float(values["density"])
    if "young" in values:
        e, nu = float(values["young"]), float(values["poisson"])
        m, g = analytic.constrained_modulus(e, nu), e / (2 * (1 + nu))
    else:
        m, g = values["bulk"] + 4 * values["shear"] / 3, values["shear"]
    return {"rho": rho, "M": m, "G": g}


def _joint(jp) -> dict:
    values = {} if jp["properties"] == "none" else dict(paper()["joints"][jp["properties"]])
    for key in ("kn", "ks", "tensile_strength", "cohesion", "friction_angle"):
        if jp.get(key) is not None:
            values[key] = jp[key]
    return values


def run(case) -> CheckResult:
    """Run a wave1d case on the lattice; return histories and metrics (SI, compression positive)."""
    p = case.params
    bar, inp, run_p = p["bar"], p["input"], p["run"]
    s_wave = bar["wave"] == "S"
    dx, area = bar["spacing"], bar["area"]

    # per-spring material, modulus in the free direction, wave speed
    rho, mod = [], []
    for seg in bar["segments"]:
        mat = _material(seg["material"])
        n = int(round(seg["length"] / dx))
        rho += [mat["rho"]] * n
        mod += [mat["G"] if s_wave else mat["M"]] * n
    rho, mod = np.array(rho), np.array(mod)
    speed = np.sqrt(mod / rho)
    imp = rho * speed
    ns = rho.size
    k = mod * area / dx
    mass = np.zeros(ns + 1)
    mass[:-1] += 0.5 * rho * area * dx
    mass[1:] += 0.5 * rho * area * dx

    joint = None
    if p["joint"] is not None:
        jp, jv = p["joint"], _joint(p["joint"])
        j = int(jp["position"] // dx)
        finite = math.isfinite(jv["tensile_strength"]) or math.isfinite(jv["cohesion"])
        if jp["angle"] != 0 and finite:
            raise ConfigError("joint.angle", "the checker models inclined joints as elastic only (strengths must be inf)")
        kj = analytic.inclined_joint_stiffness(jv["kn"], jv["ks"], jp["angle"], bar["wave"]) * area
        k[j] = 1.0 / (1.0 / k[j] + 1.0 / kj)
        a_joint = area / math.cos(math.radians(jp["angle"]))
        c, s = math.cos(math.radians(jp["angle"])), math.sin(math.radians(jp["angle"]))
        # share of the spring force that is normal traction on the joint plane (P): kn c^2/(kn c^2 + ks s^2)
        share = jv["kn"] * c * c / (jv["kn"] * c * c + jv["ks"] * s * s) if not s_wave else 1.0
        joint = {"spring": j, "tension_cap": jv["tensile_strength"] * a_joint, "traction_share": share,
                 "shear_cap": jv["cohesion"] * a_joint, "brittle": jp["behaviour"] == "brittle",
                 "area": a_joint}

    # source: F = 2 Z A v(t) across the left viscous boundary
    c0, z0 = speed[0], imp[0]
    ppv = inp["ppv"] if inp["ppv"] is not None else (c0 * inp["strain"] if inp["strain"] is not None else inp["stress"] / z0)
    sign = -1.0 if (not s_wave and inp["polarity"] == "tension") else 1.0
    f = inp["frequency"]
    adequacy = _adequacy(dx, float(speed.min()), f, run_p, "bar.spacing")

    damp = np.zeros(ns + 1)
    damp[0] = z0 * area
    if bar["right_end"] == "viscous":
        damp[-1] = imp[-1] * area

    # time step from the exact largest eigenvalue of M^-1 K (symmetrised tridiagonal)
    diag = np.zeros(ns + 1)
    diag[:-1] += k
    diag[1:] += k
    lam = eigvalsh_tridiagonal(diag / mass, -k / np.sqrt(mass[:-1] * mass[1:]), select="i",
                               select_range=(ns, ns))[0]
    dt_critical = 2.0 / math.sqrt(lam)
    dt = run_p["dt_safety"] * dt_critical
    steps = int(math.ceil(run_p["duration"] / dt))

    gauges = {g: (int(round(x / dx)), min(int(x // dx), ns - 1)) for g, x in p["gauges"].items()}
    u = np.zeros(ns + 1)
    v = np.zeros(ns + 1)
    fs_joint = 0.0                 # joint spring force (history dependent when capped)
    broken = False
    rec = {"t": np.empty(steps)}
    for g in gauges:
        for q in ("v", "strain", "stress"):
            rec[f"{g}_{q}"] = np.empty(steps)
    rec["joint_force"] = np.empty(steps)
    rec["joint_broken"] = np.empty(steps)
    rec["end_v"] = np.empty(steps)
    rec["block_v"] = np.empty(steps)
    block = slice(joint["spring"] + 1, None) if joint else slice(ns, None)
    block_mass = mass[block].sum()
    t = 0.0
    for n in range(steps):
        stretch = u[:-1] - u[1:]                 # compression positive
        force = k * stretch
        if joint is not None:
            jj = joint["spring"]
            if s_wave:   # shear spring, incremental and capped
                fs_joint = 0.0 if broken else fs_joint + k[jj] * (dt * (v[jj] - v[jj + 1]) if n else 0.0)
                if not broken and abs(fs_joint) > joint["shear_cap"]:
                    if joint["brittle"]:
                        broken, fs_joint = True, 0.0
                    else:
                        fs_joint = math.copysign(joint["shear_cap"], fs_joint)
                force[jj] = fs_joint
            else:        # normal spring: tension capped or broken, compression always carried
                fn = force[jj]
                if broken:
                    fn = max(fn, 0.0)
                elif -fn > joint["tension_cap"]:
                    if joint["brittle"]:
                        broken, fn = True, max(fn, 0.0)
                    else:
                        fn = -joint["tension_cap"]
                force[jj] = fn
        total = np.zeros(ns + 1)
        total[:-1] -= force
        total[1:] += force
        total -= damp * v
        if t <= 1.0 / f:
            total[0] += sign * 2.0 * z0 * area * 0.5 * ppv * (1 - math.cos(2 * math.pi * f * t))
        v += dt * total / mass
        u += dt * v
        t += dt
        rec["t"][n] = t
        for g, (node, spring) in gauges.items():
            rec[f"{g}_v"][n] = v[node]
            rec[f"{g}_strain"][n] = (u[spring] - u[spring + 1]) / dx
            rec[f"{g}_stress"][n] = force[spring] / area
        rec["joint_force"][n] = force[joint["spring"]] if joint else 0.0
        rec["joint_broken"][n] = float(broken)
        rec["end_v"][n] = v[-1]
        rec["block_v"][n] = np.dot(mass[block], v[block]) / block_mass
    hist = pd.DataFrame(rec)
    info = {"dt": dt, "dt_critical": dt_critical, "steps": steps, "ppv": ppv, "speed": speed, "dx": dx, "u": u,
            "joint": joint, "broken": broken, "frequency": f, "block_mass": block_mass, "adequacy": adequacy}
    return CheckResult(hist, _metrics(p, hist, info))


def _adequacy(spacing: float, speed: float, frequency: float, run_p: dict, field: str) -> dict:
    """The checker's own Eq. 1 check (closed-form spectrum of the pulse): refuse a coarse lattice unless
    run.allow_coarse, as the YADE path does; the record goes into metrics.json."""
    rec = analytic.adequacy(spacing, speed, frequency, run_p["spectrum_threshold"])
    rec["override"] = bool(run_p["allow_coarse"] and not rec["adequate"])
    if not rec["adequate"] and not run_p["allow_coarse"]:
        raise AdequacyError(field, f"{spacing:g} m is too coarse for the input (Eq. 1): its spectrum reaches "
                                   f"{rec['f_max']:.0f} Hz, wavelength {rec['min_wavelength']:.3g} m at C = {speed:.0f} m/s, "
                                   f"so spacing <= {rec['spacing_needed']:.3g} m is needed (or set run.allow_coarse = true)")
    return rec


def _arrival(speed, dx, x):
    """Travel time (s) from the left end to x, summing spring by spring."""
    full = int(x // dx)
    return float(np.sum(dx / speed[:full]) + (x - full * dx) / speed[min(full, speed.size - 1)])


def _metrics(p, hist, info) -> dict:
    speed, dx, f = info["speed"], info["dx"], info["frequency"]
    period = 1.0 / f
    t = hist["t"].to_numpy()
    xi, xt = p["gauges"]["incident"], p["gauges"]["transmitted"]
    length = speed.size * dx
    # where a right-going wave is (partly) reflected
    edges = np.cumsum([s["length"] for s in p["bar"]["segments"]])[:-1].tolist()
    mirrors = edges + ([p["joint"]["position"]] if p["joint"] else []) + ([length] if p["bar"]["right_end"] == "free" else [])
    mirrors = sorted(mirrors)

    def back(x_gauge):
        ahead = [r for r in mirrors if r > x_gauge]
        if not ahead:
            return math.inf
        return _arrival(speed, dx, ahead[0]) + (_arrival(speed, dx, ahead[0]) - _arrival(speed, dx, x_gauge))

    t_i = _arrival(speed, dx, xi)
    t_r = back(xi)
    cut = 0.5 * (t_i + period + t_r) if math.isfinite(t_r) else math.inf
    sel_i = t <= cut
    sel_r = (t > cut) & (t <= t_r + 1.5 * period)
    sel_t = t < back(xt)

    def extreme(y, sel):
        y = np.asarray(y)[sel]
        return float(y[np.argmax(np.abs(y))]) if y.size else 0.0

    m = {"dt": info["dt"], "dt_critical": info["dt_critical"], "dt_safety": p["run"]["dt_safety"], "steps": info["steps"],
         "ppv": info["ppv"], "frequency": f, "wave": p["bar"]["wave"], "particles": speed.size + 1, "bonds": speed.size,
         "adequacy": info["adequacy"]}
    for q, name in (("strain", "strain"), ("stress", "stress"), ("v", "velocity")):
        m[f"incident_{name}"] = extreme(hist[f"incident_{q}"], sel_i)
        m[f"reflected_{name}"] = extreme(hist[f"incident_{q}"], sel_r)
        m[f"transmitted_{name}"] = extreme(hist[f"transmitted_{q}"], sel_t)
        m[f"transmission_{name}"] = m[f"transmitted_{name}"] / m[f"incident_{name}"]
        m[f"reflection_{name}"] = m[f"reflected_{name}"] / m[f"incident_{name}"]
    sigma = np.sqrt(np.log(2)) / (2 * np.pi * 5 * f * float(np.median(np.diff(t))))
    m["transmitted_stress_filtered"] = extreme(gaussian_filter1d(hist["transmitted_stress"].to_numpy(), sigma, mode="nearest"), sel_t)
    m["end_velocity"] = extreme(hist["end_v"], np.ones(t.size, bool))
    joint = info["joint"]
    if joint is not None:
        broken_at = np.nonzero(hist["joint_broken"].to_numpy() > 0.5)[0]
        intact = np.arange(t.size) < (broken_at[0] if broken_at.size else t.size)
        jf = hist["joint_force"].to_numpy() * joint["traction_share"] / p["bar"]["area"]
        m["joint_broken"] = bool(broken_at.size)
        m["tensile_strength_used"] = float(_joint(p["joint"])["tensile_strength"])
        m["joint_area"] = joint["area"]
        m["failure_time"] = float(t[broken_at[0]]) if broken_at.size else None
        if p["bar"]["wave"] == "S":
            m["joint_peak_shear_stress"] = float(np.abs(jf[intact]).max())
        else:
            m["joint_peak_tension"] = float(max(0.0, -jf[intact].min()))
            m["joint_peak_compression"] = float(max(0.0, jf[intact].max()))
            m["joint_peak_shear_stress"] = 0.0            # a P wave along the chain loads no shear
        if broken_at.size:
            before = jf[broken_at[0] - 1]
            m["failure_stress_normal"] = float(-before) if p["bar"]["wave"] == "P" else 0.0
            m["failure_stress_shear"] = float(abs(before)) if p["bar"]["wave"] == "S" else 0.0
        opening = info["u"][joint["spring"] + 1] - info["u"][joint["spring"]]
        m["joint_final_opening"] = float(opening)
        m["split_at_joint"] = bool(info["broken"] and opening > 0)
        if p["bar"]["right_end"] == "free":     # the ejecting block (Sec. 5.4)
            bv = hist["block_v"].to_numpy()
            m["block_mass"] = float(info["block_mass"])
            m["block_length"] = float(speed.size * dx - p["joint"]["position"])
            m["ejected"] = bool(broken_at.size and bv[-1] > 0)
            m["ejection_velocity"] = float(bv[int(0.9 * bv.size):].mean()) if m["ejected"] else 0.0
            m["free_surface_velocity"] = float(hist["end_v"].max())
            if broken_at.size:
                kf = broken_at[0]
                m["acceleration_at_failure"] = -float((bv[kf - 1] - bv[kf - 2]) / (t[kf - 1] - t[kf - 2]))
                m["block_force_at_failure"] = m["block_mass"] * m["acceleration_at_failure"]
        freqs = np.array([0.25, 0.5, 1.0, 1.5]) * f
        nfft = int(2 ** np.ceil(np.log2(8 * t.size)))
        fr = np.fft.rfftfreq(nfft, float(np.median(np.diff(t))))
        a_in = np.abs(np.fft.rfft(np.where(sel_i, hist["incident_v"], 0.0), nfft))
        a_out = np.abs(np.fft.rfft(np.where(sel_t, hist["transmitted_v"], 0.0), nfft))
        m["spectral_frequencies"] = freqs.tolist()
        m["spectral_transmission"] = (np.interp(freqs, fr, a_out) / np.interp(freqs, fr, a_in)).tolist()
    return m
