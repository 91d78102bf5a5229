"""The force contract: what a filament force or torque term provides, and the registry the
terms are found in by name.

A filament's generalized coordinates are its points' positions X_a and, for a filament with a
cross-section (``ib.cross_section: rotlet``), each point's orientation psi_a: the packed array
Q of shape (P, D), D = 2 (x, y) or 3 (x, y, psi). A term is an energy E(Q) and gives

* its generalized force -dE/dQ, as a Taichi function of one point (:meth:`ForceTerm.funcs`:
  ``force``; the psi component is the torque the point exerts on the fluid),
* its energy, per point (``energy``; summed per filament),
* its stiffness K = d^2 E / dQ^2 = -d(force)/dQ for the implicit coupling, added into a banded
  matrix in the interleaved order (x0, y0[, psi0], x1, ...) (``stiffness``),
* the time step its explicit treatment allows (:meth:`ForceTerm.explicit_limit`).

:class:`tibm.ib.forces.ForceSet` composes the terms a layout needs into one Taichi kernel each
for the forces, the energies and the stiffness (a term whose coefficients are all zero is
compiled out). Tests check, for every registered term, force = -dE/dQ and K = -d(force)/dQ by
finite differences, zero net force and torque, and symmetry (tests/test_forces.py).

Adding a term: a module in this package with a :class:`ForceTerm` subclass decorated with
:func:`register`, its import in ``tibm/ib/forces/__init__.py``, the per-filament coefficient
it reads on :class:`tibm.ib.filament.FilamentLayout`, and an entry in the tests' term list
(docs/code.md, "Adding a force"). The contract follows IBAMR's IBLagrangianForceStrategy
(computeLagrangianForce, computeLagrangianForceJacobian, computeLagrangianEnergy).
"""

from __future__ import annotations

from typing import ClassVar

TERMS: dict[str, type["ForceTerm"]] = {}


def band_of(dofs: int) -> int:
    """Half-bandwidth of K in the interleaved order: the terms couple points two apart (bending;
    the tie's tangent X_{a+1} - X_{a-1}), so x_{a-1} reaches psi_{a+1}'s row's neighbours:
    3 D - 2 for D = 3 (x_{a-1} .. y_{a+1}: 7), and 4 for D = 2 (x_a .. x_{a+2})."""
    return 4 if dofs == 2 else 7


class ForceTerm:
    """One energy term of the filaments; see the module docstring for the contract."""

    name: ClassVar[str]
    coefficient: ClassVar[str]  # the FilamentLayout array it reads (ks, kb, kt)
    dofs: ClassVar[tuple[int, ...]] = (2, 3)  # the generalized coordinates it works with

    @classmethod
    def needed(cls, layout) -> bool:
        """Whether the layout's filaments use the term (a zero coefficient compiles it out)."""
        return bool((getattr(layout, cls.coefficient) > 0).any()) and layout.dofs in cls.dofs

    @staticmethod
    def funcs(D: int, band: int, full_geometric: bool):
        """Taichi functions of the term (see the module docstring); every one receives the
        packed coordinates Q (a 2-D ndarray), the filament's first row s and point count n,
        its coefficient c and rest spacing ds:

        * force(Q, s, n, a, c, ds) -> ti.Vector of D: -dE/dQ_a at point a of the filament;
        * energy(Q, s, n, a, c, ds) -> the share of E assigned to point a;
        * stiffness(Q, s, n, c, ds, band_array, r0) adds K into band_array (2-D, rows r0 ..,
          column col - row + band); with ``full_geometric`` the exact Hessian, otherwise a
          positive semi-definite part of it (for the damped update).
        """
        raise NotImplementedError

    @staticmethod
    def explicit_limit(c: float, ds: float, mu: float, h: float, sigma: float) -> float:
        """The dt above which an explicit treatment of the term is expected to diverge
        (forward-Euler structure forces, 2-D mobility estimates; sigma: the envelope's standard
        deviation, or its equivalent for a grid-tied kernel)."""
        raise NotImplementedError


def register(cls: type[ForceTerm]) -> type[ForceTerm]:
    """Class decorator: make the term available to :class:`tibm.ib.forces.ForceSet`."""
    if cls.name in TERMS:
        raise ValueError(f"force term {cls.name!r} registered twice")
    TERMS[cls.name] = cls
    return cls
