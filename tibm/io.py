"""Run folders read back: what a run folder holds, and load_run (the writers: :mod:`tibm.output`;
the file names: :mod:`tibm.files`).

A run folder holds

* ``scene.yaml``: the scene as run, every default filled in (``load_scene`` reads it back);
* ``run.h5``: appended and flushed at every output, so a run stopped at any moment keeps
  everything up to its last output (its layout: :mod:`tibm.output.hdf5`);
* ``run.xdmf`` (and ``grid.h5``, the nodes' coordinates, with field outputs): run.h5 described
  for ParaView and VisIt, written when the run closes (:mod:`tibm.output.xdmf`);
* ``summary.json``: status (running, finished, interrupted, diverged), steps, final time, wall
  time, steps per second, max divergence, max relative length change per filament, and where
  the run stopped. Rewritten (atomically) at the first output after every
  ``output.log_interval`` wall seconds and when the run ends, so even a killed run's summary
  says how far it got (to within that interval; run.h5 is flushed at every output).

This module does not import Taichi.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .config import Scene
from .scene_file import load_scene
from .files import RUN_FILE, SCENE_FILE, SUMMARY_FILE, open_h5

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
        attributes (:func:`tibm.xarray_view.run_dataset`; needs xarray)."""
        from .xarray_view import run_dataset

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
        rows = h5["time"].shape[0]  # the complete rows (the HDF5 writer appends time last)
        diags = {k: h5["diagnostics"][k][:rows] for k in h5["diagnostics"]}
        points = h5["filaments/points"][:rows] if "filaments" in h5 else None
        orientation = h5["filaments/orientation"][:rows] if "filaments/orientation" in h5 else None
        has_fields = "fields" in h5
        field_time = h5["fields/time"][...] if has_fields else None
        field_rows = len(field_time) if has_fields else 0  # complete field outputs (time written last)
        flow = {k: h5["fields"][k][:field_rows] for k in h5["fields"] if k != "time"} if (has_fields and fields) else {}
        return Run(path, scene, summary, h5["time"][...], h5["step"][:rows], points, diags, field_time, flow,
                   orientation)
