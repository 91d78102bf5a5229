"""Deformation spectra (Figs. 13-17): FFT, spectrogram and the energy bands the paper counts.

The paper does not define its "filament deformation" signal; we use the end-to-end shortening
    d(t) = 1 - R(t) / L,
zero for a straight filament whatever its orientation or position, so the spectrum holds the
bending alone (the rotation does not leak into it).

* FFT: one-sided amplitude |rfft(d - mean d)| * 2 / T against frequency (outputs must be evenly
  spaced in time, as a run's are).
* Spectrogram: ``scipy.signal.spectrogram`` of d with SPECTROGRAM_SEGMENT outputs per segment,
  7/8 overlap, a Hann window and the mean of each segment removed.
* Energy bands: the paper's spectrograms show bursts of energy that recur as the filament buckles
  and recovers; "the number of energy bands" and the gaps between them describe how often and how
  regularly. We count them in time: the power of each spectrogram column (summed over the
  frequencies above zero) is compared with BAND_LEVEL times its largest value and with the floor
  BAND_FLOOR (the power of a deformation of rms 1e-3, below which a filament is straight for
  this purpose); each maximal run of columns above both is one band, placed at its power-weighted
  centre time. Band gaps are the times between consecutive centres.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import spectrogram as _spectrogram

SPECTROGRAM_SEGMENT = 32  # outputs per spectrogram segment
BAND_LEVEL = 0.1  # a band's column power is at least this fraction of the largest
BAND_FLOOR = 1.0e-6  # ... and at least this (variance of d, i.e. rms deformation 1e-3)
BAND_LEVELS = (0.05, BAND_LEVEL, 0.2)  # the levels a band count is read at to show how firm it is


def deformation(end_to_end_ratio) -> np.ndarray:
    """d = 1 - R/L from the end-to-end ratio series."""
    return 1.0 - np.asarray(end_to_end_ratio, dtype=np.float64)


def _evenly_sampled(t, signal) -> tuple[float, np.ndarray, np.ndarray]:
    """(sample rate, t, signal), the last sample dropped when it closes a shorter interval.

    A run whose output interval is not a whole number of steps writes its last output at
    t_end, less than one interval after the one before; the spectra need even spacing.
    """
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(signal, dtype=np.float64)
    dt = np.diff(t)
    if dt.size >= 2 and 0 < dt[-1] < dt[-2] * (1 - 1e-6):
        t, x, dt = t[:-1], x[:-1], dt[:-1]
    if t.size < 4 or np.any(dt <= 0) or np.ptp(dt) > 1e-6 * dt.mean() + 1e-12:
        raise ValueError("the spectrum needs at least 4 outputs evenly spaced in time")
    return 1.0 / dt.mean(), t, x


def amplitude_spectrum(t, signal) -> tuple[np.ndarray, np.ndarray]:
    """(frequencies, one-sided amplitudes) of the signal with its mean removed."""
    fs, _, x = _evenly_sampled(t, signal)
    amp = np.abs(np.fft.rfft(x - x.mean())) * 2.0 / x.size
    return np.fft.rfftfreq(x.size, 1.0 / fs), amp


def deformation_spectrogram(t, signal, segment: int = SPECTROGRAM_SEGMENT):
    """(frequencies, segment centre times, power density (F, K)) of the signal."""
    fs, t, x = _evenly_sampled(t, signal)
    nper = min(segment, x.size)
    f, tc, S = _spectrogram(x, fs=fs, window="hann", nperseg=nper, noverlap=nper * 7 // 8,
                            detrend="constant", scaling="density")
    return f, tc + float(t[0]), S


def energy_bands(f, tc, S, level: float = BAND_LEVEL, floor: float = BAND_FLOOR) -> dict:
    """Bands of a spectrogram in time (module docstring): count, centre times, gaps."""
    df = f[1] - f[0] if f.size > 1 else 1.0
    power = S[1:].sum(axis=0) * df  # variance of each detrended segment (Parseval, DC dropped)
    on = (power >= level * power.max()) & (power >= floor) if power.size else np.zeros(0, bool)
    centres = []
    k = 0
    while k < on.size:
        if not on[k]:
            k += 1
            continue
        j = k
        while j + 1 < on.size and on[j + 1]:
            j += 1
        w = power[k:j + 1]
        centres.append(float(np.sum(tc[k:j + 1] * w) / np.sum(w)))
        k = j + 1
    centres_a = np.array(centres)
    return {"count": len(centres), "times": centres_a.tolist(), "gaps": np.diff(centres_a).tolist(),
            "peak_power": float(power.max()) if power.size else 0.0}


def band_counts(t, end_to_end_ratio, levels=BAND_LEVELS) -> list[int]:
    """The energy-band count of d = 1 - R/L at each level: a count that moves with the level is
    set by the threshold rather than by the motion."""
    f, tc, S = deformation_spectrogram(t, deformation(end_to_end_ratio))
    return [energy_bands(f, tc, S, level)["count"] for level in levels]


def spectral_summary(t, end_to_end_ratio) -> dict:
    """FFT peak and energy bands of d = 1 - R/L (what analysis.json records)."""
    d = deformation(end_to_end_ratio)
    freq, amp = amplitude_spectrum(t, d)
    f, tc, S = deformation_spectrogram(t, d)
    peak = int(np.argmax(amp[1:]) + 1) if amp.size > 1 else 0
    return {"signal": "1 - R/L", "max_deformation": float(d.max()), "peak_frequency": float(freq[peak]),
            "peak_amplitude": float(amp[peak]), "bands": energy_bands(f, tc, S)}
