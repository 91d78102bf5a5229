"""The numerical kernels the ML stage's results depend on, pinned so that a report rebuilds the
same on another machine.

The honest protocol's network (scikit-learn's MLPClassifier, L-BFGS) amplifies the last bits of
its arithmetic over its iterations, and two libraries pick their kernels by the CPU:

* OpenBLAS, for the matrix products. On a 2-vCPU AMD EPYC with AVX2 (OpenBLAS picks its Haswell
  kernels) the paper sweep's nested-CV accuracy is 0.868; the same run with OpenBLAS's
  Sandybridge kernels (``OPENBLAS_CORETYPE=Sandybridge``) gives 0.872 and other ANN rows.
* NumPy, for its element-wise loops (exp, tanh, ...). On a 2-vCPU AMD EPYC with AVX-512
  (Zen 5; OpenBLAS still picks Haswell) NumPy's AVX-512 loops give 0.872 too; with them switched
  off (``NPY_DISABLE_CPU_FEATURES``) the run gives 0.868, the AVX2 machine's results.json to
  the byte. Switching off the AVX2 and FMA3 loops on the AVX2 machine changed nothing.

:func:`pin` fixes both for the commands that train or ask the classifiers (``ml``, ``study``,
``predict``): OpenBLAS's Haswell kernels and NumPy's loops up to AVX2 (x86-64-v3), on x86-64.
It must run before NumPy is imported (``python -m tibm`` calls it first); joblib's worker
processes inherit it. A machine without AVX2 cannot run those kernels, and there the results
may differ.
"""

import os
import platform
import re
import sys

COMMANDS = ("ml", "study", "predict")
OPENBLAS_CORETYPE = "Haswell"
# NumPy's dispatch targets above x86-64-v3 (AVX2, FMA3): NumPy 2.4 groups them as X86_V4 and
# names its AVX-512 extensions; the releases before name each AVX-512 set. A name a release
# does not dispatch would cost an ImportWarning (an error under -W error), hence one list each.
NUMPY_ABOVE_AVX2 = "X86_V4 AVX512_ICL AVX512_SPR"
NUMPY_BEFORE_2_4_ABOVE_AVX2 = ("AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL "
                               "AVX512_ICL AVX512_SPR")


def numpy_above_avx2() -> str:
    """The names for the installed NumPy, its release read from its metadata (not imported)."""
    from importlib.metadata import version

    release = tuple(int(part) for part in re.match(r"(\d+)\.(\d+)", version("numpy")).groups())
    return NUMPY_ABOVE_AVX2 if release >= (2, 4) else NUMPY_BEFORE_2_4_ABOVE_AVX2


def pin(argv: list[str]) -> bool:
    """Pin the kernels if ``argv`` (the command line after ``python -m tibm``) names one of
    COMMANDS and NumPy is not loaded yet; True if pinned."""
    if not argv or argv[0] not in COMMANDS or "numpy" in sys.modules:
        return False
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return False
    os.environ["OPENBLAS_CORETYPE"] = OPENBLAS_CORETYPE
    os.environ["NPY_DISABLE_CPU_FEATURES"] = numpy_above_avx2()
    return True
