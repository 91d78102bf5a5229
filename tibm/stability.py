"""Time-step limits of the active terms, and ``time.dt: auto``.

Estimates (forward-Euler structure forces, 2-D line mobility
1/(4 mu |k|), cut off at k = pi/h by the delta kernel):

    advection (Navier-Stokes only)   dt < CFL h / u_max
    stretching, explicit coupling    dt < 8 mu h / (pi Ks)
    bending, explicit coupling       dt < 8 mu h^3 / (pi^3 Kb)

The viscous terms are implicit (no limit). With the implicit and damped couplings the filament
limits do not apply (:mod:`tibm.coupling`); the advective limit remains, and so does a
displacement limit: a point should not cross more than a fraction of a cell per step, or the
interpolated velocity no longer belongs to the path it follows. u_max is the largest speed
at t = 0 (wall speeds for shear flow, the amplitude for the Taylor-Green vortex).
"""

from __future__ import annotations

import math

from .config import Scene

AUTO_CFL = 0.5  # fraction of a cell a fluid parcel or filament point may cross per step
EXPLICIT_SAFETY = 0.5  # fraction of the explicit filament estimates used by dt: auto


def u_max(scene: Scene) -> float:
    speeds = [abs(s) for s in scene.wall_speeds]
    if scene.flow.initial == "taylor-green":
        speeds.append(abs(scene.flow.amplitude))
    return max(speeds + [0.0])


def limits(scene: Scene) -> dict[str, float]:
    """Each active term's step limit (seconds of simulated time); inf where none applies."""
    d = scene.domain
    h = min(d.dx, d.dy)
    mu = scene.fluid.mu
    out = {}
    um = u_max(scene)
    out["advection (CFL)"] = AUTO_CFL * h / um if um > 0 else math.inf
    if scene.filaments and scene.ib.coupling == "explicit":
        ks = max(f.stretching for f in scene.filaments)
        kb = max(f.bending for f in scene.filaments)
        out["stretching (explicit)"] = EXPLICIT_SAFETY * 8 * mu * h / (math.pi * ks)
        out["bending (explicit)"] = EXPLICIT_SAFETY * 8 * mu * h**3 / (math.pi**3 * kb) if kb > 0 else math.inf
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
