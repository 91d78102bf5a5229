"""Shape of a filament in one frame, vectorised over frames: orientation, turning, lobes, beta.

Every function takes points X of shape (..., N, 2) (any leading axes, e.g. (T, N, 2) for a run)
ordered along the filament, and returns one value (or row) per frame. NumPy and SciPy only.

Definitions (the choices are ours where the paper is silent):

* orientation theta, link spread and point curvature: :mod:`tibm.geometry` (shared with the
  run's readers), imported here.
* turning angles b_j: the frame is smoothed (Savitzky-Golay along the filament, window
  SMOOTH_WINDOW of the points, cubic) and resampled at TURNING_SEGMENTS + 1 points equally spaced
  in arc length; b_j = atan2(t_{j-1} x t_j, t_{j-1} . t_j) between consecutive chords t_j.
  Net turning Theta = sum b_j, total turning B = sum |b_j|. Measuring at TURNING_SEGMENTS chords
  rather than at every Lagrangian link keeps the noise of the points out of B (it would otherwise
  add up over ~100 joints) and reads a smooth bend's turning to within 1/TURNING_SEGMENTS of it.
* lobes: maximal runs of same-sign b_j; runs whose |integral| is below LOBE_MIN_DEG are dropped
  (noise, inflection zones), neighbours of one sign left adjacent are merged; a lobe is what
  remains. A C-shape has one lobe, an S-shape two of opposite sign, a coil three or more.
* exterior angle beta (Stockie & Green 1998): the angle between the chords X_mid - X_0 and
  X_N - X_mid, signed; 0 for a straight filament, about Theta/2 for a circular arc.
* end-to-end ratio R/L = |X_N - X_0| / L (L the filament's arc length in that frame).
* self-approach: the smallest distance between two points at least SELF_GAP_FRACTION of the
  length apart along the filament, over L (a straight filament gives SELF_GAP_FRACTION).
"""

from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter

from ..geometry import arc_length, link_spread, orientation, point_curvature, points_array

TURNING_SEGMENTS = 16  # chords the turning angles are measured between
SMOOTH_WINDOW = 0.2  # Savitzky-Golay window, as a fraction of the points (cubic fit)
LOBE_MIN_DEG = 10.0  # a curvature lobe turns at least this much
SELF_GAP_FRACTION = 0.25  # self-approach counts points at least this far apart along the filament


def end_to_end_ratio(X) -> np.ndarray:
    """|X_N - X_0| / L per frame: 1 for a straight filament, smaller the more it is bent."""
    X = points_array(X)
    return np.linalg.norm(X[..., -1, :] - X[..., 0, :], axis=-1) / arc_length(X)


def exterior_angle(X) -> np.ndarray:
    """Signed angle (radians) between the chords X_mid - X_0 and X_N - X_mid, per frame."""
    X = points_array(X)
    mid = X[..., X.shape[-2] // 2, :] if X.shape[-2] % 2 else 0.5 * (
        X[..., X.shape[-2] // 2 - 1, :] + X[..., X.shape[-2] // 2, :])
    a, b = mid - X[..., 0, :], X[..., -1, :] - mid
    return np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], np.sum(a * b, axis=-1))


def smoothed_resample(X, segments: int = TURNING_SEGMENTS) -> np.ndarray:
    """The frames smoothed along the filament and resampled at ``segments + 1`` points equally
    spaced in arc length: shape (..., segments + 1, 2)."""
    X = points_array(X)
    n = X.shape[-2]
    window = int(SMOOTH_WINDOW * n) // 2 * 2 + 1
    if window >= 5 and n > window:
        X = savgol_filter(X, window, 3, axis=-2, mode="interp")
    flat = X.reshape(-1, n, 2)
    seg = np.linalg.norm(np.diff(flat, axis=1), axis=-1)
    arc = np.concatenate([np.zeros((flat.shape[0], 1)), np.cumsum(seg, axis=1)], axis=1)
    q = np.linspace(0.0, 1.0, segments + 1)
    out = np.empty((flat.shape[0], segments + 1, 2))
    for k in range(flat.shape[0]):
        s = arc[k] / arc[k, -1]
        out[k, :, 0] = np.interp(q, s, flat[k, :, 0])
        out[k, :, 1] = np.interp(q, s, flat[k, :, 1])
    return out.reshape(*X.shape[:-2], segments + 1, 2)


def turning_angles(X, segments: int = TURNING_SEGMENTS) -> np.ndarray:
    """Turning angles b_j (radians) between consecutive chords of the smoothed, resampled frame:
    shape (..., segments - 1). Positive = counter-clockwise."""
    R = smoothed_resample(X, segments)
    t = np.diff(R, axis=-2)
    a, b = t[..., :-1, :], t[..., 1:, :]
    return np.arctan2(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0], np.sum(a * b, axis=-1))


def lobes(b, min_deg: float = LOBE_MIN_DEG) -> list[float]:
    """Signed turning (radians) of each curvature lobe of one frame's turning angles b (1-D)."""
    b = np.asarray(b, dtype=np.float64)
    runs: list[float] = []
    sign = 0.0
    for value in b:
        s = np.sign(value)
        if s == 0:
            continue
        if runs and s == sign:
            runs[-1] += value
        else:
            runs.append(value)
            sign = s
    kept: list[float] = []
    for r in runs:
        if abs(r) < np.radians(min_deg):
            continue
        if kept and np.sign(kept[-1]) == np.sign(r):
            kept[-1] += r
        else:
            kept.append(r)
    return kept


def self_approach(X, gap_fraction: float = SELF_GAP_FRACTION) -> np.ndarray:
    """Smallest distance between points >= gap_fraction L apart along the filament, over L."""
    X = points_array(X)
    n = X.shape[-2]
    gap = max(1, int(np.ceil(gap_fraction * (n - 1))))
    i, j = np.triu_indices(n, k=gap)
    d = np.linalg.norm(X[..., i, :] - X[..., j, :], axis=-1)
    return d.min(axis=-1) / arc_length(X)


def total_turning_deg(X) -> np.ndarray:
    """Total turning sum_j |b_j| of each frame (degrees): the measure whose peak over time is an
    episode's peak turning."""
    return np.degrees(np.abs(turning_angles(X)).sum(axis=-1))


def shape_series(X) -> dict[str, np.ndarray]:
    """Every per-frame measure of X (T, N, 2), as arrays of length T (angles in degrees), and the
    turning angles themselves (``turning_rad``, (T, TURNING_SEGMENTS - 1))."""
    X = points_array(X)
    b = turning_angles(X)
    return {
        "turning_rad": b,
        "theta_deg": np.degrees(orientation(X)),
        "total_turning_deg": np.degrees(np.abs(b).sum(axis=-1)),
        "net_turning_deg": np.degrees(b.sum(axis=-1)),
        "lobes": np.array([len(lobes(row)) for row in b.reshape(-1, b.shape[-1])]).reshape(b.shape[:-1]),
        "beta_deg": np.degrees(exterior_angle(X)),
        "end_to_end": end_to_end_ratio(X),
        "self_approach": self_approach(X),
        "link_spread": link_spread(X),
        "point_curvature": point_curvature(X),
    }
