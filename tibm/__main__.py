"""python -m tibm: see tibm.cli. A Ctrl-C that lands before the run's own handler is installed
(while Python and Taichi import) still exits 130, the interrupted status, not 1."""

import os
import sys

if getattr(sys.modules.get("tibm"), "__file__", None) is None:
    # Started from a folder that holds a folder named tibm (a clone, say) while the package is
    # installed through an import hook: Python took that folder for a namespace package named
    # tibm. Import the package this file belongs to instead.
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    del sys.modules["tibm"]
    import tibm  # noqa: F401

from .reproducible import pin  # noqa: E402  (before NumPy loads: the ML stage's kernels)

pin(sys.argv[1:])

try:
    from .cli import main

    raise SystemExit(main())
except KeyboardInterrupt:
    raise SystemExit(130) from None
