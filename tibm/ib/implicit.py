"""Linearly implicit Lagrangian update: stable filament forces at large time steps.

With explicit forces the IB step is stable only for dt below about 8 mu h^3 / (pi^3 Kb)
(bending) and 8 mu h / (pi Ks) (stretching) (numerics.md, section 2): at 512x128 a filament
with Kb = 0.5 diverges within five steps of dt = 1e-4. The stiff modes are those of short
wavelength, over which the fluid responds to a force almost at once and almost locally. We
therefore add to each explicit position update the change of the filament's own force over
the step, acting through an approximate local mobility c:

    X^{n+1} = X^n + tau U + tau c [F(X^{n+1}) - F(X^n)],

linearised about X^n (F(X^{n+1}) - F(X^n) ~ -K dX with K = -dF/dX, the tangent stiffness):

    (I + tau c K) dX = tau U.

For a mode with true mobility M and stiffness k the amplification of the explicit step,
1 - tau M k, becomes 1 - tau M k / (1 + tau c k), bounded for all tau once c >= M / 2:
stiff modes are damped instead of amplified (Newren, Fogelson, Guy & Kirby 2007 analyse the
fully implicit limit). Rigid motions have K dX = 0 and smooth modes have tau c k << 1, so the
update reduces to the explicit one where the explicit one is accurate; the added term is
O(tau^2 c K U) per step.

c is measured, not guessed: ``mobility`` is the fluid's one-step (backward-Euler, tau = dt/2)
velocity response at a filament point to a unit point force there, through the same spread,
Helmholtz solve, projection and interpolation the step uses; c = ``ib.mobility_factor`` times
it (a single point's response underestimates that of modes spanning a few neighbouring points).

K is assembled per filament as a banded matrix in the interleaved order (x0, y0, x1, y1, ...):
stretching couples neighbours (2x2 blocks, K_a = Ks [t t^T / ds + max(0, 1/ds - 1/l)(I - t t^T)]
with the compressive, destabilising geometric term left explicit, so K stays positive
semi-definite), bending couples points two apart (Kb / ds^3 D^T D with D the second
difference). Bandwidth 4 on each side; scipy's banded LU solves it in O(N).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded

from .filament import FilamentLayout

BAND = 4  # half-bandwidth of K in interleaved (x, y) order


class ImplicitUpdate:
    """Solves (I + tau c K(X)) dX = tau U filament by filament."""

    def __init__(self, layout: FilamentLayout, c: float):
        self.layout, self.c = layout, float(c)
        self._struct = [self._structure(int(n), float(layout.ds[f]), float(layout.kb[f]))
                        for f, n in enumerate(layout.count)]

    @staticmethod
    def _structure(n: int, ds: float, kb: float):
        """Index arrays into the banded storage, and the constant bending part."""
        m = 2 * n

        def flat(rows, cols):  # position of A[rows, cols] in the (2 BAND + 1, m) banded array
            return (BAND + rows - cols) * m + cols

        # stretching: link a joins points a, a+1; its 2x2 block K_a enters four 2x2 blocks
        a = np.arange(n - 1)
        p, q = np.meshgrid(np.arange(2), np.arange(2), indexing="ij")
        blocks = []
        for (ri, ci, sign) in ((0, 0, 1.0), (1, 1, 1.0), (0, 1, -1.0), (1, 0, -1.0)):
            rows = 2 * (a[:, None, None] + ri) + p[None]
            cols = 2 * (a[:, None, None] + ci) + q[None]
            blocks.append((flat(rows, cols).reshape(len(a), 4), sign))
        # bending: Kb/ds^3 sum_b w_b w_b^T, w = (1, -2, 1) at points b-1, b, b+1, per coordinate
        bend = np.zeros((2 * BAND + 1) * m)
        if kb > 0 and n >= 3:
            w = np.array([1.0, -2.0, 1.0])
            b = np.arange(1, n - 1)
            for d in range(2):
                for i in range(3):
                    for j in range(3):
                        idx = flat(2 * (b - 1 + i) + d, 2 * (b - 1 + j) + d)
                        np.add.at(bend, idx, kb / ds**3 * w[i] * w[j])
        return blocks, bend, m

    def stiffness_banded(self, X: np.ndarray, f: int) -> np.ndarray:
        """K = -dF/dX of filament f at X, as a (2 BAND + 1, 2N) banded array."""
        lay = self.layout
        s, n = int(lay.start[f]), int(lay.count[f])
        blocks, bend, m = self._struct[f]
        P = X[s:s + n].astype(np.float64)
        d = np.diff(P, axis=0)
        ln = np.linalg.norm(d, axis=1)
        t = d / ln[:, None]
        ds, ks = float(lay.ds[f]), float(lay.ks[f])
        tt = t[:, :, None] * t[:, None, :]
        geo = np.maximum(0.0, 1.0 / ds - 1.0 / ln)[:, None, None]
        k = ks * (tt / ds + geo * (np.eye(2)[None] - tt))  # (n-1, 2, 2)
        kflat = k.reshape(n - 1, 4)
        idx = np.concatenate([b for b, _ in blocks], axis=1).ravel()
        vals = np.concatenate([sign * kflat for _, sign in blocks], axis=1).ravel()
        ab = np.bincount(idx, weights=vals, minlength=(2 * BAND + 1) * m) + bend
        return ab.reshape(2 * BAND + 1, m)

    def displacement(self, X: np.ndarray, U: np.ndarray, tau: float, out: np.ndarray) -> None:
        """out <- dX solving (I + tau c K(X)) dX = tau U, per filament."""
        lay = self.layout
        for f in range(lay.n_filaments):
            s, n = int(lay.start[f]), int(lay.count[f])
            ab = self.stiffness_banded(X, f)
            ab *= tau * self.c
            ab[BAND] += 1.0
            rhs = tau * U[s:s + n].astype(np.float64).reshape(-1)
            out[s:s + n] = solve_banded((BAND, BAND), ab, rhs, overwrite_ab=True, check_finite=False).reshape(n, 2)
