"""A run's output formats, one module each, behind one protocol (:mod:`tibm.output.base`).

``output.formats`` in the scene names them (default ``[hdf5, xdmf]``):

* ``hdf5`` (:mod:`tibm.output.hdf5`): run.h5, appended and flushed at every output; required,
  it is the run's record;
* ``xdmf`` (:mod:`tibm.output.xdmf`): run.xdmf and grid.h5, run.h5 described for ParaView and
  VisIt, written when the run closes.

:func:`open_writers` gives the simulation its writers; adding a format is a module here with a
registered :class:`~tibm.output.base.OutputWriter` and its name among ``output.formats``'
choices in :mod:`tibm.config`.
"""

from __future__ import annotations

from pathlib import Path

from . import hdf5, xdmf  # noqa: F401  (each registers its writer)
from .base import WRITERS, OutputWriter


def open_writers(out_dir: Path, scene, n_filaments: int, n_points: int, grid,
                 continued_at: tuple[int, float] | None = None) -> list[OutputWriter]:
    """The writers of ``scene.output.formats``, in the registry's order, opened on ``out_dir``, or
    going on from a checkpoint at ``continued_at`` = (step, t)."""
    writers: list[OutputWriter] = []
    try:
        for name, cls in WRITERS.items():
            if name in scene.output.formats:
                writers.append(cls.open(out_dir, scene, n_filaments, n_points, grid) if continued_at is None
                               else cls.continued(out_dir, scene, n_filaments, n_points, grid, *continued_at))
    except BaseException:
        for writer in writers:  # the ones opened before the failure
            writer.close()
        raise
    return writers
