"""The run folder's files: their names, which of them a rerun removes, opening run.h5 for
reading, and writing JSON atomically. A leaf module (NumPy and h5py only): the writers
(:mod:`tibm.output`), the reader (:mod:`tibm.io`), the checkpoint and the sweep all take the
names from here.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

SCENE_FILE, RUN_FILE, SUMMARY_FILE = "scene.yaml", "run.h5", "summary.json"
CHECKPOINT_FILE = "checkpoint.npz"
XDMF_FILE, GRID_FILE = "run.xdmf", "grid.h5"
# Everything a run folder gets from tibm: the run (the files above), its movie and frames
# (movie-<field>.* and frames-<field>/ from ``python -m tibm render``, movie.old.mp4 while a
# continued run re-encodes), the analysis (analysis.json and its figures) and ``python -m tibm
# figures``'s. A forced rerun removes them all (:func:`run_folder_files`), so that nothing of the
# old run outlives it; other files in the folder are the user's.
RUN_FOLDER_PATTERNS = (SCENE_FILE, RUN_FILE, SUMMARY_FILE, CHECKPOINT_FILE, XDMF_FILE, GRID_FILE,
                       "movie.mp4", "movie.gif", "movie.old.mp4", "movie-*.mp4", "movie-*.gif", "frames", "frames-*",
                       "analysis.json", "angle.png", "time_at_angle.png", "spectra.png", "shape.png",
                       "shapes.png", "streamlines.png")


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
