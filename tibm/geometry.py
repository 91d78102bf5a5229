"""The geometry of a filament's points, frame by frame: where it points and how evenly its
points lie. NumPy only; the run's readers (:mod:`tibm.io`, the xarray view) and the analysis
(:mod:`tibm.analysis.shape`, :mod:`tibm.analysis.tumbling`) share these definitions.

Every function takes points X of shape (..., N, 2) (any leading axes, e.g. (T, N, 2) for a run)
ordered along the filament and returns one value per frame.

* orientation theta: the principal axis of the gyration tensor
      S = <(X - Xc)(X - Xc)^T>,   theta = 1/2 atan2(2 S_xy, S_xx - S_yy)   in (-pi/2, pi/2],
  counter-clockwise from the flow direction (+x). A line is the same line after a pi rotation,
  so theta is defined mod pi; :func:`unwrapped_orientation` makes it continuous in time (output
  times close enough that the filament turns less than pi/2 between them).
* inclination alpha = 90 deg - |theta wrapped to (-90, 90]|, from the vertical, in [0, 90] deg:
  0 when the filament stands across the flow, 90 when it lies along it (the paper's tumbling
  angle, Figs. 7-12).
* link spread max_k |l_k / <l> - 1| over the links (0 for evenly spaced points, whatever the
  total stretch) and point curvature max_k |X_{k+1} - 2 X_k + X_{k-1}| / <l>^2 times L (kappa L
  for a circular arc of curvature kappa; a kink between two links shows up here): the point
  noise, at the scale of the Lagrangian points rather than of the shape.

And one length of the filament's mechanics, not of its points: the bending length
l_b = (Kb / mu |G|)^(1/3) (:func:`bending_length`), over which bending resists the viscous
stress of the shear; a filament of width w is a beam (bending energy alone) only where l_b >= w.
"""

from __future__ import annotations

import numpy as np


def points_array(X) -> np.ndarray:
    X = np.asarray(X, dtype=np.float64)
    if X.ndim < 2 or X.shape[-1] != 2 or X.shape[-2] < 3:
        raise ValueError(f"filament points must have shape (..., N, 2) with N >= 3; got {X.shape}")
    return X


def orientation(X) -> np.ndarray:
    """Principal-axis angle (radians, in (-pi/2, pi/2], from +x) of each frame of X (..., N, 2)."""
    X = points_array(X)
    d = X - X.mean(axis=-2, keepdims=True)
    sxx = np.mean(d[..., 0] ** 2, axis=-1)
    syy = np.mean(d[..., 1] ** 2, axis=-1)
    sxy = np.mean(d[..., 0] * d[..., 1], axis=-1)
    return 0.5 * np.arctan2(2 * sxy, sxx - syy)


def arc_length(X) -> np.ndarray:
    """Length of the polyline in each frame."""
    X = points_array(X)
    return np.sum(np.linalg.norm(np.diff(X, axis=-2), axis=-1), axis=-1)


def link_spread(X) -> np.ndarray:
    """max_k |l_k / <l> - 1| over the links (module docstring: point noise)."""
    X = points_array(X)
    links = np.linalg.norm(np.diff(X, axis=-2), axis=-1)
    return np.max(np.abs(links / links.mean(axis=-1, keepdims=True) - 1.0), axis=-1)


def point_curvature(X) -> np.ndarray:
    """max_k |X_{k+1} - 2 X_k + X_{k-1}| / <l>^2 times L (module docstring: point noise)."""
    X = points_array(X)
    length = arc_length(X)
    ds = length / (X.shape[-2] - 1)
    second = np.linalg.norm(X[..., 2:, :] - 2.0 * X[..., 1:-1, :] + X[..., :-2, :], axis=-1)
    return np.max(second, axis=-1) / ds**2 * length


def unwrapped_orientation(X) -> np.ndarray:
    """theta(t) in radians for X (T, N, 2), continuous in time (a line is defined mod pi)."""
    return np.unwrap(2 * orientation(X)) / 2


def wrap_half_turn(angle):
    """Angle(s) in radians wrapped to (-pi/2, pi/2]."""
    a = np.mod(np.asarray(angle, dtype=np.float64) + np.pi / 2, np.pi) - np.pi / 2
    return np.where(a == -np.pi / 2, np.pi / 2, a)


def inclination_deg(theta) -> np.ndarray:
    """The paper's tumbling angle alpha (degrees from the vertical, in [0, 90]) of theta (rad)."""
    return 90.0 - np.degrees(np.abs(wrap_half_turn(theta)))


def bending_length(Kb: float, mu: float, G: float) -> float:
    """l_b = (Kb / mu |G|)^(1/3): the length over which a filament's bending resists the viscous
    stress mu |G| of the shear (inf without shear). With Kb = E w^3 / 12 (a plate of thickness
    w per unit depth), l_b < w is E < 12 mu |G|: the viscous stress strains the cross section by
    more than about 8 %, outside the assumptions of a beam with bending energy alone."""
    return (float(Kb) / (float(mu) * abs(float(G)))) ** (1.0 / 3.0) if G else float("inf")
