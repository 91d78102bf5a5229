"""The one place that initialises Taichi (``ti.init``): architecture and precision.

Called by the CLI and by the tests' conftest, never on import. Taichi can be initialised
once per process with one default float type; a second call with the same settings is a
no-op, a call with other settings resets Taichi (all kernels and fields are rebuilt).
"""

from __future__ import annotations

import functools

import numpy as np
import taichi as ti

_current: tuple[str, str] | None = None


class BackendError(RuntimeError):
    """The requested backend cannot be used on this machine."""

_kernel_caches: list = []


def kernel_cache(builder):
    """Memoise a kernel builder on its (hashable) arguments, for the life of the Taichi runtime.

    Each call of a builder defines new Taichi kernels, and new kernels compile (or at best load
    from the offline cache) on first use; a benchmark or a test that builds many simulations on
    one grid would pay that every time. The cache is emptied when init() resets Taichi.
    """
    cached = functools.lru_cache(maxsize=None)(builder)
    _kernel_caches.append(cached)
    return cached


def flat_arrays(kernel):
    """Call ``kernel`` with every NumPy array argument flattened to 1-D (a view, C order).

    Kernels index such arrays with compile-time row lengths (i * ny + j): a 2-D ndarray's
    strides are run-time values that the generated code reloads at every access, which made
    stencil kernels twice as slow here. A non-contiguous array would be copied by reshape and
    the kernel's writes lost, so it is refused.
    """

    @functools.wraps(kernel)
    def call(*args):
        flat = []
        for a in args:
            if isinstance(a, np.ndarray):
                if not a.flags.c_contiguous:
                    raise ValueError("kernel arrays must be C-contiguous")
                a = a.reshape(-1)
            flat.append(a)
        return kernel(*flat)

    return call


def init(arch: str = "cpu", precision: str = "f64") -> str:
    """Initialise Taichi; returns the architecture actually used ("cpu" or "cuda").

    arch: "cpu", "cuda" or "auto" (CUDA when present, else CPU).
    precision: "f64" or "f32", Taichi's default float type for kernels and fields.
    """
    global _current
    if arch == "auto":
        arch = "cuda" if _has_cuda() else "cpu"
    elif arch == "cuda" and not _has_cuda():
        raise BackendError("backend.arch: got 'cuda', but this Taichi finds no CUDA device here; use cpu or auto")
    if _current == (arch, precision):
        return arch
    if _current is not None:
        ti.reset()
        for cache in _kernel_caches:
            cache.cache_clear()
    _keep_freed_memory()
    fp = ti.f64 if precision == "f64" else ti.f32
    if arch == "cpu":
        # One thread: at these grid sizes the thread-pool synchronisation of every
        # parallel loop costs more than the arithmetic it would share (numerics.md, section 6).
        ti.init(arch=ti.cpu, default_fp=fp, cpu_max_num_threads=1, log_level=ti.WARN)
    else:
        ti.init(arch=ti.cuda, default_fp=fp, log_level=ti.WARN)
    _current = (arch, precision)
    return arch


def _keep_freed_memory() -> None:
    """Ask glibc to keep freed memory instead of returning it to the system.

    The FFT solves allocate temporaries of 0.5-2 MB at every call. By default glibc serves
    such blocks with mmap and unmaps them on free, so each call pays page faults on fresh
    memory: measured here, an rfft/irfft pair at 512x128 took 672 us that way and 286 us with
    the thresholds raised. Linux/glibc only; elsewhere this does nothing.
    """
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return
    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
    libc.mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024)
    libc.mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024)


def _has_cuda() -> bool:
    try:
        from taichi._lib import core as _ti_core

        return bool(_ti_core.with_cuda())
    except Exception:
        return False


def real_dtype(precision: str):
    return np.float64 if precision == "f64" else np.float32


def serial_loops() -> bool:
    """Whether kernels should run their loops serially (the CPU backend).

    Measured here: a parallel top-level loop costs about 120 us of thread-pool overhead per
    launch even with one thread, against 10-40 us for the same loop serialised; at our grid
    sizes that overhead exceeds the arithmetic. On a GPU the loops stay parallel.
    """
    return _current is None or _current[0] == "cpu"
