"""Analytic answers the tests and the benchmark compare against (NumPy only, no Taichi).

* Start-up plane Couette flow between walls at y = 0 (speed ub) and y = H (speed ut), fluid at
  rest at t = 0:
      u(y, t) = ut S(y, t) + ub S(H - y, t),
      S(y, t) = y/H + (2/pi) sum_n ((-1)^n / n) sin(n pi y / H) exp(-n^2 pi^2 nu t / H^2).
* Taylor-Green vortex in a periodic box of side l, k = 2 pi / l:
      u = U sin(kx) cos(ky) e^{-2 nu k^2 t},  v = -U cos(kx) sin(ky) e^{-2 nu k^2 t}.
* Jeffery's orbit (1922) of a rigid body of aspect ratio r_e in u = (G y, 0):
      tan theta(t) = tan(psi_0 - G r_e t / (r_e^2 + 1)) / r_e,  tan psi_0 = r_e tan theta_0,
  period T = 2 pi (r_e + 1/r_e) / G.
* A rigid straight line of regularized Stokeslets (and rotlets) in unbounded 2-D Stokes shear,
  grid-free (:func:`blob_line_bretherton`): the oracle of the filament with a cross-section.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import exp1

EULER_GAMMA = 0.5772156649015329


def blob_mobility(X: np.ndarray, sigma: float, mu: float, rotlets: bool) -> np.ndarray:
    """The grid-free mobility of 2-D Gaussian blobs (force-coupling method) in unbounded Stokes flow.

    Each point spreads its force F (and torque N) through delta_sigma(r) = exp(-r^2 / 2 sigma^2)
    / (2 pi sigma^2) and reads the velocity (and half the vorticity) averaged over the same
    envelope (Maxey & Patel, Int. J. Multiphase Flow 27 (2001) 1603; Lomholt & Maxey, J. Comput.
    Phys. 184 (2003) 381, in 2-D). Two envelopes convolve to one of s^2 = 2 sigma^2, so with
    r = X_a - X_b and x = r^2 / (2 s^2) = r^2 / (4 sigma^2), in closed form:

      velocity from a force  (1 / 4 pi mu) [-(ln r + 1/2 + E1(x)/2 - (1 - e^-x)/(2x)) I
                                            + (1 - (1 - e^-x)/x) r r^T / r^2]
                             (-> the Stokeslet -(ln r) I + r r^T / r^2; at r = 0:
                             -(ln(2 s^2) - gamma)/2 I),
      velocity from a torque N (z x r)(1 - e^-x) / (4 pi mu r^2)   (-> the rotlet N / (4 pi mu r)),
      spin from a force      the transpose of the above (symmetry of the mobility),
      spin from a torque     N e^-x / (16 pi mu sigma^2)   (a torque density n has vorticity
                             n / (2 mu) exactly; at r = 0 the disc of radius 2 sigma's value).

    The 2-D Stokeslet grows as -ln r (the Stokes paradox): the mobility is defined up to a
    constant times I, which does not act on a set of forces that sums to zero, as a free body's
    does. Returns (D P x D P) in interleaved order, D = 3 with rotlets, 2 without.
    """
    X = np.asarray(X, dtype=np.float64)
    P = len(X)
    d = X[:, None, :] - X[None, :, :]
    r2 = np.sum(d * d, axis=-1)
    s2 = 2.0 * sigma * sigma
    x = r2 / (2.0 * s2)
    same = r2 == 0.0
    xs = np.where(same, 1.0, x)
    a = np.where(same, 0.5 * math.log(2.0 * s2) - 0.5 * EULER_GAMMA,
                 0.5 * np.log(np.where(same, 1.0, r2)) + 0.5 + 0.5 * exp1(xs) - (1.0 - np.exp(-xs)) / (2.0 * xs))
    b = np.where(same, 0.0, 1.0 - (1.0 - np.exp(-xs)) / xs)
    rr = np.where(same[..., None, None], 0.0, d[..., :, None] * d[..., None, :] / np.where(same, 1.0, r2)[..., None, None])
    D = 3 if rotlets else 2
    M = np.zeros((P, D, P, D))
    M[:, :2, :, :2] = ((-a[..., None, None] * np.eye(2) + b[..., None, None] * rr) / (4.0 * math.pi * mu)).transpose(0, 2, 1, 3)
    if rotlets:
        g = np.where(same, 0.0, (1.0 - np.exp(-xs)) / np.where(same, 1.0, r2)) / (4.0 * math.pi * mu)
        zxr = np.stack([-d[..., 1], d[..., 0]], axis=-1) * g[..., None]  # z x (X_a - X_b) g
        M[:, :2, :, 2] = zxr.transpose(0, 2, 1)  # velocity of a from the torque of b
        M[:, 2, :, :2] = -zxr  # spin of a from the force of b: z x (X_b - X_a) g
        M[:, 2, :, 2] = np.exp(-x) / (16.0 * math.pi * mu * sigma * sigma)
    return M.reshape(D * P, D * P)


def rigid_rotation(M: np.ndarray, X: np.ndarray, rotlets: bool, shear_rate: float = 1.0) -> float:
    """Omega of a free rigid body of points X with mobility M in the unbounded shear (G y, 0):
    M Lambda + u_s(X_a) = V + Omega z x r_a (and spin Omega), sum F = 0, sum (r x F + N) = 0.
    The shear's spin is -G/2; its velocity averaged over an envelope is its value at the centre."""
    X = np.asarray(X, dtype=np.float64)
    P, D = len(X), 3 if rotlets else 2
    r = X - X.mean(axis=0)
    n = D * P
    A = np.zeros((n + 3, n + 3))
    A[:n, :n] = M
    rows = D * np.arange(P)
    A[rows, n], A[rows + 1, n + 1] = -1.0, -1.0
    A[rows, n + 2], A[rows + 1, n + 2] = r[:, 1], -r[:, 0]
    A[n, rows], A[n + 1, rows + 1] = 1.0, 1.0
    A[n + 2, rows], A[n + 2, rows + 1] = -r[:, 1], r[:, 0]
    rhs = np.zeros(n + 3)
    rhs[rows] = -shear_rate * X[:, 1]
    if rotlets:
        A[rows + 2, n + 2] = -1.0
        A[n + 2, rows + 2] = 1.0
        rhs[rows + 2] = 0.5 * shear_rate
    return float(np.linalg.solve(A, rhs)[n + 2])


def blob_line_bretherton(length: float, sigma: float, points: int, rotlets: bool, mu: float = 1.0) -> float:
    """Bretherton's B of a rigid straight line of ``points`` Gaussian blobs (grid-free, unbounded):
    a line with two-fold symmetry has Omega = -(G/2)(1 - B cos 2 phi), so B follows from Omega
    along (phi = 0) and across (phi = pi/2) the flow. r_e = sqrt((1 + B) / (1 - B)); without
    rotlets B = 1 (a material line) to round-off, whatever sigma."""
    s = np.linspace(-0.5 * length, 0.5 * length, points)
    along = np.column_stack([s, np.zeros(points)])
    across = np.column_stack([np.zeros(points), s])
    o0 = rigid_rotation(blob_mobility(along, sigma, mu, rotlets), along, rotlets)
    o90 = rigid_rotation(blob_mobility(across, sigma, mu, rotlets), across, rotlets)
    return o0 - o90  # -(1/2)(1 - B) + (1/2)(1 + B) with G = 1


def bretherton_aspect(B: float) -> float:
    """r_e = sqrt((1 + B) / (1 - B)) (inf for B >= 1)."""
    return math.sqrt((1.0 + B) / (1.0 - B)) if B < 1.0 else math.inf


def jeffery_half_period(aspect: float, shear_rate: float) -> float:
    """pi (r + 1/r) / G: the time of one flip (a half turn)."""
    return math.pi * (aspect + 1.0 / aspect) / shear_rate


def couette_one_wall(y, t, H, nu, terms: int = 400):
    n = np.arange(1, terms + 1)[:, None]
    y = np.asarray(y, dtype=np.float64)[None, :]
    decay = np.exp(-(n**2) * np.pi**2 * nu * t / H**2)
    return y[0] / H + (2 / np.pi) * np.sum(((-1.0) ** n / n) * np.sin(n * np.pi * y / H) * decay, axis=0)


def couette(y, t, H, nu, ub, ut):
    """Start-up Couette velocity u(y, t) from rest with wall speeds ub (y = 0) and ut (y = H)."""
    y = np.asarray(y, dtype=np.float64)
    return ut * couette_one_wall(y, t, H, nu) + ub * couette_one_wall(H - y, t, H, nu)


def taylor_green(x, y, t, length, nu, amplitude):
    """(u, v) of the decaying Taylor-Green vortex at points (x, y)."""
    k = 2 * np.pi / length
    decay = np.exp(-2 * nu * k**2 * t)
    return (amplitude * np.sin(k * x) * np.cos(k * y) * decay, -amplitude * np.cos(k * x) * np.sin(k * y) * decay)


def jeffery_angle(gt, theta0, re):
    """Jeffery's orientation (radians, from the flow direction) after G t, starting at theta0."""
    psi0 = np.arctan(re * np.tan(theta0))
    return np.arctan(np.tan(psi0 - re * np.asarray(gt) / (re**2 + 1)) / re)
