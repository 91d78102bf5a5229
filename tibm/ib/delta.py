"""Regularised delta kernels, chosen by name (``ib.delta``).

The 2-D kernel is a tensor product, delta_h(x) = phi(x/dx) phi(y/dy) / (dx dy).

* ``gaussian`` (the default): a Gaussian envelope of physical standard deviation sigma set by
  ``ib.width``, cut at 4 sigma and resolved by the grid (:mod:`tibm.ib.support`, where its
  formula, support and discrete sums are). Its support grows as the grid is refined.

* ``cosine4`` (the paper, Eqs. 10-11; Peskin 1977):
  phi(r) = (1 + cos(pi r / 2)) / 4 for |r| < 2, else 0.
  sum_j phi(r - j) = 1, even and odd sums 1/2 each; the first moment is not exact
  (error up to 0.021 h), sum of squares 3/8 only on average.
* ``peskin4`` (Peskin 2002, Acta Numerica, Eq. 6.27):
  phi(r) = (3 - 2|r| + sqrt(1 + 4|r| - 4 r^2)) / 8        for |r| <= 1,
           (5 - 2|r| - sqrt(-7 + 12|r| - 4 r^2)) / 8       for 1 <= |r| <= 2, else 0.
  Unit sum, even/odd sums 1/2, first moment exactly zero, sum of squares exactly 3/8.

Each grid-tied entry has a Taichi function and a NumPy twin (tests, analysis), of support
width 4 (nodes i0 .. i0 + 3 with i0 = floor(r) - 1). :func:`weights_pair` gives, for any
kernel on a grid spacing, a point's S weights at s and at s - 1/2 at once (its u and v nodes in
one direction; S = :meth:`tibm.ib.support.Kernel.support`), with the first node of each set
(i0 = floor(s) - (S/2 - 1)); :func:`phi_np` is the NumPy twin of any kernel. For the cosine kernel one cosine and one sine serve all eight: with
t = s - floor(s) the distances are t + 1, t, t - 1, t - 2 and cos(pi (t - k)/2 + pi/2) cycles
through -sin, cos, sin, -cos of pi t / 2; the half-shifted set follows by the angle sum with
pi / 4, so spreading and interpolation make two trigonometric pairs a point, not eight.
"""


import math

import numpy as np
import taichi as ti

from . import support


@ti.func
def cosine4(r):
    a = ti.abs(r)
    out = 0.0
    if a < 2.0:
        out = 0.25 * (1.0 + ti.cos(0.5 * math.pi * a))
    return out


@ti.func
def peskin4(r):
    a = ti.abs(r)
    out = 0.0
    if a <= 1.0:
        out = 0.125 * (3.0 - 2.0 * a + ti.sqrt(ti.max(1.0 + 4.0 * a - 4.0 * a * a, 0.0)))
    elif a < 2.0:
        out = 0.125 * (5.0 - 2.0 * a - ti.sqrt(ti.max(-7.0 + 12.0 * a - 4.0 * a * a, 0.0)))
    return out


SQRT_HALF = math.sqrt(0.5)


@ti.func
def cosine4_weights_pair(s):
    """(first node, weights at s, first node, weights at s - 1/2) from one cosine and one sine.

    The two node sets of a MAC grid sit half a cell apart. With t = s - floor(s), the shifted
    point has t' = t - 1/2 (same floor) or t + 1/2 (floor one less), and its cosine and sine
    of pi t' / 2 follow from those of pi t / 2 by the angle sum with pi / 4.
    """
    fl = ti.floor(s)
    t = s - fl
    c, sn = ti.cos(0.5 * math.pi * t), ti.sin(0.5 * math.pi * t)
    r = SQRT_HALF
    c2, s2, fl2 = r * (c - sn), r * (sn + c), fl - 1.0
    if t >= 0.5:
        c2, s2, fl2 = r * (c + sn), r * (sn - c), fl
    return (fl - 1.0, 0.25 * ti.Vector([1.0 - sn, 1.0 + c, 1.0 + sn, 1.0 - c]),
            fl2 - 1.0, 0.25 * ti.Vector([1.0 - s2, 1.0 + c2, 1.0 + s2, 1.0 - c2]))


def generic_weights_pair(weights):
    @ti.func
    def pair(s):
        return ti.floor(s) - 1.0, weights(s), ti.floor(s - 0.5) - 1.0, weights(s - 0.5)

    return pair


