"""Filaments together: the gap between them, and how far F2 is from F1 turned by a half turn.

``min_gap(points, lx)``: per output, the least distance between points of two different
filaments, x taken periodic with period lx (points (T, F, N, 2), NaN-padded as in run.h5).

``half_turn_mismatch(points, centre)``: per output, max_k |X2_k - R(X1_{N-1-k})| with R the
half turn about ``centre``, (x, y) -> 2 c - (x, y). In the paper's set-up (two equal filaments
side by side on the centre line of a channel whose walls move at -U and +U) the flow is
invariant under that half turn about the midpoint between the filaments, and so is the initial
state with the points' order reversed (F1's first point maps to F2's last), so F2 stays F1 turned
by pi: the mismatch is round-off. A vertical offset, unequal filaments or unequal initial
angles break the symmetry.

NumPy only (no Taichi).
"""

from __future__ import annotations

import numpy as np

NEAR_CONTACT_CELLS = 2.0  # a 4-point kernel: closer than its reach, the two filaments' stencils overlap


def _finite(P: np.ndarray) -> np.ndarray:
    return P[np.all(np.isfinite(P), axis=-1)]


def min_gap(points: np.ndarray, lx: float | None = None) -> np.ndarray:
    """(T,) least distance between points of different filaments (inf with one filament)."""
    T, F = points.shape[:2]
    gaps = np.full(T, np.inf)
    for k in range(T):
        fils = [_finite(points[k, f]) for f in range(F)]
        for a in range(F):
            for b in range(a + 1, F):
                d = fils[a][:, None, :] - fils[b][None, :, :]
                if lx:
                    d[..., 0] -= lx * np.round(d[..., 0] / lx)
                gaps[k] = min(gaps[k], float(np.sqrt(np.min(np.sum(d * d, axis=-1)))))
    return gaps


def half_turn_mismatch(points: np.ndarray, centre) -> np.ndarray:
    """(T,) max_k |X2_k - (2 centre - X1_{N-1-k})| of the first two filaments (equal point counts)."""
    X1, X2 = points[:, 0], points[:, 1]
    n1, n2 = np.sum(np.isfinite(X1[0, :, 0])), np.sum(np.isfinite(X2[0, :, 0]))
    if n1 != n2:
        raise ValueError(f"half_turn_mismatch: the filaments have {n1} and {n2} points; a half turn maps equal ones")
    X1, X2 = X1[:, :n1], X2[:, :n2]
    image = 2.0 * np.asarray(centre, dtype=np.float64) - X1[:, ::-1]
    return np.max(np.linalg.norm(X2 - image, axis=-1), axis=1)


def pair_summary(t: np.ndarray, points: np.ndarray, lx: float, h: float, lengths, contact: float | None = None) -> dict:
    """The analysis.json entry of a run with two or more filaments: the least gap over the run
    (its time, in grid cells, and whether it came within ``contact`` of contact: the filaments'
    width for a kernel of physical width, where their envelopes' +-2 sigma bands touch;
    NEAR_CONTACT_CELLS cells for a 4-point kernel, the default)."""
    gaps = min_gap(points, lx)
    k = int(np.argmin(gaps))
    g = float(gaps[k])
    near = NEAR_CONTACT_CELLS * h if contact is None else contact
    return {"min_gap": g, "min_gap_time": float(t[k]), "min_gap_cells": g / h,
            "min_gap_over_length": g / float(min(lengths)), "near_contact": bool(g < near),
            "initial_gap": float(gaps[0])}
