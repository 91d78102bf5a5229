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
"""

from __future__ import annotations

import numpy as np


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