def generic_weights(phi):
    @ti.func
    def weights(s):
        i0 = ti.floor(s) - 1.0
        return ti.Vector([phi(s - (i0 + a)) for a in ti.static(range(4))])

    return weights


def cosine4_np(r):
    a = np.abs(np.asarray(r, dtype=np.float64))
    return np.where(a < 2.0, 0.25 * (1.0 + np.cos(0.5 * np.pi * a)), 0.0)


def peskin4_np(r):
    a = np.abs(np.asarray(r, dtype=np.float64))
    inner = 0.125 * (3.0 - 2.0 * a + np.sqrt(np.clip(1.0 + 4.0 * a - 4.0 * a * a, 0.0, None)))
    outer = 0.125 * (5.0 - 2.0 * a - np.sqrt(np.clip(-7.0 + 12.0 * a - 4.0 * a * a, 0.0, None)))
    return np.where(a <= 1.0, inner, np.where(a < 2.0, outer, 0.0))


def _gaussian_constants(sigma_cells: float) -> tuple[float, float, float]:
    """(R sigma, e_R, 1 / Z) in cells for the cut Gaussian of :mod:`tibm.ib.support`."""
    R = support.GAUSSIAN_CUTOFF
    e_R = math.exp(-0.5 * R * R)
    Z = sigma_cells * (math.sqrt(2.0 * math.pi) * math.erf(R / math.sqrt(2.0)) - 2.0 * R * e_R)
    return R * sigma_cells, e_R, 1.0 / Z


def gaussian_np(r, sigma_cells: float):
    """The cut Gaussian at offsets r (cells) for sigma in cells."""
    cut, e_R, inv_Z = _gaussian_constants(sigma_cells)
    a = np.abs(np.asarray(r, dtype=np.float64))
    return np.where(a < cut, (np.exp(-0.5 * (a / sigma_cells) ** 2) - e_R) * inv_Z, 0.0)


def gaussian_weights_pair(sigma_cells: float, n: int):
    """The pair function (see :func:`weights_pair`) of the cut Gaussian, n nodes a set."""
    cut, e_R, inv_Z = _gaussian_constants(sigma_cells)
    half_inv_var = 0.5 / (sigma_cells * sigma_cells)
    offset = float(n // 2 - 1)

    @ti.func
    def weights(s, i0):
        w = ti.Vector([0.0] * n)
        for a in range(n):  # a run-time loop: unrolled, wide stencils compile slowly
            d = s - (i0 + a)
            if ti.abs(d) < cut:
                w[a] = (ti.exp(-half_inv_var * d * d) - e_R) * inv_Z
        return w

    @ti.func
    def pair(s):
        i0, i0_half = ti.floor(s) - offset, ti.floor(s - 0.5) - offset
        return i0, weights(s, i0), i0_half, weights(s - 0.5, i0_half)

    return pair


DELTA_KERNELS = {"cosine4": (cosine4, cosine4_np), "peskin4": (peskin4, peskin4_np)}
WEIGHT_PAIRS = {"cosine4": cosine4_weights_pair, "peskin4": generic_weights_pair(generic_weights(peskin4))}


def get(name: str):
    """(taichi_func, numpy_func) for a grid-tied kernel name; ValueError naming the valid ones."""
    try:
        return DELTA_KERNELS[name]
    except KeyError:
        raise ValueError(f"ib.delta: got {name!r}; grid-tied kernels: {', '.join(DELTA_KERNELS)}") from None


def weights_pair(kernel: support.Kernel, spacing: float, n: int):
    """The Taichi function s -> (i0, weights at s, i0', weights at s - 1/2) of ``kernel`` on a
    grid of ``spacing`` (s in cells; i0, i0' the first nodes; n weights each, n the kernel's
    support on the grid, 4 for the grid-tied kernels)."""
    if kernel.grid_tied:
        return WEIGHT_PAIRS[kernel.name]
    return gaussian_weights_pair(kernel.sigma_cells(spacing), n)


def phi_np(kernel: support.Kernel, spacing: float):
    """The NumPy twin of ``kernel`` on a grid of ``spacing``: offsets in cells -> weights."""
    if kernel.grid_tied:
        return DELTA_KERNELS[kernel.name][1]
    sigma_cells = kernel.sigma_cells(spacing)
    return lambda r: gaussian_np(r, sigma_cells)
