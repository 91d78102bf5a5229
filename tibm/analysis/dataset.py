"""A sweep's dataset: the one owner of dataset.csv and series.h5 (columns, types, reading, writing).

``dataset.csv`` has one row per case and filament, the columns :data:`DATASET_COLUMNS`:

* ``case_id``, ``status`` (finished | failed | not run), ``filament`` (F1, F2, ...);
* the inputs ``L``, ``Kb``, ``G``, ``mu``, ``phi`` (the initial angle), ``Ks``;
* the measured ``orbit_class`` (:data:`tibm.analysis.orbits.CLASSES`), ``tumbles``,
  ``peak_turning_deg``, ``link_spread``;
* the arrangement, :data:`ARRANGEMENT_COLUMNS` (two-filament cases; empty otherwise): the other
  midpoint's separation ``D`` and ``offset``, this filament's ``angle``, the other's
  ``L_other``, ``Kb_other``, ``angle_other``; and the least gap over the run, ``min_gap``.

Numbers are written with 6 significant digits (:func:`write_rows`); :func:`read_rows` gives
strings, with the columns named in ``numeric`` converted to their type (:data:`COLUMN_TYPES`).

``series.h5`` in a sweep folder holds, per finished case (group named by the case id):

* attribute ``analysis``: the case's analysis.json, as JSON text;
* ``time``: the output times;
* ``series``: float32 (filaments, ARCHIVED_SERIES, outputs): ``alpha_deg`` (inclination),
  ``theta_deg`` (orientation, unwrapped), ``total_turning_deg`` (B, the orbit-class measure) and
  ``end_to_end`` (R / L; the deformation is 1 - R / L) of each filament at the output interval.

About 20 kB a case (the case folders' run.h5 are megabytes), so it is committed
beside dataset.csv and ``python -m tibm study`` rebuilds every figure from it alone. The sweep
writes it after its cases (:func:`update_archive`); a case whose folder is gone keeps its entry.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

import h5py
import numpy as np

DATASET_FILE, ARCHIVE_FILE = "dataset.csv", "series.h5"
ARRANGEMENT_COLUMNS = ("D", "offset", "angle", "L_other", "Kb_other", "angle_other")
DATASET_COLUMNS = ("case_id", "status", "filament", "L", "Kb", "G", "mu", "phi", "Ks", "orbit_class", "tumbles",
                   "peak_turning_deg", "link_spread", *ARRANGEMENT_COLUMNS, "min_gap")
COLUMN_TYPES = {**{c: str for c in ("case_id", "status", "filament", "orbit_class")}, "tumbles": int,
                **{c: float for c in DATASET_COLUMNS if c not in ("case_id", "status", "filament", "orbit_class", "tumbles")}}
ARCHIVED_SERIES = ("alpha_deg", "theta_deg", "total_turning_deg", "end_to_end")


# -- dataset.csv ------------------------------------------------------------------------
def read_rows(path: Path, finished: bool = False, numeric: tuple[str, ...] = ()) -> list[dict]:
    """The rows of a dataset.csv (a missing file: FileNotFoundError), as strings but for the
    ``numeric`` columns (their COLUMN_TYPES); with ``finished``, the finished rows only (a row
    without a status counts as finished)."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if finished:
        rows = [r for r in rows if r.get("status", "finished") == "finished"]
    for r in rows:
        for k in numeric:
            r[k] = COLUMN_TYPES[k](r[k])
    return rows


def read_columns(path: Path) -> tuple[list[str], list[dict]]:
    """The header and the rows of a CSV file as they are (strings), for readers that check them."""
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        return list(reader.fieldnames or []), list(reader)


def write_rows(path: Path, rows: list[dict]) -> None:
    """Write dataset.csv (to a temporary name, then renamed): the DATASET_COLUMNS, floats with 6
    significant digits, a column a row lacks (rows kept from before it was added) empty."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=DATASET_COLUMNS, lineterminator="\n", restval="", extrasaction="ignore")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    path = Path(path)
    tmp = path.with_suffix(f"{path.suffix}.{os.getpid()}.tmp")
    tmp.write_text(buf.getvalue())
    os.replace(tmp, path)


# -- series.h5 --------------------------------------------------------------------------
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


def sweep_xarray(sweep_dir):
    """A sweep folder's dataset.csv as an ``xarray.Dataset`` with dimensions ``case`` (the case
    ids) and ``filament``: one variable per column, NaN (or "") where a filament's row lacks it;
    and, where the folder has series.h5 and its cases share their output times, the archived
    series (:data:`ARCHIVED_SERIES`) over (case, filament, time), NaN for a case without series.
    Needs xarray (``pip install 'tibm[xarray]'``)."""
    from ..xarray_view import xarray_module

    xr = xarray_module()
    path = Path(sweep_dir) / DATASET_FILE
    rows = read_rows(path)
    cases = list(dict.fromkeys(r["case_id"] for r in rows))
    filaments = sorted({r["filament"] for r in rows})
    index = {(r["case_id"], r["filament"]): r for r in rows}
    columns = [c for c in (rows[0] if rows else {}) if c not in ("case_id", "filament")]
    data = {}
    for column in columns:
        numeric = COLUMN_TYPES.get(column, str) is not str
        def value(case, fil):
            text = index.get((case, fil), {}).get(column, "")
            if not numeric:
                return text
            return float(text) if text not in ("", None) else np.nan
        values = np.array([[value(c, f) for f in filaments] for c in cases], dtype=float if numeric else object)
        data[column] = (("case", "filament"), values)
    coords = {"case": cases, "filament": filaments}
    archive_path = Path(sweep_dir) / ARCHIVE_FILE
    if archive_path.exists():
        archive = read_archive(archive_path)
        times = [archive[c][0] for c in cases if c in archive]
        if times and all(t.shape == times[0].shape and np.array_equal(t, times[0]) for t in times):
            coords["time"] = times[0]
            for name in ARCHIVED_SERIES:
                values = np.full((len(cases), len(filaments), times[0].size), np.nan)
                for i, case in enumerate(cases):
                    if case in archive:
                        _, series, analysis = archive[case]
                        for entry, fil in zip(series, analysis["filaments"]):
                            values[i, filaments.index(fil["name"])] = entry[name]
                data[name] = (("case", "filament", "time"), values)
    return xr.Dataset(data, coords=coords, attrs={"source": path.as_posix()})
