"""Which grid nodes a delta kernel touches: its support and reach (pure Python, no Taichi).

A kernel is named by ``ib.delta``. The grid-tied kernels (``peskin4``, ``cosine4``) span 4
nodes in each direction whatever the grid, so a filament's hydrodynamic width is about one
cell and refining the grid thins the filament. The ``gaussian`` kernel has a physical width:

    phi(r) = (exp(-r^2 / (2 sigma^2)) - e_R) / Z   for |r| < R sigma,  else 0,
    e_R = exp(-R^2 / 2),   Z = sigma (sqrt(2 pi) erf(R / sqrt 2) - 2 R e_R),

a Gaussian envelope of standard deviation sigma (the force-coupling method's, Maxey & Patel,
Int. J. Multiphase Flow 27 (2001) 1603; Lomholt & Maxey, J. Comput. Phys. 184 (2003) 381),
cut at R sigma and lowered by its value there so that it is continuous, with unit integral.
sigma comes from the filament width ``ib.width`` (sigma = width / WIDTH_PER_SIGMA: the width is
the band of +-2 sigma that carries 95 % of a point's force) and is resolved by the grid
(h <= sigma / MIN_SIGMA_CELLS, docs/method.md): its support is
2 ceil(R sigma / h) nodes in each direction. By Poisson summation its discrete sums
(sum_j phi(r - j h) h = 1, first moment 0) hold to exp(-2 pi^2 sigma^2 / h^2) plus the
cut's share: 1e-4 for sigma >= h (R = 4): the kernel is nearly invariant under
shifts against the grid, and as h -> 0 at fixed sigma the discrete problem tends to a
continuous regularised one, so results converge in h.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

GRID_TIED = ("peskin4", "cosine4")

GAUSSIAN_CUTOFF = 4.0  # R: the envelope is cut at R sigma (e_R = 3.4e-4 of its peak)
WIDTH_PER_SIGMA = 4.0  # ib.width = 4 sigma: the band of +-2 sigma, 95 % of a point's force
# sigma must span a cell: the sampled envelope then keeps 0.7 % of its weight at the grid's
# Nyquist wavenumber (exp(-pi^2 sigma^2 / (2 h^2))), where the discrete operators are least
# accurate and a point's response depends on where it sits in its cell; at 0.75 cells (6 %) a
# rigid filament passes the vertical 7 % late, at 1 cell 0.5 % early (docs/method.md)
MIN_SIGMA_CELLS = 1.0


@dataclass(frozen=True)
class Kernel:
    """A delta kernel: its name and, for ``gaussian``, the envelope's sigma (length units)."""

    name: str
    sigma: float | None = None

    @classmethod
    def from_ib(cls, ib) -> "Kernel":
        """From a scene's ``ib`` section (delta and width)."""
        if ib.delta == "gaussian":
            return cls("gaussian", ib.width / WIDTH_PER_SIGMA)
        return cls(ib.delta)

    @property
    def grid_tied(self) -> bool:
        return self.name in GRID_TIED

    def sigma_cells(self, spacing: float) -> float:
        """sigma in cells of ``spacing``."""
        return self.sigma / spacing

    def support(self, dx: float, dy: float) -> int:
        """Nodes the stencil spans in each direction (one number for both: the larger)."""
        if self.grid_tied:
            return 4
        cells = GAUSSIAN_CUTOFF * self.sigma / min(dx, dy)
        return 2 * max(2, math.ceil(cells - 1e-9))

    def reach_cells(self, dx: float, dy: float) -> float:
        """How far from a point its stencil reaches, in cells: half the support."""
        return 0.5 * self.support(dx, dy)

    def reach(self, dx: float, dy: float) -> float:
        """The same in length units, along y (the walls' direction)."""
        return self.reach_cells(dx, dy) * dy

    def resolved_by(self, dx: float, dy: float) -> bool:
        return self.grid_tied or self.sigma >= MIN_SIGMA_CELLS * max(dx, dy) * (1 - 1e-12)
