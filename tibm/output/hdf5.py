"""The run folder's HDF5 file, run.h5 (``output.formats: hdf5``, always on: it is the run's record,
what the analysis, ``continue`` and ``render`` read).

run.h5 is appended and flushed at every output, so a run stopped at any moment keeps
everything up to its last output. Layout (T outputs, Tf field outputs, F filaments, N the
most points of any filament, shorter filaments padded with NaN):

=============================  ==================  ===========================================
dataset                        shape               meaning
=============================  ==================  ===========================================
time                           (T,)                simulation time of each output
step                           (T,)                step number of each output
filaments/points               (T, F, N, 2)        point positions (unwrapped in x)
filaments/orientation          (T, F, N)           each point's cross-section angle psi
                                                   (radians, unwrapped; ib.cross_section:
                                                   rotlet only)
diagnostics/max_divergence     (T,)                max |D u| over cells
diagnostics/max_speed          (T,)                max |u|, |v| over faces
diagnostics/kinetic_energy     (T,)                rho/2 sum (u^2 + v^2) dx dy
diagnostics/elastic_energy     (T, F)              the force terms' energy per filament
diagnostics/length_change      (T, F)              L(t) / L0 - 1 per filament
fields/time                    (Tf,)               time of each field output
fields/u                       (Tf, nx, ny)        u at x-faces (i dx, (j+1/2) dy)
fields/v                       (Tf, nx, ny+1)      v at y-faces ((i+1/2) dx, j dy); ny rows if
                                                   y is periodic
fields/p                       (Tf, nx, ny)        pressure at cell centres
fields/vorticity               (Tf, nx, ny+1)      dv/dx - du/dy at corners (i dx, j dy)
=============================  ==================  ===========================================

Root attributes: lx, ly, nx, ny, dx, dy, walls, tibm_version.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..files import RUN_FILE, OutputError, open_h5, output_failure
from ..version import __version__
from .base import OutputWriter, register


# HDF5 files whose write failed: kept referenced, never closed or freed. After a failed write
# HDF5 (1.14, SWMR) crashes the process when the file's objects are released, at the latest at
# exit; the command line ends the process without that clean-up (os._exit) when this is not empty.
ABANDONED: list = []
SPACE_MARGIN = 256 << 10  # bytes beyond the outputs' chunks that HDF5 may need for its metadata


def abandoned(path: Path) -> bool:
    """Whether this process abandoned the HDF5 file at ``path`` after a failed write (:data:`ABANDONED`):
    nothing else may open it (releasing its objects can crash HDF5), and nothing describes it."""
    return any(Path(h5.filename).resolve() == Path(path).resolve() for h5, _ in ABANDONED)


@register
class RunWriter(OutputWriter):
    """Creates run.h5 in the run folder and appends outputs to it as the simulation goes.

    Before each output the free space is checked against what it can take: a whole new chunk of
    each dataset it appends to, plus SPACE_MARGIN:
    short of it, OutputError is raised with run.h5 intact and closed normally, as it was after
    the last complete output. A write that fails all the same (the disk filled meanwhile) raises
    OutputError too; run.h5 then holds the outputs flushed before it, and the file is abandoned
    (:data:`ABANDONED`).
    """

    name = "hdf5"

    def __init__(self, out_dir: Path, scene, n_filaments: int, n_points: int, grid):
        super().__init__(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        # libver "latest" + SWMR: the file stays readable while it is written (and after a kill:
        # SWMR orders its writes so that a reader never sees a half-written structure)
        self.h5 = h5py.File(self.dir / RUN_FILE, "w", libver="latest")
        a = self.h5.attrs
        a.update(lx=grid.lx, ly=grid.ly, nx=grid.nx, ny=grid.ny, dx=grid.dx, dy=grid.dy,
                 walls=grid.walls, tibm_version=__version__)
        self._series: dict[str, h5py.Dataset] = {}
        self._abandoned = False
        self._make("time", ())
        self._make("step", (), dtype=np.int64)
        for name in ("max_divergence", "max_speed", "kinetic_energy"):
            self._make(f"diagnostics/{name}", ())
        if n_filaments:
            self._make("filaments/points", (n_filaments, n_points, 2))
            if scene.ib.cross_section == "rotlet":  # each point's orientation psi (radians, unwrapped)
                self._make("filaments/orientation", (n_filaments, n_points))
            self._make("diagnostics/elastic_energy", (n_filaments,))
            self._make("diagnostics/length_change", (n_filaments,))
        self._fields = scene.output.field_interval > 0
        if self._fields:
            self._make("fields/time", ())
            for name, shape in (("u", grid.u_shape), ("v", grid.v_shape), ("p", grid.p_shape),
                                ("vorticity", grid.corner_shape)):
                self._make(f"fields/{name}", shape)
        self.h5.swmr_mode = True
        self.h5.flush()

    @classmethod
    def open(cls, out_dir: Path, scene, n_filaments: int, n_points: int, grid) -> "RunWriter":
        return cls(out_dir, scene, n_filaments, n_points, grid)

    @classmethod
    def continued(cls, out_dir: Path, scene, n_filaments: int, n_points: int, grid, step: int, t: float):
        """A writer that goes on with the run folder's run.h5 from a checkpoint at ``step``, ``t``.

        The outputs up to the checkpoint (step <= ``step``, field outputs at t <= ``t``) are kept,
        later ones (written after the checkpoint by a run that was then killed) dropped. The file
        is rewritten rather than reopened: a file a killed process had open for SWMR writing
        cannot be opened for writing again. The old file is kept as run.h5.old until the copy is
        complete, and a continuation that finds run.h5.old copies from it.
        """
        out_dir = Path(out_dir)
        path, old = out_dir / RUN_FILE, out_dir / f"{RUN_FILE}.old"
        if not old.exists():
            os.replace(path, old)
        kept: dict[str, np.ndarray] = {}
        with open_h5(old) as h5:
            rows = int(np.count_nonzero(h5["step"][...] <= step))
            field_rows = int(np.count_nonzero(h5["fields/time"][...] <= t * (1 + 1e-12))) if "fields" in h5 else 0
            h5.visititems(lambda name, obj: kept.__setitem__(name, obj[: field_rows if name.startswith("fields/") else rows])
                          if isinstance(obj, h5py.Dataset) else None)
        writer = cls(out_dir, scene, n_filaments, n_points, grid)
        for name, values in kept.items():
            if name in writer._series:
                ds = writer._series[name]
                ds.resize(len(values), axis=0)
                ds[...] = values
        writer.h5.flush()
        old.unlink()
        return writer

    def _make(self, name: str, shape: tuple, dtype=np.float64):
        chunk_rows = max(1, min(256, (1 << 20) // max(1, 8 * int(np.prod(shape, dtype=np.int64)))))
        self._series[name] = self.h5.create_dataset(
            name, shape=(0, *shape), maxshape=(None, *shape), dtype=dtype, chunks=(chunk_rows, *shape)
        )

    def _append(self, name: str, value) -> None:
        ds = self._series[name]
        n = ds.shape[0]
        ds.resize(n + 1, axis=0)
        ds[n] = value

    def write_output(self, values: dict[str, Any]) -> None:
        """Append one output row: keys are dataset names (time, step, diagnostics/..., ...).

        ``time`` is appended last, so that a process killed mid-row leaves no series shorter
        than ``time``: readers take ``time``'s length as the rows complete."""
        self._guarded(lambda: [self._append(name, value) for name, value in
                               sorted(values.items(), key=lambda item: item[0] == "time")], values)

    def write_fields(self, t: float, fields: dict[str, np.ndarray]) -> None:
        """Append one field output; ``fields/time`` last, as ``time`` in :meth:`write_output`."""
        def write():
            for name, value in fields.items():
                self._append(f"fields/{name}", value)
            self._append("fields/time", t)
        self._guarded(write, ["fields/time", *(f"fields/{name}" for name in fields)])

    def _guarded(self, write, names) -> None:
        """write() and a flush, if the disk has room for a new chunk of each dataset in ``names``;
        OutputError otherwise."""
        path = self.dir / RUN_FILE
        nbytes = sum(int(np.prod(ds.chunks)) * ds.dtype.itemsize for ds in (self._series[n] for n in names))
        if self._abandoned or not self.h5.id.valid:
            raise OutputError(f"writing {path} failed (closed after an earlier failure)")
        free = shutil.disk_usage(self.dir).free
        if free < nbytes + SPACE_MARGIN:
            self.close()
            raise OutputError(f"writing {path} failed (No space left on device: {free / 1e6:.1f} MB free, an "
                              f"output needs {(nbytes + SPACE_MARGIN) / 1e6:.1f} MB with HDF5's margin)")
        try:
            write()
            self.h5.flush()
        except (OSError, RuntimeError) as exc:
            self._abandoned = True
            ABANDONED.append((self.h5, self._series))
            raise output_failure(path, exc) from None

    def close(self) -> None:
        """Close run.h5 (an abandoned file stays open, see :data:`ABANDONED`)."""
        if not self._abandoned and self.h5.id.valid:
            try:
                self.h5.close()
            except (OSError, RuntimeError) as exc:
                raise output_failure(self.dir / RUN_FILE, exc) from None
