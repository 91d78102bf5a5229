"""What the benchmark sections share: the paper's pair as a scene, a timed run and a markdown
table (no section imports another; the observed order and Richardson limit of a grid sequence
are tibm.analysis.convergence's)."""

from __future__ import annotations

import time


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


def table(title: str, intro: str, columns: list[str], rows: list[str]) -> list[str]:
    """A markdown section: heading, a sentence, a table."""
    return [f"## {title}\n", f"{intro}\n", "| " + " | ".join(columns) + " |", "|---" * len(columns) + "|",
            *rows, ""]


# -------------------------------------------------------------------------- sections
# Each section: how it runs (the record it returns goes into bench.json under its name, dated)
# and how bench.md shows that record; the registry SECTIONS below ties them to a name.
