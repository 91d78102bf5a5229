"""The one place that initialises Taichi (``ti.init``): architecture and precision.

Called by the CLI and by the tests' conftest, never on import. Taichi can be initialised
once per process with one default float type; a second call with the same settings is a
no-op, a call with other settings resets Taichi (all kernels and fields are rebuilt).
"""

from __future__ import annotations

import numpy as np
import taichi as ti

_current: tuple[str, str] | None = None


def init(arch: str = "cpu", precision: str = "f64") -> str:
    """Initialise Taichi; returns the architecture actually used ("cpu" or "cuda").

    arch: "cpu", "cuda" or "auto" (CUDA when present, else CPU).
    precision: "f64" or "f32", Taichi's default float type for kernels and fields.
    """
    global _current
    if arch == "auto":
        arch = "cuda" if _has_cuda() else "cpu"
    if _current == (arch, precision):
        return arch
    if _current is not None:
        ti.reset()
    fp = ti.f64 if precision == "f64" else ti.f32
    if arch == "cpu":
        # One thread: at these grid sizes the thread-pool synchronisation of every
        # parallel loop costs more than the arithmetic it would share (numerics.md, section 6).
        ti.init(arch=ti.cpu, default_fp=fp, cpu_max_num_threads=1, log_level=ti.WARN)
    else:
        ti.init(arch=ti.cuda, default_fp=fp, log_level=ti.WARN)
    _current = (arch, precision)
    return arch


def _has_cuda() -> bool:
    try:
        from taichi._lib import core as _ti_core

        return bool(_ti_core.with_cuda())
    except Exception:
        return False


def current() -> tuple[str, str] | None:
    """(arch, precision) in force, or None before init()."""
    return _current


def real_dtype(precision: str):
    return np.float64 if precision == "f64" else np.float32


def serial_loops() -> bool:
    """Whether kernels should run their loops serially (the CPU backend).

    Measured here: a parallel top-level loop costs about 120 us of thread-pool overhead per
    launch even with one thread, against 10-40 us for the same loop serialised; at our grid
    sizes that overhead exceeds the arithmetic. On a GPU the loops stay parallel.
    """
    return _current is None or _current[0] == "cpu"
