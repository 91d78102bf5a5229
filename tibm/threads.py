"""How many threads a process's FFTs use (``TIBM_THREADS``, default 1). No Taichi here: the
sweep's parent process may read it too.

Taichi's loops stay serial on the CPU (:func:`tibm.backend.serial_loops`); the FFTs along x
(:mod:`tibm.fluid.fourier`) can take more threads, which pays on fine grids only (the timings:
docs/performance.md, "What the code's choices rest on"). Two
threads split the columns of an array differently, and an odd column count (v has ny + 1) then
changes the transforms in the last bits (4e-15 at 512x129): a run is reproducible to the bit
only at the same thread count, so the default is one, everywhere, and more is a choice for a
lone run on a fine grid.
"""

from __future__ import annotations

import os

VARIABLE = "TIBM_THREADS"
_fft_threads: int | None = None


def fft_threads() -> int:
    """TIBM_THREADS when set, else 1; read once. ValueError for a value that is not a whole
    number of at least 1."""
    global _fft_threads
    if _fft_threads is None:
        text = os.environ.get(VARIABLE, "").strip()
        try:
            n = int(text) if text else 1
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"{VARIABLE}: got {text!r}; a whole number of threads, at least 1 (unset: 1)")
        _fft_threads = n
    return _fft_threads
