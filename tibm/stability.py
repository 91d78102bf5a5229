"""Time-step limits of the active terms, ``time.dt: auto``, and the stability estimates a fixed
dt is checked against before a run (:func:`dt_warnings`).

Estimates (forward-Euler structure forces, 2-D line mobility
1/(4 mu |k|), cut off at k = pi/h by the delta kernel):

    advection (Navier-Stokes only)   dt < CFL h / u_max
    each force term, explicit        its ForceTerm.explicit_limit (tibm.ib.forces): stretching
                                     8 mu h / (pi Ks), bending 8 mu h^3 / (pi^3 Kb), the
                                     orientation tie min(2 / (Kt ds M_r), 8 mu h / (pi Kt))

The viscous terms are implicit (no limit). With the implicit and damped couplings the filament
limits do not apply (:mod:`tibm.coupling`); the advective limit remains, and so does a
displacement limit: a point should not cross more than a fraction of a cell per step, or the
interpolated velocity no longer belongs to the path it follows. u_max is the largest speed
at t = 0 (wall speeds for shear flow, the amplitude for the Taylor-Green vortex).

``dt: auto`` takes the CFL limit above, an accuracy choice. The warnings take the step's own
advective stability limit instead (:func:`advection_stability_limit`), far above it at the
paper's viscosity: the shipped scenes run at 1.3 times the CFL limit and are stable.
"""

from __future__ import annotations

import math

import numpy as np

from .config import Scene
from .grid import Grid
from .ib.support import Kernel

AUTO_CFL = 0.5  # fraction of a cell a fluid parcel or filament point may cross per step
EXPLICIT_SAFETY = 0.5  # fraction of the explicit filament estimates used by dt: auto


def u_max(scene: Scene) -> float:
    speeds = [abs(s) for s in scene.wall_speeds]
    if scene.flow.initial == "taylor-green":
        speeds.append(abs(scene.flow.amplitude))
    return max(speeds + [0.0])


def limits(scene: Scene) -> dict[str, float]:
    """Each active term's step limit (seconds of simulated time); inf where none applies."""
    h = Grid.from_scene(scene).h
    out = {}
    um = u_max(scene)
    out["advection (CFL)"] = AUTO_CFL * h / um if um > 0 else math.inf
    if scene.filaments and scene.ib.coupling == "explicit":
        out.update({name: EXPLICIT_SAFETY * dt for name, dt in explicit_force_limits(scene).items()})
    return out


def explicit_force_limits(scene: Scene) -> dict[str, float]:
    """Each force term's explicit step limit (its ForceTerm.explicit_limit, the smallest over
    the filaments), named 'term (explicit)'; inf for a term no filament uses."""
    from .ib.forces import TERMS  # Taichi: the terms' modules hold their kernels

    h = Grid.from_scene(scene).h
    mu = scene.fluid.mu
    kernel = Kernel.from_ib(scene.ib)
    sigma = 0.5 * h if kernel.grid_tied else kernel.sigma  # a 4-point kernel: about half a cell
    coefficient = {"ks": lambda f: f.stretching, "kb": lambda f: f.bending,
                   "kt": lambda f: f.tie}
    out = {}
    for name, term in TERMS.items():
        if name == "tie" and scene.ib.cross_section != "rotlet":
            continue  # force-only points have no orientation to tie (and their tie is unresolved)
        limits = [term.explicit_limit(float(coefficient[term.coefficient](f)), f.length / (f.points - 1), mu, h, sigma)
                  for f in scene.filaments if coefficient[term.coefficient](f) > 0]
        out[f"{name} (explicit)"] = min(limits, default=math.inf)
    return out


def choose_dt(scene: Scene) -> tuple[float, str]:
    """(dt, why): the scene's dt, or for dt: auto the smallest limit, capped at time.dt_max."""
    if scene.time.dt != "auto":
        return float(scene.time.dt), "time.dt"
    lim = limits(scene)
    name, value = min(lim.items(), key=lambda kv: kv[1])
    if value >= scene.time.dt_max:
        return scene.time.dt_max, "time.dt_max"
    return value, name


# -- what a fixed dt risks ------------------------------------------------------------------
GROWTH_TOLERANCE = 1e-6  # a mode amplified by at most this a step is stable in practice (doubles in 7e5 steps)


def two_stage_amplification(c: float, d: float, n: int = 4096) -> float:
    """The largest amplification a step of the two-stage scheme gives a Fourier mode of the 1-D
    advection-diffusion model u_t + a u_x = nu u_xx (central differences; advection explicit in
    both stages, the viscous term backward Euler in the half step and Crank-Nicolson in the full
    one, as :mod:`tibm.timestep`), over the wavenumbers theta = k h in (0, pi]:

        z = i c sin(theta),  w = -4 d sin^2(theta / 2),  c = a dt / h,  d = nu dt / h^2,
        u* = (1 + z/2) / (1 - w/2),   g = (1 + w/2 + z u*) / (1 - w/2).

    Without viscosity |g|^2 = 1 + |z|^4 / 4: explicit central advection alone is never quite
    stable, and what keeps it stable is the viscous damping of the same modes."""
    theta = np.linspace(np.pi / n, np.pi, n)
    z = 1j * c * np.sin(theta)
    w = -4.0 * d * np.sin(0.5 * theta) ** 2
    g = (1.0 + 0.5 * w + z * (1.0 + 0.5 * z) / (1.0 - 0.5 * w)) / (1.0 - 0.5 * w)
    return float(np.max(np.abs(g)))


def advection_stability_limit(u: float, nu: float, h: float, dt_ceiling: float = 10.0) -> float:
    """The largest dt (up to dt_ceiling) at which no mode of the two-stage step grows by more
    than GROWTH_TOLERANCE a step (:func:`two_stage_amplification`), by bisection from the first
    unstable dt of a doubling scan; inf if none up to dt_ceiling."""
    stable = lambda dt: two_stage_amplification(u * dt / h, nu * dt / h**2) <= 1.0 + GROWTH_TOLERANCE  # noqa: E731
    lo = 1e-3 * h / u
    if not stable(lo):
        return lo
    hi = lo
    while stable(hi):
        if hi > dt_ceiling:
            return math.inf
        lo, hi = hi, 2.0 * hi
    for _ in range(40):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def stability_estimates(scene: Scene) -> dict[str, float]:
    """Each active explicit term's stability estimate without a safety factor: the dt above which
    a fixed step is expected to diverge. Advection (Navier-Stokes): the two-stage step's
    von Neumann limit at the largest speed (:func:`advection_stability_limit`), which at the
    paper's viscosity lies far above the CFL limit; with explicit forces, the filament
    estimates of the module docstring."""
    h = Grid.from_scene(scene).h
    out = {}
    um = u_max(scene)
    if scene.fluid.model == "navier-stokes" and um > 0:
        out["advection (two-stage step)"] = advection_stability_limit(um, scene.fluid.mu / scene.fluid.rho, h)
    if scene.filaments and scene.ib.coupling == "explicit":
        out.update(explicit_force_limits(scene))
    return out


def dt_warnings(scene: Scene, dt: float) -> list[str]:
    """One line for each stability estimate a fixed time.dt exceeds, naming the term and the dt it allows."""
    if scene.time.dt == "auto":
        return []
    return [f"time.dt = {dt:g} is above the stability estimate of {name}, {limit:.3g}; expect the run to "
            f"diverge, or use time.dt <= {limit:.2g} (or time.dt: auto)"
            for name, limit in stability_estimates(scene).items() if dt > limit]
