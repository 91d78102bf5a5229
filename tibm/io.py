"""Run folders: the resolved scene, run.h5 written as the run goes, summary.json; and load_run.

A run folder holds

* ``scene.yaml``: the scene as run, every default filled in (``load_scene`` reads it back);
* ``run.h5``: appended and flushed at every output, so a run stopped at any moment keeps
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
* ``run.xdmf`` (and ``grid.h5``, the nodes' coordinates, with field outputs): run.h5 described
  for ParaView and VisIt, written when the writer closes (:mod:`tibm.xdmf`);
* ``summary.json``: status (running, finished, interrupted, diverged), steps, final time, wall
  time, steps per second, max divergence, max relative length change per filament, and where
  the run stopped. Rewritten (atomically) at the first output after every
  ``output.log_interval`` wall seconds and when the run ends, so even a killed run's summary
  says how far it got (to within that interval; run.h5 is flushed at every output).

This module does not import Taichi.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from . import __version__
from .config import Scene, load_scene, scene_to_yaml

SCENE_FILE, RUN_FILE, SUMMARY_FILE = "scene.yaml", "run.h5", "summary.json"
# Everything a run folder gets from tibm: the run (these three, checkpoint.npz, run.xdmf, grid.h5),
# its movie and frames (movie-<field>.* and frames-<field>/ from ``python -m tibm render``,
# movie.old.mp4 while a continued run re-encodes), the analysis (analysis.json and its figures)
# and ``python -m tibm figures``'s. A forced rerun removes them all (:func:`run_folder_files`),
# so that nothing of the old run outlives it; other files in the folder are the user's.
RUN_FOLDER_PATTERNS = (SCENE_FILE, RUN_FILE, SUMMARY_FILE, "checkpoint.npz", "run.xdmf", "grid.h5",
                       "movie.mp4", "movie.gif", "movie.old.mp4", "movie-*.mp4", "movie-*.gif", "frames", "frames-*",
                       "analysis.json", "angle.png", "time_at_angle.png", "spectra.png", "shape.png",
                       "shapes.png", "streamlines.png")


def output_time(t: float) -> float:
    """The time an output is written at: the step's time to 12 significant digits. The steps'
    sum carries round-off (0.5000000000000003 after 800 steps of 6.25e-4); written rounded, an
    output time is the decimal one types (``ds.sel(time=0.5)``), off the exact sum by 1e-12 of it."""
    return float(f"{t:.12g}")


def run_folder_files(folder: Path) -> list[Path]:
    """The files and folders in ``folder`` that a run, its analysis and its drawings wrote
    (:data:`RUN_FOLDER_PATTERNS`), sorted by name."""
    folder = Path(folder)
    return sorted({p for pattern in RUN_FOLDER_PATTERNS for p in folder.glob(pattern)})


class OutputError(OSError):
    """Writing the run folder failed (a full disk, a file system gone read-only); the message
    names the file and the cause."""


def output_failure(path: Path, exc: BaseException) -> OutputError:
    """An OutputError naming ``path`` and the cause (h5py reports a failed write as a
    RuntimeError whose text holds the errno)."""
    text = str(exc)
    if isinstance(exc, OSError) and exc.strerror:
        cause = exc.strerror
    elif "errno = 28" in text or "No space left" in text:
        cause = "No space left on device"
    else:
        cause = text.splitlines()[0] if text else type(exc).__name__
    return OutputError(f"writing {path} failed ({cause})")


# HDF5 files whose write failed: kept referenced, never closed or freed. After a failed write
# HDF5 (1.14, SWMR) crashes the process when the file's objects are released, at the latest at
# exit; the command line ends the process without that clean-up (os._exit) when this is not empty.
ABANDONED: list = []
SPACE_MARGIN = 256 << 10  # bytes beyond the outputs' chunks that HDF5 may need for its metadata


class RunWriter:
    """Creates a run folder and appends outputs to run.h5 as the simulation goes.

    Before each output the free space is checked against what it can take: a whole new chunk of
    each dataset it appends to, plus SPACE_MARGIN:
    short of it, OutputError is raised with run.h5 intact and closed normally, as it was after
    the last complete output. A write that fails all the same (the disk filled meanwhile) raises
    OutputError too; run.h5 then holds the outputs flushed before it, and the file is abandoned
    (:data:`ABANDONED`).
    """

    def __init__(self, out_dir: Path, scene: Scene, n_filaments: int, n_points: int, grid):
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        (self.dir / SCENE_FILE).write_text(scene_to_yaml(scene))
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
    def continued(cls, out_dir: Path, scene: Scene, n_filaments: int, n_points: int, grid, step: int, t: float):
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

    @property
    def writes_fields(self) -> bool:
        return self._fields

    def write_summary(self, summary: dict) -> None:
        write_json_atomic(self.dir / SUMMARY_FILE, summary)

    def close(self) -> None:
        """Close run.h5 and describe it for viewers (run.xdmf, :mod:`tibm.xdmf`)."""
        if not self._abandoned and self.h5.id.valid:
            try:
                self.h5.close()
            except (OSError, RuntimeError) as exc:
                raise output_failure(self.dir / RUN_FILE, exc) from None
            from .xdmf import XDMF_FILE, write_xdmf

            try:
                write_xdmf(self.dir)
            except OSError as exc:
                raise output_failure(self.dir / XDMF_FILE, exc) from None


def write_json_atomic(path: Path, data: dict) -> None:
    """Write JSON by a temporary file and a rename; OutputError (and no temporary file left) on failure."""
    tmp = path.with_suffix(f"{path.suffix}.{os.getpid()}.tmp")
    try:
        tmp.write_text(json.dumps(data, indent=2, default=json_default) + "\n")
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise output_failure(path, exc) from None


def json_default(obj):
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


@dataclass
class Run:
    """A saved run as NumPy arrays (see the module docstring for shapes)."""

    path: Path
    scene: Scene
    summary: dict
    time: np.ndarray
    step: np.ndarray
    points: np.ndarray | None  # (T, F, N, 2)
    diagnostics: dict[str, np.ndarray]
    field_time: np.ndarray | None
    fields: dict[str, np.ndarray] = field(default_factory=dict)
    orientation: np.ndarray | None = None  # (T, F, N), with a cross-section

    # -- each filament's geometry over time, (T, F) (tibm.geometry's definitions) ----------------
    def _per_filament(self, measure) -> np.ndarray | None:
        if self.points is None:
            return None
        out = np.full(self.points.shape[:2], np.nan)
        for f in range(self.points.shape[1]):
            X = self.points[:, f]
            out[:, f] = measure(X[:, ~np.isnan(X[0, :, 0])])  # without the padding of shorter filaments
        return out

    @property
    def theta(self) -> np.ndarray | None:
        """Each filament's orientation theta (T, F), radians from +x, unwrapped in time: one
        tumble changes it by pi (:func:`tibm.geometry.unwrapped_orientation`)."""
        from .geometry import unwrapped_orientation

        return self._per_filament(unwrapped_orientation)

    @property
    def alpha(self) -> np.ndarray | None:
        """Each filament's inclination alpha (T, F), degrees from the vertical in [0, 90] (the
        paper's tumbling angle; :func:`tibm.geometry.inclination_deg`)."""
        from .geometry import inclination_deg

        theta = self.theta
        return None if theta is None else inclination_deg(theta)

    @property
    def link_spread(self) -> np.ndarray | None:
        """Each filament's link spread (T, F): max |l_k / <l> - 1| (:func:`tibm.geometry.link_spread`)."""
        from .geometry import link_spread

        return self._per_filament(link_spread)

    @property
    def point_curvature(self) -> np.ndarray | None:
        """Each filament's largest point curvature times its length (T, F) (:func:`tibm.geometry.point_curvature`)."""
        from .geometry import point_curvature

        return self._per_filament(point_curvature)

    def to_xarray(self):
        """The run as an ``xarray.Dataset`` with named dimensions and coordinates and the scene as
        attributes (:func:`tibm.labelled.run_dataset`; needs xarray)."""
        from .labelled import run_dataset

        return run_dataset(self)


