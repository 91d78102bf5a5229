"""The numerical kernels the ML stage's results depend on, pinned so that a report rebuilds the
same on another machine.

The honest protocol's network (scikit-learn's MLPClassifier, L-BFGS) amplifies the last bits of
its matrix products over its iterations, and OpenBLAS picks those products' kernels by the CPU.
On a 2-vCPU AMD EPYC (AVX2; OpenBLAS picks its Haswell kernels) the paper sweep's nested-CV
accuracy is 0.868; the same run with OpenBLAS's Sandybridge kernels
(``OPENBLAS_CORETYPE=Sandybridge``) gives 0.872 and other ANN rows, which is what a second
machine gave. NumPy's own loops, which also dispatch on the CPU, do not matter here: with its
AVX2 and FMA3 loops switched off (``NPY_DISABLE_CPU_FEATURES``) results.json is the same file.

:func:`pin` fixes OpenBLAS's kernels (Haswell's, on x86-64) for the commands that train or ask
the classifiers (``ml``, ``study``, ``predict``). It must run before NumPy is imported
(``python -m tibm`` calls it first); joblib's worker processes inherit it. A machine without
AVX2 cannot run those kernels, and there the results may differ.
"""

import os
import platform
import sys

COMMANDS = ("ml", "study", "predict")
OPENBLAS_CORETYPE = "Haswell"


def pin(argv: list[str]) -> bool:
    """Pin the kernels if ``argv`` (the command line after ``python -m tibm``) names one of
    COMMANDS and NumPy is not loaded yet; True if pinned."""
    if not argv or argv[0] not in COMMANDS or "numpy" in sys.modules:
        return False
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return False
    os.environ["OPENBLAS_CORETYPE"] = OPENBLAS_CORETYPE
    return True
