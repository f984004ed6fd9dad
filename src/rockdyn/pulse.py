"""The single input pulse (paper Eq. 10) and the wave-transmission adequacy check (Eqs 1-2)."""
import numpy as np

from .errors import AdequacyError
from .metricdoc import Metric

ADEQUACY = {            # the record `adequacy` returns, stored in metrics.json as "adequacy"
    "spacing": Metric("m", "element size checked: the lattice spacing, or a 2D sample's particle diameter"),
    "f_max": Metric("Hz", "highest significant frequency of the input: its amplitude spectrum above "
                          "run.spectrum_threshold of its peak"),
    "min_wavelength": Metric("m", "shortest significant wavelength, the slowest wave speed checked over f_max"),
    "spacing_needed": Metric("m", "the largest spacing Eq. 1 allows, min_wavelength / 10"),
    "adequate": Metric("", "true when spacing <= spacing_needed"),
    "override": Metric("", "true when the run went ahead too coarse (run.allow_coarse)"),
}


def velocity(t, ppv: float, frequency: float):
    """v(t) = 0.5 PPV (1 - cos 2 pi f t) for 0 <= t <= 1/f, else 0 (m/s)."""
    t = np.asarray(t, dtype=float)
    v = 0.5 * ppv * (1.0 - np.cos(2 * np.pi * frequency * t))
    return np.where((t >= 0) & (t <= 1.0 / frequency), v, 0.0)


def wave_velocity(t, ppv: float, frequency: float, cycles: int = 0):
    """The input of a plane wave (m/s): Eq. 10's single pulse (cycles = 0) or `cycles` sine cycles
    PPV sin 2 pi f t over cycles / f, else 0."""
    if cycles == 0:
        return velocity(t, ppv, frequency)
    t = np.asarray(t, dtype=float)
    return np.where((t >= 0) & (t <= cycles / frequency), ppv * np.sin(2 * np.pi * frequency * t), 0.0)


def highest_frequency(frequency: float, threshold: float = 0.01, cycles: int = 0) -> float:
    """Highest significant frequency (Hz) of the pulse (or of `cycles` sine cycles, wave_velocity): the last
    frequency at which its amplitude spectrum exceeds ``threshold`` times its peak (computed numerically)."""
    period = 1.0 / frequency
    n = 4096 * max(1, cycles)
    dt = period / 256
    t = np.arange(n * 16) * dt
    spectrum = np.abs(np.fft.rfft(wave_velocity(t, 1.0, frequency, cycles)))
    freqs = np.fft.rfftfreq(t.size, dt)
    above = np.nonzero(spectrum > threshold * spectrum.max())[0]
    return float(freqs[above[-1]])


def adequacy(spacing: float, wave_speed: float, frequency: float, threshold: float = 0.01,
             allow_coarse: bool = False, cycles: int = 0, field: str = "bar.spacing") -> dict:
    """Check spacing <= lambda/10 at the highest significant frequency (Eq. 1, Kuhlemeyer & Lysmer 1973).

    Raises AdequacyError naming the spacing needed unless ``allow_coarse``; returns the record
    stored in metrics.json.
    """
    f_max = highest_frequency(frequency, threshold, cycles)
    wavelength = wave_speed / f_max
    needed = wavelength / 10
    ok = spacing <= needed * (1 + 1e-9)
    record = {"spacing": spacing, "f_max": f_max, "min_wavelength": wavelength,
              "spacing_needed": needed, "adequate": bool(ok), "override": bool(allow_coarse and not ok)}
    if not ok and not allow_coarse:
        raise AdequacyError(
            field,
            f"{spacing:g} m is too coarse for the input: its spectrum reaches {f_max:.0f} Hz "
            f"(> {threshold:g} of peak), wavelength {wavelength:.3g} m at C = {wave_speed:.0f} m/s, "
            f"so Eq. 1 needs spacing <= {needed:.3g} m (or set run.allow_coarse = true)")
    return record


def force_table(frequency: float, ppv: float, force_per_velocity: float, points: int = 401):
    """Times (s) and forces (N) for YADE's InterpolatingDirectedForceEngine: F(t) = c v(t) over the
    pulse (c = 2 Z A for a stress input across a viscous boundary, Eq. 7), then zero: the engine
    holds its last value after the table ends."""
    t = np.linspace(0.0, 1.0 / frequency, points)
    force = force_per_velocity * velocity(t, ppv, frequency)
    return np.append(t, 1.0 / frequency * (1 + 1e-6)), np.append(force, 0.0)
