"""Signal helpers: signed peaks with sub-sample refinement, spectral ratios, low-pass filtering."""
import numpy as np
from scipy import ndimage


def signed_peak(t, y, t0: float = -np.inf, t1: float = np.inf) -> float:
    """The value of largest magnitude of y within [t0, t1], refined by a parabola through the
    three samples around it (keeps its sign). Returns 0 when the window is empty."""
    t, y = np.asarray(t), np.asarray(y)
    idx = np.nonzero((t >= t0) & (t <= t1))[0]
    if idx.size == 0:
        return 0.0
    k = idx[np.argmax(np.abs(y[idx]))]
    if 0 < k < y.size - 1:
        a, b, c = y[k - 1], y[k], y[k + 1]
        den = a - 2 * b + c
        if den != 0:
            s = 0.5 * (a - c) / den
            if abs(s) <= 1:
                return float(b - 0.25 * (a - c) * s)
    return float(y[k])


def first_time(t, flag) -> float | None:
    """First time at which flag becomes non-zero, or None."""
    idx = np.nonzero(np.asarray(flag) > 0.5)[0]
    return float(np.asarray(t)[idx[0]]) if idx.size else None


def spectral_ratio(t, y_out, y_in, freqs, window_out=(-np.inf, np.inf), window_in=(-np.inf, np.inf)):
    """|Y_out(f)| / |Y_in(f)| at the given frequencies, each signal cut to its window (zero outside)."""
    t = np.asarray(t)
    dt = float(np.median(np.diff(t)))

    def amp(y, w):
        y = np.where((t >= w[0]) & (t <= w[1]), np.asarray(y), 0.0)
        n = int(2 ** np.ceil(np.log2(8 * y.size)))
        spec = np.fft.rfft(y, n)
        f = np.fft.rfftfreq(n, dt)
        return np.interp(freqs, f, np.abs(spec))

    return amp(y_out, window_out) / amp(y_in, window_in)


def lowpass(t, y, cutoff: float):
    """Gaussian low-pass of y with -3 dB at `cutoff` Hz: no overshoot, so a capped pulse stays capped
    (used to remove the chain's own ringing from a transmitted pulse)."""
    t = np.asarray(t)
    fs = 1.0 / float(np.median(np.diff(t)))
    sigma = fs * np.sqrt(np.log(2)) / (2 * np.pi * cutoff)    # samples; |H(fc)| = 1/sqrt(2)
    return ndimage.gaussian_filter1d(np.asarray(y, dtype=float), sigma, mode="nearest")
