"""tibm: flexible filaments in shear flow by the immersed boundary method, in Taichi.

Importing tibm does not import or initialise Taichi; ``tibm.backend.init`` does that, and
the CLI calls it. ``load_run(DIR)`` reads a saved run as NumPy arrays plus its scene.
"""

__version__ = "0.1.0"


def load_run(path, fields: bool = True):
    """Read a run folder (scene.yaml, run.h5, summary.json); see :mod:`tibm.io`."""
    from .io import load_run as _load_run

    return _load_run(path, fields=fields)


__all__ = ["__version__", "load_run"]
