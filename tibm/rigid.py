"""Rigid bodies in steady Stokes shear on the IB grid: rotation rates, periods, Jeffery orbits.

A rigid body is a set of points on the MAC grid of :mod:`tibm.ib.transfer`: boundary markers of
a resolved body (a 4-point kernel and a grid fine across it), or the points of a straight
filament of width w (the Gaussian envelope, with a cross-section or without). In Stokes flow
its motion at orientation phi is instantaneous and linear in the shear: with M = J A S the
points' mobility in steady Stokes flow (:class:`tibm.mobility.GridResponses` on the exact
discrete steady Stokes solve of :mod:`tibm.fluid.stokes`, the walls at rest for the
disturbance),
u_s = G (y - ly / 2) the channel's shear and r_a = X_a - X_c, the generalized forces Lambda
(forces, and torques with a cross-section) and the rigid motion (V, Omega) solve

    M Lambda + J u_s = V + Omega z x r_a      (each point's velocity),
                      = Omega                 (each point's spin, with a cross-section),
    sum_a F_a = 0,   sum_a (r_a x F_a + N_a) = 0   (free of force and torque).

Omega(phi) then gives the orbit: a body with two-fold symmetry has
Omega = -(G / 2)(1 - B cos 2 phi) (Bretherton, J. Fluid Mech. 14 (1962) 284), half period
pi / (G/2 sqrt(1 - B^2)) and effective aspect ratio r_e = sqrt((1 + B) / (1 - B)); an ellipse
of aspect ratio r has B = (r^2 - 1) / (r^2 + 1) (Jeffery, Proc. R. Soc. A 102 (1922) 161), so
r_e = r. :func:`orbit` samples Omega over phi, fits that form, and integrates the half period
directly, t_half = int_0^pi dphi / |Omega(phi)|, so that walls, the grid and the shape may
depart from the form without being assumed away. This is the quasi-steady limit Re_p -> 0 of
the time-dependent runs; inertia (Re_p = rho G L^2 / mu) is absent from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .fluid.stokes import SteadyStokesChannel
from .grid import Grid
from .ib import transfer
from .ib.support import Kernel
from .mobility import GridResponses


@dataclass(frozen=True)
class Body:
    """Points of a rigid body at orientation 0, about its centre; ``dofs`` 3: with orientations."""

    points: np.ndarray  # (P, 2)
    dofs: int
    kernel: Kernel
    name: str = ""

    def placed(self, centre, phi: float) -> np.ndarray:
        """(P, dofs) generalized coordinates turned by phi about ``centre``."""
        c, s = math.cos(phi), math.sin(phi)
        X = self.points @ np.array([[c, s], [-s, c]]) + np.asarray(centre, float)
        if self.dofs == 2:
            return np.ascontiguousarray(X)
        return np.ascontiguousarray(np.column_stack([X, np.full(len(X), phi)]))

    @property
    def radius(self) -> float:
        return float(np.max(np.linalg.norm(self.points, axis=1)))


def _closed_curve(xy: np.ndarray, spacing: float) -> np.ndarray:
    """Points evenly spaced in arc length (about ``spacing`` apart) on the closed polyline xy."""
    seg = np.linalg.norm(np.diff(np.vstack([xy, xy[:1]]), axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(8, int(math.ceil(arc[-1] / spacing)))
    s = np.arange(n) * arc[-1] / n
    closed = np.vstack([xy, xy[:1]])
    return np.column_stack([np.interp(s, arc, closed[:, 0]), np.interp(s, arc, closed[:, 1])])


def ellipse(length: float, aspect: float, spacing: float) -> Body:
    """Boundary markers of an ellipse of axes length and length / aspect (peskin4)."""
    t = np.linspace(0.0, 2 * math.pi, 4096, endpoint=False)
    xy = np.column_stack([0.5 * length * np.cos(t), 0.5 * length / aspect * np.sin(t)])
    return Body(_closed_curve(xy, spacing), 2, Kernel("peskin4"), f"ellipse r = {aspect:g}")


def stadium(length: float, width: float, spacing: float) -> Body:
    """Boundary markers of a stadium (a rectangle with half-disc ends) of that length and width."""
    a, r = 0.5 * (length - width), 0.5 * width
    t = np.linspace(-0.5 * math.pi, 0.5 * math.pi, 1024)
    right = np.column_stack([a + r * np.cos(t), r * np.sin(t)])
    left = -right
    top = np.column_stack([np.linspace(a, -a, 256), np.full(256, r)])
    bottom = -top
    xy = np.vstack([right, top[1:-1], left, bottom[1:-1]])
    return Body(_closed_curve(xy, spacing), 2, Kernel("peskin4"), f"stadium L/w = {length / width:g}")


def filament(length: float, width: float, points: int, cross_section: bool) -> Body:
    """A straight filament of ``points`` points and envelope width w (the Gaussian, sigma = w/4)."""
    from .ib.support import WIDTH_PER_SIGMA

    s = np.linspace(-0.5 * length, 0.5 * length, points)
    return Body(np.column_stack([s, np.zeros(points)]), 3 if cross_section else 2,
                Kernel("gaussian", width / WIDTH_PER_SIGMA),
                f"filament L/w = {length / width:g}, {'rotlet' if cross_section else 'force only'}")


class StokesChannel:
    """A channel (periodic in x, walls at rest for the disturbance) in steady Stokes flow, on
    the MAC grid, for one body at its centre: the stage's responses are kept for the rows the
    body can reach at any orientation (a window), so a tall, fine channel costs memory for
    those rows only."""

    def __init__(self, lx: float, ly: float, nx: int, ny: int, body: Body, mu: float = 1.0):
        self.grid = g = Grid(lx, ly, nx, ny, True)
        self.dtype = np.float64
        self.rho, self.mu = 1.0, mu
        self.body = body
        self.centre = (0.5 * lx + 0.3 * g.dx, 0.5 * ly + 0.2 * g.dy)  # off the nodes' symmetry
        self.fluid = SteadyStokesChannel(g, mu / self.rho, self.rho)
        self.ib = transfer.build(g, body.kernel, body.dofs)
        reach = body.radius + body.kernel.reach(g.dx, g.dy) + 2 * g.dy
        lo = max(0, int(math.floor((self.centre[1] - reach) / g.dy)))
        hi = min(g.v_shape[1], int(math.ceil((self.centre[1] + reach) / g.dy)) + 1)
        if lo == 0 or hi == g.v_shape[1]:
            raise ValueError(f"{body.name}: the body reaches the walls of a channel {ly:g} high")
        self._window = (lo, hi)
        self.responses = None  # made at the first rotation, let go by release()
        xu, yu = g.u_coords()
        self._shear_u = (yu - 0.5 * ly).astype(self.dtype)  # u_s / G on the u faces
        self._zero_v = np.zeros(g.v_shape, self.dtype)

    def release(self) -> None:
        """Let the responses go (the mobility kernel's launch cache no longer holds them); a later
        rotation solves them again."""
        self.ib.mobility.release()
        self.fluid.release()
        self.responses = None

    @property
    def X(self):  # GridResponses reads the point count for its cost estimate only
        return self.body.points

    def mobility(self, phi: float) -> tuple[np.ndarray, np.ndarray]:
        """(Q, M): the body's generalized coordinates at orientation phi and their steady Stokes
        mobility (velocity, and spin, per unit force and torque; (D P x D P), interleaved)."""
        g = self.grid
        Q = self.body.placed(self.centre, phi)
        if self.responses is None:
            self.responses = GridResponses(self, 1.0, 1.0, window=self._window)
        self.responses.ensure(self, Q)
        return Q, self.responses.mobility(self, Q, 1.0 / (self.rho * g.dx * g.dy))

    def rotation(self, phi: float, shear_rate: float = 1.0) -> tuple[float, np.ndarray]:
        """(Omega, V) of the body at orientation phi in the shear G (y - ly / 2)."""
        body = self.body
        Q, M = self.mobility(phi)
        Ub = np.zeros_like(Q)
        self.ib.interpolate(Q, shear_rate * self._shear_u, self._zero_v, Ub)
        P, D = len(Q), body.dofs
        r = Q[:, :2] - Q[:, :2].mean(axis=0)
        n = D * P
        A = np.zeros((n + 3, n + 3))
        A[:n, :n] = M
        rows = D * np.arange(P)
        A[rows, n] = -1.0  # -V_x
        A[rows + 1, n + 1] = -1.0  # -V_y
        A[rows, n + 2] = r[:, 1]  # -Omega z x r = Omega (r_y, -r_x)
        A[rows + 1, n + 2] = -r[:, 0]
        if D == 3:
            A[rows + 2, n + 2] = -1.0
        A[n, rows] = A[n + 1, rows + 1] = 1.0  # force free
        A[n + 2, rows], A[n + 2, rows + 1] = -r[:, 1], r[:, 0]  # torque free
        if D == 3:
            A[n + 2, rows + 2] = 1.0
        rhs = np.zeros(n + 3)
        rhs[:n] = -Ub.ravel()
        sol = np.linalg.solve(A, rhs)
        return float(sol[n + 2]), sol[n:n + 2]


@dataclass(frozen=True)
class Orbit:
    """A body's quasi-steady orbit in shear G from Omega sampled over [0, pi)."""

    angles: np.ndarray
    omega: np.ndarray
    shear_rate: float

    @property
    def bretherton(self) -> float:
        """B of the least-squares fit Omega = -(G/2)(1 - B cos 2 phi) (with a sin 2 phi term)."""
        G = self.shear_rate
        A = np.column_stack([np.ones_like(self.angles), np.cos(2 * self.angles), np.sin(2 * self.angles)])
        c = np.linalg.lstsq(A, -2.0 * self.omega / G, rcond=None)[0]
        return float(-c[1] / c[0])

    @property
    def form_rms(self) -> float:
        """How far Omega departs from the Bretherton form, relative to G / 2 (rms)."""
        A = np.column_stack([np.ones_like(self.angles), np.cos(2 * self.angles)])
        c = np.linalg.lstsq(A, self.omega, rcond=None)[0]
        return float(np.sqrt(np.mean((A @ c - self.omega) ** 2)) / (0.5 * self.shear_rate))

    FINE = 4096  # orientations the interpolated Omega is integrated over

    def _fine(self) -> tuple[np.ndarray, np.ndarray]:
        """(phi, Omega) on a fine grid of [0, pi]: Omega Fourier-interpolated from the samples (a
        low-order trigonometric polynomial for a smooth body; 1 / Omega is not, so it is
        integrated on the fine grid rather than from the samples)."""
        n = len(self.angles)
        coef = np.fft.rfft(self.omega) / n
        fine = np.linspace(0.0, math.pi, self.FINE + 1)
        omega = np.full_like(fine, coef[0].real)
        for k in range(1, len(coef)):
            weight = 1.0 if (n % 2 == 0 and k == n // 2) else 2.0
            omega += weight * (coef[k].real * np.cos(2 * k * fine) - coef[k].imag * np.sin(2 * k * fine))
        return fine, omega

    def _times(self) -> tuple[np.ndarray, np.ndarray]:
        """(phi, t(phi)): the time to turn from 0 to phi, int dphi / |Omega| (trapezoid, fine grid)."""
        fine, omega = self._fine()
        rate = 1.0 / np.abs(omega)
        t = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(fine))])
        return fine, t

    @property
    def half_period(self) -> float:
        """int_0^pi dphi / |Omega(phi)| (inf if the body stops at some orientation)."""
        fine, omega = self._fine()
        if np.any(np.sign(omega) != np.sign(omega[0])):
            return math.inf
        return float(self._times()[1][-1])

    @property
    def stationary_angle(self) -> float | None:
        """The orientation at which the body stops and stays, counter-clockwise from the flow's
        direction in (-pi/2, pi/2] (radians), or None if it turns through every orientation.

        With psi = -phi the clockwise angle, d psi / dt = -Omega: the body comes to rest where
        -Omega falls through zero as psi grows (turning towards it from both sides); walls
        within a body length can make Omega vanish near alignment (a confined body stops)."""
        fine, omega = self._fine()
        rate = -omega  # d psi / dt on psi = fine
        falls = np.nonzero((rate[:-1] > 0.0) & (rate[1:] <= 0.0))[0]
        if len(falls) == 0:
            return None
        k = falls[0]
        psi = fine[k] + (fine[k + 1] - fine[k]) * rate[k] / (rate[k] - rate[k + 1])
        phi = -psi
        return float(phi + math.pi if phi <= -0.5 * math.pi else phi)

    @property
    def aspect(self) -> float:
        """r_e from the half period: pi (r + 1/r) / G = t_half."""
        q = self.half_period * self.shear_rate / math.pi
        return 0.5 * (q + math.sqrt(max(q * q - 4.0, 0.0)))

    def angle_error(self, aspect: float) -> float:
        """max over a half period of |phi(t) - phi_Jeffery(t)| (radians), both from phi = 0 at
        t = 0: phi(t) from Omega, and Jeffery's tan phi = -(1/r) tan(G r t / (r^2 + 1))."""
        fine, t = self._times()
        G = self.shear_rate
        jeffery = np.unwrap(2 * np.arctan(np.tan(G * aspect * t / (aspect**2 + 1)) / aspect)) / 2
        return float(np.max(np.abs(fine - jeffery)))


def orbit(channel: StokesChannel, samples: int = 16, shear_rate: float = 1.0) -> Orbit:
    """Omega at ``samples`` orientations evenly spaced over [0, pi) (turning clockwise: the
    angle decreases; the orbit is reported in |phi|). The channel's responses are released
    after: the mobility kernel's launch cache would otherwise hold them (gigabytes for a fine,
    tall channel) for the life of the process."""
    angles = np.arange(samples) * math.pi / samples
    omega = np.array([channel.rotation(-phi, shear_rate)[0] for phi in angles])
    channel.release()
    return Orbit(angles, omega, shear_rate)
