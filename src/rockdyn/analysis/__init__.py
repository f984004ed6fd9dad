"""Reusable metrics computed from recorded histories (peaks, windows, spectra, failure)."""
