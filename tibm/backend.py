"""The one place that initialises Taichi (``ti.init``): architecture and precision.

Called by the CLI and by the tests' conftest, never on import. Taichi can be initialised
once per process with one default float type; a second call with the same settings is a
no-op, a call with other settings resets Taichi (all kernels and fields are rebuilt).
"""

from __future__ import annotations

import contextlib
import functools
import io

import numpy as np
import taichi as ti

from . import threads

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
    strides are run-time values that the generated code reloads at every access, which slows
    stencil kernels (docs/performance.md, "What the code's choices rest on"). A non-contiguous
    array would be copied by reshape and the kernel's writes lost, so it is refused. Complex arrays come as their (re, im) pairs.
    Launches go through :class:`prepared`.
    """
    return prepared(kernel, flatten=True)


def _flat_view(a: np.ndarray) -> np.ndarray:
    if not a.flags.c_contiguous:
        raise ValueError("kernel arrays must be C-contiguous")
    a = a.reshape(-1)
    return a.view(a.real.dtype) if np.iscomplexobj(a) else a


_fell_back = False


def _fall_back_once() -> None:
    """Warn, once a process, that kernels launch through Taichi's own (slower) path."""
    global _fell_back
    if not _fell_back:
        _fell_back = True
        import warnings

        warnings.warn(f"tibm: this Taichi ({ti.__version__}) lacks the internals of prepared kernel launches; "
                      "using Taichi's own launch (correct, a little slower)", RuntimeWarning, stacklevel=3)


class prepared:
    """A Taichi kernel whose launches with the same arrays skip Taichi's per-call Python work.

    Taichi 1.7 rebuilds the launch context at every call, a cost per kernel and per NumPy array
    argument that exceeds what many of our kernels compute. The time step calls each kernel with
    the same persistent arrays, so the context (array pointers and shapes) is built once per set
    of arrays and reused; only the scalar arguments are set at each call (the timings:
    docs/performance.md, "What the code's choices rest on").

    The set of arrays is keyed by the identity of the array objects passed, and each cached
    entry holds those objects, so an id cannot be reused while its entry lives and a pointer
    cannot go stale; template arguments (compile-time values) are part of the key. A few sets
    are kept (the oldest dropped first). Used on the CPU backend only and for kernels with
    scalar, ndarray and template parameters and no return value; everything else, and any
    Taichi whose internals differ from 1.7's, goes through Taichi's own launch. ``flatten``: pass arrays as 1-D
    views (see :func:`flat_arrays`).
    """

    ENTRIES = 8

    def __init__(self, kernel, flatten: bool = False):
        functools.update_wrapper(self, kernel)
        self.kernel, self.flatten = kernel, flatten
        # key: ids of the array arguments; value: (the arrays, context, compiled kernel,
        # scalar setters, program)
        self._entries: dict = {}
        # (_usable, below: False where the kernel's parameters can't be read or Taichi's
        # internals turn out not to be as expected: Taichi's own launch then)
        # template parameters are compile-time values: part of the key, not of the context
        try:
            primal = getattr(kernel, "_primal", None)
            from taichi.types.ndarray_type import NdarrayType

            arguments = getattr(primal, "arguments", ())
            self._templates = tuple(i for i, a in enumerate(arguments) if isinstance(a.annotation, ti.template))
            self._arrays = tuple(i for i, a in enumerate(arguments) if isinstance(a.annotation, NdarrayType))
        except (ImportError, AttributeError):  # another Taichi: its own launch
            _fall_back_once()
            self._templates = self._arrays = ()
        self._usable = bool(self._arrays)  # the key needs the array parameters' positions

    def release(self) -> None:
        """Drop the kept launch contexts and with them the arrays they hold (a caller done with
        large arrays it will not pass again: the rigid bodies' grid responses)."""
        self._entries.clear()

    def _key(self, args) -> tuple:
        return tuple([id(args[i]) for i in self._arrays] + [args[i] for i in self._templates])

    def __call__(self, *args):
        key = self._key(args) if self._usable else None
        entry = self._entries.get(key)
        if entry is not None:
            _arrays, ctx, data, setters, prog = entry
            for slot, position, setter, convert in setters:
                setter((slot,), convert(args[position]))
            prog.launch_kernel(data, ctx)
            return None
        flat = [_flat_view(a) if isinstance(a, np.ndarray) else a for a in args] if self.flatten else args
        result = self.kernel(*flat)  # compiles on first use
        if self._usable and _current is not None and _current[0] == "cpu":
            try:
                self._prepare(key, args, flat)
            except (ImportError, AttributeError, TypeError):  # another Taichi version: keep its own launch
                self._usable = False
                _fall_back_once()
        return result

    def _prepare(self, key, args, flat) -> None:
        """Build and keep the launch context for this set of arrays (when the kernel allows)."""
        primal = getattr(self.kernel, "_primal", None)
        if primal is None or primal.return_type is not None or primal.has_print:
            return
        from taichi.lang import impl
        from taichi.types import primitive_types
        from taichi.types.ndarray_type import NdarrayType

        ctx_setters = []
        for position, argument in enumerate(primal.arguments):
            needed = argument.annotation
            if position in self._templates:
                ctx_setters.append("template")
            elif isinstance(needed, NdarrayType) and isinstance(flat[position], np.ndarray):
                ctx_setters.append(None)
            elif id(needed) in primitive_types.real_type_ids:
                ctx_setters.append(("set_arg_float", float))
            elif id(needed) in primitive_types.integer_type_ids and needed in (ti.i32, ti.i64):
                ctx_setters.append(("set_arg_int", int))
            else:
                return  # templates, matrices, unsigned integers: Taichi's own launch
        t_kernel = primal.compiled_kernels[primal.ensure_compiled(*flat)]
        ctx = t_kernel.make_launch_context()
        setters, slot = [], 0  # slot: the parameter's index in the context (templates skipped)
        for position, (setter, a) in enumerate(zip(ctx_setters, flat)):
            if setter == "template":
                continue
            if setter is None:
                ctx.set_arg_external_array_with_shape((slot,), int(a.ctypes.data), a.nbytes, a.shape, 0)
            else:
                setters.append((slot, position, getattr(ctx, setter[0]), setter[1]))
            slot += 1
        prog = impl.get_runtime().prog
        data = prog.compile_kernel(prog.config(), prog.get_device_caps(), t_kernel)
        if len(self._entries) >= self.ENTRIES:
            self._entries.pop(next(iter(self._entries)))
        self._entries[key] = (tuple(args) + tuple(flat), ctx, data, setters, prog)


