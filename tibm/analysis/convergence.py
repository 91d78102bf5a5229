"""Grid convergence: the observed order of a measure on three grids, its Richardson limit, and
Roache's grid convergence index (GCI), the uncertainty of a value from its grid.

A measure phi computed on grids of n_i cells (across the channel, or along it: any one length
that scales the spacing h_i = 1 / n_i) behaves, once the grids resolve what it depends on, as
phi_i = phi_0 + C n_i^-p. Three grids fix p (:func:`observed_order`) and phi_0
(:func:`richardson_limit`). The GCI turns the distance from phi_0 into an uncertainty with a
safety factor F_s (Roache 1998, *Verification and Validation in Computational Science and
Engineering*; ASME V&V 20-2009, section 2-4; Celik et al. 2008, J. Fluids Eng. 130, 078001):

    GCI = F_s |phi_i - phi_0| / |phi_i|,   phi_0 from the pair (i, i + 1) at order p,

so that for a grid of the pair, the coarse one's GCI is F_s |e| r^p / (r^p - 1) / |phi_coarse|
and the fine one's F_s |e| / (r^p - 1) / |phi_fine| (e the pair's difference, r their ratio
of spacings). F_s = 1.25 where three grids converge monotonically at an order that can be
believed (0.5 <= p); p is then taken at most the scheme's formal order, so that a sequence that
happens to converge fast is not credited with more than the scheme gives. Where the three do
not converge monotonically (the differences change sign) or more slowly than order 0.5, the GCI
takes F_s = 3 at the formal order (Roache's rule for two grids or an order that cannot be
trusted) from the finest pair's difference.
"""

from __future__ import annotations

import math

import numpy as np

FORMAL_ORDER = 2.0  # the fluid's and the spreading's order in space (docs/method.md)
SAFETY_CONVERGED, SAFETY_UNCERTAIN = 1.25, 3.0
ORDER_RANGE = (0.5, 8.0)


def observed_order(n, v) -> float | None:
    """The order p at which three values v on grids of n cells converge, v_i = v + C n_i^-p:
    the root of (v2 - v1) / (v3 - v2) = (n1^-p - n2^-p) / (n2^-p - n3^-p); None where the
    differences change sign or no p in ORDER_RANGE fits (no convergence to speak of)."""
    from scipy.optimize import brentq

    n, v = np.asarray(n, dtype=np.float64), np.asarray(v, dtype=np.float64)
    d1, d2 = v[1] - v[0], v[2] - v[1]
    if d1 * d2 <= 0:
        return None

    def misfit(p):
        a = n ** -p
        return (a[0] - a[1]) / (a[1] - a[2]) - d1 / d2

    lo, hi = ORDER_RANGE
    return float(brentq(misfit, lo, hi)) if misfit(lo) * misfit(hi) < 0 else None


def richardson_limit(n, v, p: float) -> float:
    """The h -> 0 value from the two finest of grids n (cells) with values v at order p."""
    a2, a3 = float(n[-2]) ** -p, float(n[-1]) ** -p
    return float(v[-1] + (v[-1] - v[-2]) * a3 / (a2 - a3))


def grid_convergence_index(n, v, formal_order: float = FORMAL_ORDER) -> dict:
    """The GCI of each of three grids' values (n: cells, coarse to fine; v: the measure on each).

    Returns ``order`` (observed, or None), ``order_used`` (the one the GCI takes), ``safety``
    (F_s), ``limit`` (phi_0 from the two finest grids at ``order_used``), ``monotone`` and
    ``gci``: for each grid, F_s |v_i - phi_0| / |v_i| (relative; nan where v_i = 0), and
    ``gci_abs`` the same in the measure's units. The coarsest grid's is taken from its own pair
    (grids 1 and 2), the two finer ones' from the finest pair."""
    n, v = [float(x) for x in n], [float(x) for x in v]
    if not (n[0] < n[1] < n[2]):
        raise ValueError(f"grids: got {n}; three cell counts, coarse to fine, are required")
    p = observed_order(n, v)
    d1, d2 = v[1] - v[0], v[2] - v[1]
    if d1 == 0.0 and d2 == 0.0:  # the same value on all three: no grid error to speak of
        p, used, safety, monotone = None, formal_order, SAFETY_CONVERGED, True
    elif p is not None:
        used, safety, monotone = min(p, formal_order), SAFETY_CONVERGED, True
    else:
        used, safety, monotone = formal_order, SAFETY_UNCERTAIN, d1 * d2 > 0
    limit_fine = richardson_limit(n[1:], v[1:], used)
    limit_coarse = richardson_limit(n[:2], v[:2], used)
    gci_abs = [safety * abs(v[0] - limit_coarse), safety * abs(v[1] - limit_fine), safety * abs(v[2] - limit_fine)]
    gci = [g / abs(x) if x != 0.0 else math.nan for g, x in zip(gci_abs, v)]
    return {"order": p, "order_used": used, "safety": safety, "monotone": monotone,
            "limit": limit_fine, "gci": gci, "gci_abs": gci_abs}
