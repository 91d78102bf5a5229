"""What the benchmark sections time with: the median of repeated calls, a timed run, and the
NumPy 5-point Laplacian sweep each section reports its times against (so that the figures
compare across machines)."""

from __future__ import annotations

import statistics
import time

import numpy as np


def median_time(fn, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def numpy_laplacian_time(nx: int, ny: int, repeats: int = 200) -> float:
    """Median time of one periodic 5-point Laplacian sweep in NumPy on an (nx, ny) array."""
    a = np.random.default_rng(0).standard_normal((nx, ny))
    out = np.empty_like(a)

    def sweep():
        np.multiply(a, -4.0, out=out)
        out[1:] += a[:-1]
        out[:-1] += a[1:]
        out[:, 1:] += a[:, :-1]
        out[:, :-1] += a[:, 1:]

    sweep()
    return median_time(sweep, repeats)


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
