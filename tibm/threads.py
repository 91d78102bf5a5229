"""How many threads a process's FFTs use (``TIBM_THREADS``). No Taichi here: the sweep's
parent process reads it too.

Taichi's loops stay serial on the CPU (:func:`tibm.backend.serial_loops`); the FFTs along x
(:mod:`tibm.fluid.fourier`), about a third of a step, gain from a second thread: measured here,
an rfft along x at 512x128 took 190 us on one thread and 125 us on two (1024x256: 950 and 600
us), with the same result to the last bit. A run uses every core it may run on; a sweep sets
TIBM_THREADS for its cases to the cores over its workers, so that two cases never share a core.
"""

from __future__ import annotations

import os

VARIABLE = "TIBM_THREADS"
_fft_threads: int | None = None


def available_cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not Linux
        return os.cpu_count() or 1


def fft_threads() -> int:
    """TIBM_THREADS when set, else :func:`available_cores`; read once. ValueError for a value
    that is not a whole number of at least 1."""
    global _fft_threads
    if _fft_threads is None:
        text = os.environ.get(VARIABLE, "").strip()
        try:
            n = int(text) if text else available_cores()
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"{VARIABLE}: got {text!r}; a whole number of threads, at least 1 "
                             "(unset: every core this process may run on)")
        _fft_threads = n
    return _fft_threads
