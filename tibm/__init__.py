"""tibm: flexible filaments in shear flow by the immersed boundary method, in Taichi.

Importing tibm does not import or initialise Taichi; running a scene does. The Python interface
(:mod:`tibm.api`, docs/api.md) mirrors the command line::

    scene = tibm.scene("scenes/demo.yaml", {"time.t_end": 0.1})
    result = tibm.run(scene, "renders/demo")      # or out=None: in memory
    tibm.continue_run("renders/demo", t_end=0.2)
    tibm.analyze("renders/demo")
    tibm.render_movie("renders/demo", field="speed")    # and tibm.figures(DIR, times)
    run = tibm.load_run("renders/demo")           # NumPy arrays plus the scene
    run.to_xarray()                               # an xarray.Dataset; tibm.open_sweep(DIR) for a sweep
"""

from .version import __version__

_API = ("scene", "run", "continue_run", "analyze", "render_movie", "figures", "scenes_dir", "RunResult", "RunRefused")


def load_run(path, fields: bool = True):
    """Read a run folder (scene.yaml, run.h5, summary.json); see :mod:`tibm.io`."""
    from .io import load_run as _load_run

    return _load_run(path, fields=fields)


def open_sweep(sweep_dir):
    """A sweep folder's dataset.csv (and series.h5) as an ``xarray.Dataset`` over (case,
    filament), :func:`tibm.analysis.dataset.sweep_xarray` (needs xarray)."""
    from .analysis.dataset import sweep_xarray

    return sweep_xarray(sweep_dir)


def __getattr__(name):  # the interface loads on first use: ``import tibm`` stays light
    if name in _API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'tibm' has no attribute {name!r}")


def __dir__():  # the interface is listed though it loads on first use
    return sorted(set(globals()) | set(__all__))


__all__ = ["__version__", "load_run", "open_sweep", *_API]