def init(arch: str = "cpu", precision: str = "f64", quiet: bool = False) -> str:
    """Initialise Taichi; returns the architecture actually used ("cpu" or "cuda").

    arch: "cpu", "cuda" or "auto" (CUDA when present, else CPU).
    precision: "f64" or "f32", Taichi's default float type for kernels and fields.
    quiet: without Taichi's "Starting on arch" line (its version banner is printed on import,
    unless ENABLE_TAICHI_HEADER_PRINT=0, which ``python -m tibm --quiet`` sets).
    """
    global _current
    try:
        threads.fft_threads()  # a bad TIBM_THREADS is an error before anything runs
    except ValueError as exc:
        raise BackendError(str(exc)) from None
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
    with contextlib.redirect_stdout(io.StringIO()) if quiet else contextlib.nullcontext():
        if arch == "cpu":
            # One thread: at these grid sizes the thread-pool synchronisation of every
            # parallel loop costs more than the arithmetic it would share.
            ti.init(arch=ti.cpu, default_fp=fp, cpu_max_num_threads=1, log_level=ti.WARN)
        else:
            ti.init(arch=ti.cuda, default_fp=fp, log_level=ti.WARN)
    _current = (arch, precision)
    return arch


def _keep_freed_memory() -> None:
    """Ask glibc to keep freed memory instead of returning it to the system.

    The FFT solves allocate temporaries of 0.5-2 MB at every call. By default glibc serves
    such blocks with mmap and unmaps them on free, so each call pays page faults on fresh
    memory, which doubles an FFT pair's time (docs/performance.md, "What the code's choices rest
    on"). Linux/glibc only; elsewhere this does nothing.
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
    """Whether a CUDA driver and a CUDA-enabled Taichi are present. The driver library is
    looked for first, so that on a machine without one Taichi is not asked (it would print
    its own "libcuda.so lib not found" warning)."""
    import ctypes

    for name in ("libcuda.so.1", "libcuda.so", "nvcuda.dll"):
        try:
            ctypes.CDLL(name)
            break
        except OSError:
            continue
    else:
        return False
    try:
        from taichi._lib import core as _ti_core

        return bool(_ti_core.with_cuda())
    except Exception:
        return False


def real_dtype(precision: str):
    return np.float64 if precision == "f64" else np.float32


def serial_loops() -> bool:
    """Whether kernels should run their loops serially (the CPU backend).

    A parallel top-level loop pays the thread pool's overhead at every launch, even with one
    thread; at our grid sizes that overhead exceeds the arithmetic (docs/performance.md, "What
    the code's choices rest on"). On a GPU the loops stay parallel.
    """
    return _current is None or _current[0] == "cpu"
