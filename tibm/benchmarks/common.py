"""What the benchmark sections share: the paper's pair as a scene, a timed run, the observed
order and Richardson limit of a grid sequence, and a markdown table (no section imports another)."""

from __future__ import annotations

import time

import numpy as np


def paper_pair(nx: int, ny: int, length=0.3, shear=16.0, kb=0.01, dt=1e-4, coupling="implicit",
               precision="f64", arch="cpu", t_end=1.0, solver=None, delta="peskin4", width=None, points=100,
               cross_section="rotlet"):
    """The paper's two-filament scene on an nx x ny grid of the 2 x 0.5 channel.

    The filaments start at -5 deg, in the compressional quadrant, like the shipped scenes
    (docs/scenes.md, "The initial angle"). ``width`` goes with ``delta="gaussian"``."""
    from ..config import validate_scene

    fil = dict(length=length, angle=-5.0, points=points, bending=kb, stretching="auto")
    return validate_scene({
        "name": f"bench_{nx}x{ny}",
        "domain": {"lx": 2.0, "ly": 0.5, "nx": nx, "ny": ny},
        "flow": {"shear_rate": shear},
        "filaments": [{"center": [0.85, 0.25], **fil}, {"center": [1.15, 0.25], **fil}],
        "time": {"t_end": t_end, "dt": dt},
        "ib": {"coupling": coupling, "delta": delta, "cross_section": cross_section}
              | ({"width": width} if width is not None else {}),
        "output": {"interval": 0.005, "field_interval": 0.1},
        "backend": {"arch": arch, "precision": precision},
        "solver": solver or {},
    })


def timed_run(scene, arch, t_end, probe=None):
    """Run ``scene`` to t_end; returns (wall seconds, stepper). probe(stepper) after every step."""
    from ..timestep import TwoStageIB

    s = TwoStageIB(scene, arch=arch)
    dt = float(scene.time.dt)
    n = int(round(t_end / dt))
    start = time.perf_counter()
    for _ in range(n):
        s.step(dt)
        if probe is not None:
            probe(s)
    return time.perf_counter() - start, s


def observed_order(n, v) -> float | None:
    """The order p at which three values v on grids of n cells converge, v_i = v + C n_i^-p:
    the root of (v2 - v1) / (v3 - v2) = (n1^-p - n2^-p) / (n2^-p - n3^-p); None where the
    differences change sign or no p in [0.5, 8] fits (no convergence to speak of)."""
    from scipy.optimize import brentq

    n, v = np.asarray(n, dtype=np.float64), np.asarray(v, dtype=np.float64)
    d1, d2 = v[1] - v[0], v[2] - v[1]
    if d1 * d2 <= 0:
        return None

    def misfit(p):
        a = n ** -p
        return (a[0] - a[1]) / (a[1] - a[2]) - d1 / d2

    lo, hi = 0.5, 8.0
    return float(brentq(misfit, lo, hi)) if misfit(lo) * misfit(hi) < 0 else None


def richardson_limit(n, v, p: float) -> float:
    """The h -> 0 value from the two finest of grids n (cells) with values v at order p."""
    a2, a3 = float(n[-2]) ** -p, float(n[-1]) ** -p
    return float(v[-1] + (v[-1] - v[-2]) * a3 / (a2 - a3))


def table(title: str, intro: str, columns: list[str], rows: list[str]) -> list[str]:
    """A markdown section: heading, a sentence, a table."""
    return [f"## {title}\n", f"{intro}\n", "| " + " | ".join(columns) + " |", "|---" * len(columns) + "|",
            *rows, ""]


# -------------------------------------------------------------------------- sections
# Each section: how it runs (the record it returns goes into bench.json under its name, dated)
# and how bench.md shows that record; the registry SECTIONS below ties them to a name.
