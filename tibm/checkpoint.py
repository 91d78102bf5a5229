"""Checkpoints: the whole state of a run in ``RUN_DIR/checkpoint.npz``, for ``python -m tibm continue``.

A checkpoint holds what the next step depends on (:meth:`tibm.timestep.TwoStageIB.state`:
u^n, v^n, the pressure as the fluid solver keeps it, the points, t, the step count and the
coupling scheme's memory: its last displacements, midpoint force, secant pairs, mobility,
LU factors and renewal counts), the run's running maxima and the number of movie frames
drawn, with the scene it was made from. Restored into a simulation built from the same
scene, the run goes on exactly as it would have gone in one go (tested to round-off,
including a process killed with SIGKILL).

It is rewritten at an output once ``output.log_interval`` wall seconds have passed (with
summary.json) and when a run finishes or is interrupted, never after a divergence. Each write
goes to a temporary file that then replaces the old one (``os.replace``), so a kill at any
moment leaves the last complete checkpoint. Format: a NumPy ``.npz`` archive; the key
``meta`` is a JSON document (format version, tibm version, the scene without ``time.t_end``,
frames, running maxima, wall time so far).

This module does not import Taichi.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

import numpy as np

from .config import Scene
from .scene_file import identity_dump
from .files import CHECKPOINT_FILE, json_default, output_failure
from .version import __version__

FORMAT = 1


class CheckpointError(ValueError):
    """A checkpoint that is missing, unreadable or not of this run; the message is one line."""


def scene_identity(scene: Scene) -> dict:
    """The scene as a checkpoint must match it: everything but ``time.t_end`` (continue may move
    it), ``output.formats`` at its default left out (:func:`tibm.scene_file.identity_dump`)."""
    data = identity_dump(scene)
    data["time"].pop("t_end")
    return data


def write(run_dir: Path, scene: Scene, state: dict, **meta) -> None:
    """Write the checkpoint atomically. ``state``: :meth:`TwoStageIB.state`; ``meta``: numbers
    the simulation keeps across a continuation (frames, maxima, wall time)."""
    path = Path(run_dir) / CHECKPOINT_FILE
    doc = {"format": FORMAT, "tibm_version": __version__, "scene": scene_identity(scene), **meta}
    arrays = {k: np.asarray(v) for k, v in state.items()}
    tmp = path.with_name(f"{CHECKPOINT_FILE}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            np.savez(fh, meta=np.array(json.dumps(doc, default=json_default)), **arrays)
        os.replace(tmp, path)
    except OSError as exc:  # the last complete checkpoint stays; no temporary file is left
        tmp.unlink(missing_ok=True)
        raise output_failure(path, exc) from None


def read(run_dir: Path, keys: tuple[str, ...] | None = None) -> tuple[dict, dict]:
    """(meta, state) of the run folder's checkpoint; CheckpointError if missing or unreadable.
    ``keys``: read only these arrays of the state (an .npz member is read only when asked for)."""
    path = Path(run_dir) / CHECKPOINT_FILE
    if not path.exists():
        raise CheckpointError(f"{path}: no checkpoint (a run writes one every output.log_interval wall seconds "
                              "and when it ends; a run made before checkpoints existed cannot be continued)")
    try:
        with np.load(path, allow_pickle=False) as archive:
            data = {k: archive[k] for k in archive.files if keys is None or k in keys or k == "meta"}
        meta = json.loads(str(data.pop("meta")))
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
        raise CheckpointError(f"{path}: unreadable, not a checkpoint or damaged ({type(exc).__name__}: {exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise CheckpointError(f"{path}: checkpoint format {meta.get('format') if isinstance(meta, dict) else '?'}, "
                              f"this tibm reads format {FORMAT}")
    return meta, data


def check_matches(meta: dict, state: dict, scene: Scene, fresh_state: dict, path: Path) -> None:
    """CheckpointError unless the checkpoint was made from ``scene`` (t_end aside) and its arrays
    have the shapes of a stepper built from it (``fresh_state``)."""
    ours = scene_identity(scene)
    if meta.get("scene") != ours:
        keys = sorted(_differences(meta.get("scene") or {}, ours))
        shown = ", ".join(keys[:5]) + (" ..." if len(keys) > 5 else "")
        raise CheckpointError(f"{path}: the checkpoint was made from another scene than scene.yaml "
                              f"(they differ in {shown or 'their layout'}); only time.t_end may change")
    for key, value in fresh_state.items():
        if key not in state or np.shape(state[key]) != np.shape(value):
            raise CheckpointError(f"{path}: {key} has shape {np.shape(state.get(key))}, the scene needs "
                                  f"{np.shape(value)}")


def _differences(a, b, prefix: str = "") -> set[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out: set[str] = set()
        for k in set(a) | set(b):
            out |= _differences(a.get(k), b.get(k), f"{prefix}{k}.")
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        out = set()
        for i, (x, y) in enumerate(zip(a, b)):
            out |= _differences(x, y, f"{prefix}{i}.")
        return out
    return set() if a == b else {prefix.rstrip(".")}

