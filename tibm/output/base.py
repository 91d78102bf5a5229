"""The output-writer protocol: what a run's output formats implement, and their registry.

A writer is opened on the run folder when the run starts (:meth:`OutputWriter.open`), or goes on
with the folder's files from a checkpoint (:meth:`OutputWriter.continued`); it receives every
output row (:meth:`write_output`: the time, the step, the filaments' points and the diagnostics,
keyed by run.h5's dataset names) and every field output (:meth:`write_fields`), and is closed
when the run ends however it ends (:meth:`close`). A method a format has nothing to do in is
left as the base class's no-op. The scene's ``output.formats`` names the writers a run opens, in
the registry's order (HDF5 first: the XDMF description reads run.h5 when it closes).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

WRITERS: dict[str, type["OutputWriter"]] = {}  # output.formats value -> writer class, in order


def register(cls: type["OutputWriter"]) -> type["OutputWriter"]:
    """Class decorator: enter a writer under its ``name`` (the value of ``output.formats``)."""
    WRITERS[cls.name] = cls
    return cls


def output_time(t: float) -> float:
    """The time an output is written at: the step's time to 12 significant digits. The steps'
    sum carries round-off (0.5000000000000003 after 800 steps of 6.25e-4); written rounded, an
    output time is the decimal one types (``ds.sel(time=0.5)``), off the exact sum by 1e-12 of it."""
    return float(f"{t:.12g}")


class OutputWriter:
    """One output format of a run folder (see the module docstring).

    ``open`` and ``continued`` take the run folder, the resolved scene, the number of filaments,
    the most points of any filament (shorter ones are NaN-padded in every row) and the grid
    (:class:`tibm.grid.Grid`). Errors of writing are :class:`tibm.files.OutputError`, which stop
    the run with everything written so far kept."""

    name = ""  # the value of output.formats

    def __init__(self, out_dir: Path):
        self.dir = Path(out_dir)

    @classmethod
    def open(cls, out_dir: Path, scene, n_filaments: int, n_points: int, grid) -> "OutputWriter":
        return cls(out_dir)

    @classmethod
    def continued(cls, out_dir: Path, scene, n_filaments: int, n_points: int, grid, step: int,
                  t: float) -> "OutputWriter":
        """The writer of a run that goes on from a checkpoint at ``step``, ``t``: by default a new
        one (a format that keeps rows must keep those up to the checkpoint and drop later ones)."""
        return cls.open(out_dir, scene, n_filaments, n_points, grid)

    def write_output(self, values: dict[str, Any]) -> None:
        """One output row: dataset name -> value (time, step, filaments/..., diagnostics/...)."""

    def write_fields(self, t: float, fields: dict[str, np.ndarray]) -> None:
        """One field output at time ``t``: u, v, p and vorticity on their places of the grid."""

    def close(self) -> None:
        """The run ended (finished, interrupted, diverged or failed)."""
