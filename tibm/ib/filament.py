"""Filaments: Lagrangian points, and their stretching and bending forces F = -dE/dX (Eqs. 7-8).

A filament of N points X_0..X_{N-1} with rest spacing ds = L / (N - 1) has the discrete
energies (the paper's Eq. 8, with the stretching term squared as intended):

    E_s = Ks/2 sum_{a=0}^{N-2} (|X_{a+1} - X_a| / ds - 1)^2 ds
    E_b = Kb/2 sum_{a=1}^{N-2} |X_{a+1} - 2 X_a + X_{a-1}|^2 / ds^4 ds

and the point forces F_a = -dE/dX_a:

    stretching: segment a (X_a -> X_{a+1}) has tension T_a = Ks (|d_a| / ds - 1), unit
                tangent t_a; it pulls X_a by +T_a t_a and X_{a+1} by -T_a t_a;
    bending:    with c_b = X_{b+1} - 2 X_b + X_{b-1} (b = 1..N-2, zero elsewhere),
                F_a = -(Kb / ds^3) (c_{a-1} - 2 c_a + c_{a+1}).

The ends are free: the sums simply stop there (zero moment and force at the ends). Both
energies are invariant under translation and rotation, so the internal forces have zero net
force and zero net torque. Inextensibility is approximated by a stiff Ks (length error about
tension / Ks).

All filaments live in one (P, 2) array of points; filament f owns rows start[f] ..
start[f] + count[f] - 1. Terms whose coefficients are all zero are compiled out.
"""


from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import taichi as ti

from .. import backend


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

    @classmethod
    def from_scene(cls, filaments, dtype=np.float64) -> "tuple[FilamentLayout, np.ndarray]":
        """(layout, X0) for the scene's filament list; X0 is (P, 2) at t = 0."""
        unresolved = [i for i, f in enumerate(filaments) if f.stretching == "auto"]
        if unresolved:  # a Scene resolves it from mu, G and L (config.auto_stretching)
            raise ValueError(f"filaments.{unresolved[0]}.stretching: got 'auto' outside a scene; "
                             "give Ks as a number or validate the filaments as part of a Scene")
        counts = np.array([f.points for f in filaments], dtype=np.int32)
        start = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int32) if len(counts) else counts
        owner = np.repeat(np.arange(len(counts), dtype=np.int32), counts)
        X0 = np.array([p for f in filaments for p in f.initial_points()], dtype=dtype).reshape(-1, 2)
        layout = cls(
            start=start,
            count=counts,
            owner=owner,
            ds=np.array([f.length / (f.points - 1) for f in filaments], dtype=dtype),
            ks=np.array([f.stretching for f in filaments], dtype=dtype),
            kb=np.array([f.bending for f in filaments], dtype=dtype),
            length=np.array([f.length for f in filaments], dtype=np.float64),
        )
        return layout, X0

    @property
    def n_filaments(self) -> int:
        return len(self.count)

    @property
    def n_points(self) -> int:
        return int(self.count.sum())

    def lengths(self, X: np.ndarray) -> np.ndarray:
        """Current arc length of each filament (sum of link lengths)."""
        seg = np.linalg.norm(np.diff(X, axis=0), axis=1)
        same = self.owner[1:] == self.owner[:-1]
        return np.bincount(self.owner[1:][same], weights=seg[same], minlength=self.n_filaments)

    def padded(self, X: np.ndarray) -> np.ndarray:
        """(F, Nmax, 2) view for output; filaments with fewer points are padded with NaN."""
        nmax = int(self.count.max()) if self.n_filaments else 0
        out = np.full((self.n_filaments, nmax, 2), np.nan)
        for f in range(self.n_filaments):
            s, n = self.start[f], self.count[f]
            out[f, :n] = X[s : s + n]
        return out


def build(layout: FilamentLayout) -> SimpleNamespace:
    """Force and energy functions for ``layout``; bending is compiled out when every Kb is zero."""
    forces, energy = (backend.prepared(k) for k in _kernels(bool(np.any(layout.kb > 0))))
    args = (layout.owner, layout.start, layout.count, layout.ds, layout.ks, layout.kb)

    def compute_forces(X: np.ndarray, F: np.ndarray) -> None:
        forces(X, F, *args)

    def compute_energy(X: np.ndarray) -> np.ndarray:
        out = np.zeros(layout.n_filaments, dtype=X.dtype)
        energy(X, out, *args)
        return out

    return SimpleNamespace(forces=compute_forces, energy=compute_energy)


@backend.kernel_cache
def _kernels(bending: bool):
    SERIAL = backend.serial_loops()

    @ti.func
    def curv(X: ti.types.ndarray(), s, n, b):
        """c_b = X_{b+1} - 2 X_b + X_{b-1} for interior b, zero at and beyond the ends."""
        c = ti.Vector([0.0, 0.0])
        if 1 <= b and b <= n - 2:
            for d in ti.static(range(2)):
                c[d] = X[s + b + 1, d] - 2.0 * X[s + b, d] + X[s + b - 1, d]
        return c

    @ti.func
    def link(X: ti.types.ndarray(), s, a):
        """Vector X_{a+1} - X_a."""
        return ti.Vector([X[s + a + 1, 0] - X[s + a, 0], X[s + a + 1, 1] - X[s + a, 1]])

    @ti.kernel
    def forces(
        X: ti.types.ndarray(), F: ti.types.ndarray(), owner: ti.types.ndarray(),
        start: ti.types.ndarray(), count: ti.types.ndarray(),
        ds: ti.types.ndarray(), ks: ti.types.ndarray(), kb: ti.types.ndarray(),
    ):
        """F <- -dE/dX (stretching + bending) at every point."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0]):
            f = owner[k]
            s, n = start[f], count[f]
            a = k - s
            total = ti.Vector([0.0, 0.0])
            if a < n - 1:  # link a: X_a -> X_{a+1} pulls X_a forward
                d = link(X, s, a)
                ln = d.norm()
                total += ks[f] * (ln / ds[f] - 1.0) * d / ln
            if a > 0:  # link a-1 pulls X_a back
                d = link(X, s, a - 1)
                ln = d.norm()
                total -= ks[f] * (ln / ds[f] - 1.0) * d / ln
            if ti.static(bending):
                coef = kb[f] / (ds[f] * ds[f] * ds[f])
                total -= coef * (curv(X, s, n, a - 1) - 2.0 * curv(X, s, n, a) + curv(X, s, n, a + 1))
            F[k, 0] = total[0]
            F[k, 1] = total[1]

    @ti.kernel
    def energy(
        X: ti.types.ndarray(), out: ti.types.ndarray(), owner: ti.types.ndarray(),
        start: ti.types.ndarray(), count: ti.types.ndarray(),
        ds: ti.types.ndarray(), ks: ti.types.ndarray(), kb: ti.types.ndarray(),
    ):
        """out[f] <- E_s + E_b of filament f."""
        ti.loop_config(serialize=SERIAL)
        for f in range(out.shape[0]):
            out[f] = 0.0
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0]):
            f = owner[k]
            s, n = start[f], count[f]
            a = k - s
            e = 0.0
            if a < n - 1:
                strain = link(X, s, a).norm() / ds[f] - 1.0
                e += 0.5 * ks[f] * strain * strain * ds[f]
            if ti.static(bending):
                c = curv(X, s, n, a)
                e += 0.5 * kb[f] * c.dot(c) / (ds[f] * ds[f] * ds[f])
            out[f] += e

    return forces, energy
