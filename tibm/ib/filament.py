"""Filaments: how their Lagrangian points are laid out, with their material constants.

A filament of N points X_0..X_{N-1} has rest spacing ds = L / (N - 1). All filaments live in
one packed (P, D) array Q of generalized coordinates: the points' positions (x, y) and, for a
filament with a cross-section (``ib.cross_section: rotlet``), each point's orientation psi
(D = 3; psi starts as the straight filament's angle). Filament f owns rows start[f] ..
start[f] + count[f] - 1. The energies and forces are the terms of :mod:`tibm.ib.forces`.
"""


from dataclasses import dataclass

import numpy as np


@dataclass
class FilamentLayout:
    """Where each filament's points live in the packed arrays, and its material constants."""

    start: np.ndarray  # (F,) int32
    count: np.ndarray  # (F,) int32
    owner: np.ndarray  # (P,) int32, the filament of each point
    ds: np.ndarray  # (F,) rest spacing
    ks: np.ndarray  # (F,) stretching coefficient Ks
    kb: np.ndarray  # (F,) bending coefficient Kb
    length: np.ndarray  # (F,) rest length
    kt: np.ndarray  # (F,) orientation tie Kt (zero without a cross-section)
    dofs: int = 2  # D: generalized coordinates per point (3 with a cross-section)

    @classmethod
    def from_scene(cls, filaments, dtype=np.float64, cross_section: bool = False) -> "tuple[FilamentLayout, np.ndarray]":
        """(layout, Q0) for the scene's filament list; Q0 is (P, D) at t = 0 (D = 3 with a
        cross-section: the orientation psi = the filament's angle at every point)."""
        for key in ("stretching", "tie") if cross_section else ("stretching",):
            unresolved = [i for i, f in enumerate(filaments) if getattr(f, key) == "auto"]
            if unresolved:  # a Scene resolves them from mu, G and L (config.auto_stretching)
                raise ValueError(f"filaments.{unresolved[0]}.{key}: got 'auto' outside a scene; "
                                 "give it as a number or validate the filaments as part of a Scene")
        counts = np.array([f.points for f in filaments], dtype=np.int32)
        start = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int32) if len(counts) else counts
        owner = np.repeat(np.arange(len(counts), dtype=np.int32), counts)
        X0 = np.array([p for f in filaments for p in f.initial_points()], dtype=dtype).reshape(-1, 2)
        if cross_section:
            psi0 = np.repeat([np.radians(f.angle) for f in filaments], counts).astype(dtype)
            X0 = np.ascontiguousarray(np.column_stack([X0, psi0]))
        layout = cls(
            start=start,
            count=counts,
            owner=owner,
            ds=np.array([f.length / (f.points - 1) for f in filaments], dtype=dtype),
            ks=np.array([f.stretching for f in filaments], dtype=dtype),
            kb=np.array([f.bending for f in filaments], dtype=dtype),
            length=np.array([f.length for f in filaments], dtype=np.float64),
            kt=np.array([f.tie if cross_section else 0.0 for f in filaments], dtype=dtype),
            dofs=3 if cross_section else 2,
        )
        return layout, X0

    @property
    def n_filaments(self) -> int:
        return len(self.count)

    @property
    def n_points(self) -> int:
        return int(self.count.sum())

    def lengths(self, X: np.ndarray) -> np.ndarray:
        """Current arc length of each filament (sum of link lengths); X (P, 2) or Q (P, D)."""
        seg = np.linalg.norm(np.diff(X[:, :2], axis=0), axis=1)
        same = self.owner[1:] == self.owner[:-1]
        return np.bincount(self.owner[1:][same], weights=seg[same], minlength=self.n_filaments)

    def padded(self, X: np.ndarray) -> np.ndarray:
        """(F, Nmax, c) copy of a (P, c) per-point array for output (c = 2 for positions, at most
        2 columns kept); filaments with fewer points are padded with NaN."""
        nmax = int(self.count.max()) if self.n_filaments else 0
        c = min(2, X.shape[1])
        out = np.full((self.n_filaments, nmax, c), np.nan)
        for f in range(self.n_filaments):
            s, n = self.start[f], self.count[f]
            out[f, :n] = X[s : s + n, :c]
        return out
