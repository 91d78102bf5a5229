"""A sweep's compact record of its finished cases: what the study's figures read, without run.h5.

``series.h5`` in a sweep folder holds, per finished case (group named by the case id):

* attribute ``analysis``: the case's analysis.json, as JSON text;
* ``time``: the output times;
* ``series``: float32 (filaments, ARCHIVED_SERIES, outputs): ``alpha_deg`` (inclination),
  ``theta_deg`` (orientation, unwrapped), ``total_turning_deg`` (B, the orbit-class measure) and
  ``end_to_end`` (R / L; the deformation is 1 - R / L) of each filament at the output interval.

About 20 kB a case (the case folders' run.h5 are megabytes), so it is committed
beside dataset.csv and ``python -m tibm study`` rebuilds every figure from it alone. The sweep
writes it after its cases (:func:`write_archive`); a case whose folder is gone keeps its entry.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

ARCHIVE_FILE = "series.h5"
ARCHIVED_SERIES = ("alpha_deg", "theta_deg", "total_turning_deg", "end_to_end")


def case_entry(case_dir: Path) -> tuple[np.ndarray, list[dict], dict]:
    """(time, series per filament, analysis) of a finished case folder (run.h5 and analysis.json)."""
    from ..io import load_run
    from .run import run_series

    case_dir = Path(case_dir)
    analysis = json.loads((case_dir / "analysis.json").read_text())
    run = load_run(case_dir, fields=False)
    series = [{k: np.asarray(s[k], dtype=np.float32) for k in ARCHIVED_SERIES} for s in run_series(run)]
    return np.asarray(run.time, dtype=np.float64), series, analysis


def read_archive(path: Path) -> dict[str, tuple[np.ndarray, list[dict], dict]]:
    """case id -> (time, series per filament, analysis), from a series.h5 (empty if there is none)."""
    path = Path(path)
    if not path.exists():
        return {}
    out = {}
    with h5py.File(path, "r") as f:
        for cid, g in f.items():
            data = g["series"][...]
            series = [{k: data[i, j] for j, k in enumerate(ARCHIVED_SERIES)} for i in range(data.shape[0])]
            out[cid] = (g["time"][...], series, json.loads(g.attrs["analysis"]))
    return out


def write_archive(path: Path, entries: dict[str, tuple[np.ndarray, list[dict], dict]]) -> None:
    """Write series.h5 (to a temporary name, then renamed) with the entries in case-id order."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with h5py.File(tmp, "w", track_order=True) as f:
        for cid in sorted(entries):
            t, series, analysis = entries[cid]
            g = f.create_group(cid)
            g.attrs["analysis"] = json.dumps(analysis, sort_keys=True)
            g.create_dataset("time", data=np.asarray(t, dtype=np.float64), track_times=False)
            data = np.array([[s[k] for k in ARCHIVED_SERIES] for s in series], dtype=np.float32)
            g.create_dataset("series", data=data, compression="gzip", shuffle=True, track_times=False)
    tmp.replace(path)


def update_archive(sweep_dir: Path, finished: dict[str, Path]) -> Path:
    """series.h5 of a sweep folder for its finished cases (case id -> case folder).

    Cases with run.h5 and analysis.json are read from their folder; the others keep the entry
    already archived (their folder was pruned), or are left out if there is none.
    """
    path = Path(sweep_dir) / ARCHIVE_FILE
    old = read_archive(path)
    entries = {}
    for cid, d in finished.items():
        if (Path(d) / "run.h5").exists() and (Path(d) / "analysis.json").exists():
            entries[cid] = case_entry(d)
        elif cid in old:
            entries[cid] = old[cid]
    write_archive(path, entries)
    return path