class RunFolderError(ValueError):
    """A folder that is not a readable run; the message is one line naming it and why."""


def open_run_folder(path, fields: bool = True) -> Run:
    """:func:`load_run` for command lines: RunFolderError (one line) for a folder that is not a
    run, an invalid scene.yaml or an unreadable run.h5."""
    path = Path(path)
    if not path.is_dir():
        raise RunFolderError(f"{path}: no such folder" if not path.exists() else f"{path}: a file, not a run folder")
    if not (path / RUN_FILE).exists() or not (path / SCENE_FILE).exists():
        raise RunFolderError(f"{path}: not a run folder (needs {SCENE_FILE} and {RUN_FILE}, as python -m tibm writes)")
    from .config import SceneError

    try:
        return load_run(path, fields=fields)
    except SceneError as exc:
        raise RunFolderError(f"{path}/{SCENE_FILE}: {exc.problems[0]}") from None
    except (OSError, KeyError, RuntimeError) as exc:  # RuntimeError: h5py's for a failed metadata checksum
        raise RunFolderError(f"{path}/{RUN_FILE}: unreadable ({exc})") from None


def open_h5(path) -> h5py.File:
    """An HDF5 file for reading: as a plain reader first, so that a damaged file is refused at
    once (HDF5's SWMR reader retries a metadata block whose checksum fails, for minutes), and as a
    SWMR reader when a writer has the file open or had it when it was killed (HDF5 then refuses
    plain readers: "file is already open for write")."""
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        if "already open for write" not in str(exc):
            raise
    return h5py.File(path, "r", swmr=True)


def field_output(path, k: int) -> dict[str, np.ndarray]:
    """The flow fields of a run folder's k-th field output alone (u, v, p, vorticity, ...), read
    without the others: what a single frame of a run loaded with ``fields=False`` needs."""
    with open_h5(Path(path) / RUN_FILE) as h5:
        return {name: h5["fields"][name][k] for name in h5["fields"] if name != "time"}


def load_run(path, fields: bool = True) -> Run:
    """Read a run folder written by ``python -m tibm``; ``fields=False`` skips the flow fields."""
    path = Path(path)
    scene = load_scene(path / SCENE_FILE)
    summary_path = path / SUMMARY_FILE
    summary = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    with open_h5(path / RUN_FILE) as h5:
        rows = h5["time"].shape[0]  # the complete rows (RunWriter.write_output appends time last)
        diags = {k: h5["diagnostics"][k][:rows] for k in h5["diagnostics"]}
        points = h5["filaments/points"][:rows] if "filaments" in h5 else None
        orientation = h5["filaments/orientation"][:rows] if "filaments/orientation" in h5 else None
        has_fields = "fields" in h5
        field_time = h5["fields/time"][...] if has_fields else None
        field_rows = len(field_time) if has_fields else 0  # complete field outputs (time written last)
        flow = {k: h5["fields"][k][:field_rows] for k in h5["fields"] if k != "time"} if (has_fields and fields) else {}
        return Run(path, scene, summary, h5["time"][...], h5["step"][:rows], points, diags, field_time, flow,
                   orientation)
