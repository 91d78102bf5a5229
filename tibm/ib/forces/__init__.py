"""Filament force and torque terms behind one contract, and the set of them a scene needs.

Each term is a module here (:mod:`~tibm.ib.forces.stretching`, :mod:`~tibm.ib.forces.bending`,
:mod:`~tibm.ib.forces.tie`) with a :class:`~tibm.ib.forces.base.ForceTerm` registered by name
in :data:`TERMS`; :class:`ForceSet` sums the ones a layout needs. See
:mod:`tibm.ib.forces.base` for the contract.
"""


import numpy as np
import taichi as ti

from ... import backend
from .base import TERMS, ForceTerm, band_of, register
from . import stretching, bending, tie  # noqa: F401  (registered in this order)

__all__ = ["TERMS", "ForceTerm", "ForceSet", "band_of", "register"]


class ForceSet:
    """The terms the layout's filaments need, composed into one kernel each.

    Q is the packed (P, D) array of generalized coordinates (:mod:`tibm.ib.forces.base`); F
    the generalized forces of the same shape (force on the fluid at each point, and with
    D = 3 the torque).
    """

    def __init__(self, layout):
        self.layout = layout
        self.dofs = layout.dofs
        self.band = band_of(self.dofs)
        self.terms = tuple(name for name, term in TERMS.items() if term.needed(layout))
        columns = [layout.ds] + [getattr(layout, TERMS[name].coefficient) for name in self.terms]
        self._prm = np.ascontiguousarray(np.stack(columns, axis=1))
        self._prm64 = self._prm.astype(np.float64)
        self._K = np.zeros((self.dofs * layout.n_points, 2 * self.band + 1))

    def _kernels(self, full_geometric: bool = True):
        return _kernels(self.terms, self.dofs, full_geometric)

    def forces(self, Q: np.ndarray, F: np.ndarray) -> None:
        """F <- -dE/dQ at every point (overwritten)."""
        lay = self.layout
        self._kernels()[0](Q, F, lay.owner, lay.start, lay.count, self._prm if Q.dtype == self._prm.dtype
                           else self._prm.astype(Q.dtype))

    def energy(self, Q: np.ndarray) -> np.ndarray:
        """E of each filament, summed over the terms."""
        lay = self.layout
        out = np.zeros(lay.n_filaments, dtype=Q.dtype)
        self._kernels()[1](Q, out, lay.owner, lay.start, lay.count, self._prm.astype(Q.dtype, copy=False))
        return out

    def stiffness_band(self, Q: np.ndarray, full_geometric: bool = True) -> np.ndarray:
        """K = d^2 E / dQ^2 of all filaments in the banded row layout: row r holds
        K[r, r - band .. r + band] (an internal array, overwritten by the next call)."""
        lay = self.layout
        self._kernels(full_geometric)[2](Q, self._K, lay.start, lay.count, self._prm64)
        return self._K

    def stiffness_dense(self, Q: np.ndarray, full_geometric: bool = True) -> list[np.ndarray]:
        """K of every filament, dense (D N x D N each, interleaved order)."""
        rows_all = self.stiffness_band(Q, full_geometric)
        width = 2 * self.band + 1
        out = []
        for s, n in zip(self.layout.start, self.layout.count):
            m = self.dofs * int(n)
            rows = rows_all[self.dofs * s:self.dofs * s + m]
            r = np.repeat(np.arange(m), width)
            c = r + np.tile(np.arange(width) - self.band, m)
            ok = (c >= 0) & (c < m)
            K = np.zeros((m, m))
            K[r[ok], c[ok]] = rows.ravel()[ok]
            out.append(K)
        return out

    def explicit_limits(self, mu: float, h: float, sigma: float) -> dict[str, float]:
        """Each term's explicit step limit, the smallest over the filaments (inf where unused)."""
        lay = self.layout
        out = {}
        for name in self.terms:
            term, coef = TERMS[name], getattr(lay, TERMS[name].coefficient)
            out[name] = min((term.explicit_limit(float(c), float(ds), mu, h, sigma)
                             for c, ds in zip(coef, lay.ds) if c > 0), default=np.inf)
        return out


@backend.kernel_cache
def _kernels(names: tuple, D: int, full_geometric: bool):
    SERIAL = backend.serial_loops()
    band = band_of(D)
    WIDTH = 2 * band + 1
    parts = [TERMS[name].funcs(D, band, full_geometric) for name in names]
    force_fns = tuple(p[0] for p in parts)
    energy_fns = tuple(p[1] for p in parts)
    stiffness_fns = tuple(p[2] for p in parts)
    T = len(names)

    @ti.kernel
    def forces(Q: ti.types.ndarray(), F: ti.types.ndarray(), owner: ti.types.ndarray(),
               start: ti.types.ndarray(), count: ti.types.ndarray(), prm: ti.types.ndarray()):
        """F <- -dE/dQ (all terms) at every point."""
        ti.loop_config(serialize=SERIAL)
        for k in range(Q.shape[0]):
            f = owner[k]
            s, n = start[f], count[f]
            total = ti.Vector([0.0] * D)
            for t in ti.static(range(T)):
                total += force_fns[t](Q, s, n, k - s, prm[f, t + 1], prm[f, 0])
            for d in ti.static(range(D)):
                F[k, d] = total[d]

    @ti.kernel
    def energy(Q: ti.types.ndarray(), out: ti.types.ndarray(), owner: ti.types.ndarray(),
               start: ti.types.ndarray(), count: ti.types.ndarray(), prm: ti.types.ndarray()):
        """out[f] <- E of filament f (all terms)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(Q.shape[0]):
            f = owner[k]
            s, n = start[f], count[f]
            e = 0.0
            for t in ti.static(range(T)):
                e += energy_fns[t](Q, s, n, k - s, prm[f, t + 1], prm[f, 0])
            out[f] += e

    @ti.kernel
    def stiffness(Q: ti.types.ndarray(), K: ti.types.ndarray(dtype=ti.f64), start: ti.types.ndarray(),
                  count: ti.types.ndarray(), prm: ti.types.ndarray(dtype=ti.f64)):
        """K <- d^2 E / dQ^2 per filament, banded rows."""
        ti.loop_config(serialize=SERIAL)
        for f in range(start.shape[0]):
            s, n = start[f], count[f]
            r0 = D * s
            for r in range(D * n):
                for d in ti.static(range(WIDTH)):
                    K[r0 + r, d] = 0.0
            for t in ti.static(range(T)):
                stiffness_fns[t](Q, s, n, prm[f, t + 1], prm[f, 0], K, r0)

    return tuple(backend.prepared(k) for k in (forces, energy, stiffness))
