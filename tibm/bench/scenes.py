"""The scenes the benchmark sections run: the paper's pair in the 2 x 0.5 channel."""

from __future__ import annotations


from ..grid import Grid

PAPER_WIDTH = 0.016  # the paper scenes' filament width (the study tier's)
PAPER_CHANNEL = (2.0, 0.5)  # lx, ly: the paper's channel, walls at y = 0 and ly


def paper_grid(nx: int, ny: int) -> Grid:
    """The paper channel's grid at nx x ny (the geometry :func:`paper_pair` runs on)."""
    return Grid(*PAPER_CHANNEL, nx, ny, True)


def paper_pair(nx: int, ny: int, length=0.3, shear=16.0, kb=0.01, dt=1e-4, coupling="implicit",
               precision="f64", arch="cpu", t_end=1.0, solver=None, delta="peskin4", width=None, points=100,
               cross_section="rotlet"):
    """The paper's two-filament scene on an nx x ny grid of the 2 x 0.5 channel.

    The filaments start at -5 deg, in the compressional quadrant, like the shipped scenes
    (docs/scenes.md, "The initial angle"). ``width`` goes with ``delta="gaussian"``."""
    from ..scene_file import validate_scene

    fil = dict(length=length, angle=-5.0, points=points, bending=kb, stretching="auto")
    return validate_scene({
        "name": f"bench_{nx}x{ny}",
        "domain": {"lx": PAPER_CHANNEL[0], "ly": PAPER_CHANNEL[1], "nx": nx, "ny": ny},
        "flow": {"shear_rate": shear},
        "filaments": [{"center": [0.85, 0.25], **fil}, {"center": [1.15, 0.25], **fil}],
        "time": {"t_end": t_end, "dt": dt},
        "ib": {"coupling": coupling, "delta": delta, "cross_section": cross_section}
              | ({"width": width} if width is not None else {}),
        "output": {"interval": 0.005, "field_interval": 0.1},
        "backend": {"arch": arch, "precision": precision},
        "solver": solver or {},
    })
