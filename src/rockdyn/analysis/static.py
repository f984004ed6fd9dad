"""Metrics of a static test: peak and residual strength, modulus, Poisson's ratio, bond breakage.

Stresses in Pa, tension positive for a tension test and compression positive otherwise.
Moduli are fitted on the loading branch between 10 % and 50 % of the peak deviatoric stress, and
before the first bond breaks where that leaves enough points: in compression the weak joints
start to open in tension well before the peak, and that dilation is not elasticity. A 2D monolayer is
plane strain, so the measured slope is E' = E/(1 - nu^2) and the lateral ratio nu' = nu/(1 - nu);
both the measured (2D) values and the plane-strain E, nu are reported.
"""
import numpy as np


def metrics(hist, bonds, test: str, confinement: float) -> dict:
    sign = -1.0 if test == "tension" else 1.0
    strain = sign * hist["axial_strain"].to_numpy()
    stress = sign * hist["axial_stress"].to_numpy()
    loading = strain > 0
    strain, stress = strain[loading], stress[loading]
    lateral = hist["lateral_strain"].to_numpy()[loading]
    k_peak = int(np.argmax(stress))
    peak = float(stress[k_peak])
    branch = slice(0, k_peak + 1)
    q = stress - confinement                       # deviatoric stress (the confinement is applied first)
    q_peak = float(q[k_peak])
    s_b, e_b, l_b = q[branch], strain[branch], lateral[branch]
    broken = (hist["broken_tension"] + hist["broken_shear"]).to_numpy()[loading][branch]
    sel = (s_b >= 0.1 * q_peak) & (s_b <= 0.5 * q_peak)
    intact = sel & (broken == 0)          # elastic constants before the first bond breaks
    window = "10-50 % of peak, before the first broken bond"
    if np.count_nonzero(intact) >= 5:
        sel = intact
    else:
        window = "10-50 % of peak"
        if np.count_nonzero(sel) < 3:
            sel = s_b <= 0.5 * q_peak
    slope = float(np.polyfit(e_b[sel], s_b[sel], 1)[0]) if np.count_nonzero(sel) >= 2 else float("nan")
    lat_slope = float(np.polyfit(e_b[sel], l_b[sel], 1)[0]) if np.count_nonzero(sel) >= 2 else float("nan")
    nu2d = -lat_slope if test == "tension" else lat_slope   # lateral contraction in tension, expansion in compression
    nu = nu2d / (1 + nu2d)
    young = slope * (1 - nu ** 2)
    tail = stress[int(0.9 * stress.size):]
    residual = float(np.mean(tail)) if tail.size else float("nan")
    after = stress[k_peak:]
    drop = float(1 - after.min() / peak) if after.size and peak > 0 else 0.0
    state, joint = bonds["state"].to_numpy(), bonds["joint"].to_numpy().astype(bool)
    return {
        "test": test, "confinement": confinement,
        "peak_stress": peak, "strain_at_peak": float(strain[k_peak]),
        "residual_stress": residual, "drop_after_peak": drop,
        "modulus_2d": slope, "poisson_2d": nu2d, "young": young, "poisson": nu, "elastic_window": window,
        "stress_at_first_break": float(s_b[np.argmax(broken > 0)] + confinement) if np.any(broken > 0) else None,
        "broken_tension_joint": int(np.count_nonzero((state == 1) & joint)),
        "broken_tension_intra": int(np.count_nonzero((state == 1) & ~joint)),
        "broken_shear_joint": int(np.count_nonzero((state == 2) & joint)),
        "broken_shear_intra": int(np.count_nonzero((state == 2) & ~joint)),
        "bonds_joint": int(np.count_nonzero(joint)), "bonds_intra": int(np.count_nonzero(~joint)),
    }
