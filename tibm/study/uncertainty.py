"""How far the study's numbers are from their grid limit: the check cases on three grids,
their acceptance against the finest, and the grid convergence index (GCI) of each continuous
measure carried to every case of the sweep by its orbit class.

The check cases (scenes/check_sweep.yaml: 3 L x 2 G x 4 Kb) run at the study tier on three
grids at one filament width and time step: 512x128 (the study tier itself), 768x192 and
1024x256. Per case and measure (F1's: the first tumble's time, the half period, the Jeffery r_e
and the peak turning), :func:`tibm.analysis.convergence.grid_convergence_index` gives the
study-tier value's GCI. The uncertainty of a measure in a class is the largest GCI among the
check cases of that class inside the beam model (a case whose bending length is below the width
is outside it, and its numbers are not carried); a class without such a check case has none.

The acceptance of the study tier against the grid twice as fine (:func:`acceptance`): classes
agree in >= 23 of 24 cases and tumble counts in >= 22; the first tumble, the half period and
r_e within 3 %; the peak turning within 3 % where the peak is at least 2 deg, within 0.1 deg
where it is below; the continuous measures compared on the cases inside the beam model.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis import dataset
from ..analysis.convergence import grid_convergence_index
from ..analysis.tumbling import JEFFERY_MAX_ASPECT_RATIO
from .statistics import continuous_measures

MEASURES = ("first_tumble", "half_period", "aspect_ratio", "peak_turning")
MEASURE_NAMES = {"first_tumble": "first tumble", "half_period": "half period", "aspect_ratio": "r_e",
                 "peak_turning": "peak turning"}
RTOL = 0.03
PEAK_SMALL_DEG, PEAK_ATOL_DEG = 2.0, 0.1
CLASS_MIN, TUMBLES_MIN = 23, 22  # of the 24 check cases


def f1_measures(folder: Path) -> dict[tuple, dict]:
    """(L, G, Kb) -> F1's class, tumbles, mu, peak turning and continuous measures
    (:func:`~tibm.study.statistics.continuous_measures`) of each finished case of a sweep
    folder with series in its series.h5; {} for a folder without a dataset."""
    folder = Path(folder)
    if not (folder / dataset.DATASET_FILE).exists():
        return {}
    archive = dataset.read_archive(folder / dataset.ARCHIVE_FILE)
    return {(float(r["L"]), float(r["G"]), float(r["Kb"])):
            {"class": r["orbit_class"], "tumbles": int(r["tumbles"]), "mu": float(r["mu"]),
             "peak_turning": float(r["peak_turning_deg"]),
             **continuous_measures(archive[r["case_id"]], "F1", r["orbit_class"])}
            for r in dataset.read_rows(folder / dataset.DATASET_FILE, finished=True)
            if r["filament"] == "F1" and r["case_id"] in archive}


def _at_bound(r_e: float) -> bool:
    return r_e >= 0.99 * JEFFERY_MAX_ASPECT_RATIO  # a material line's orbit: no r_e to speak of


def outside_keys(cases: dict[tuple, dict], width: float | None) -> set[tuple]:
    """The cases (L, G, Kb) of f1_measures outside the beam model (:func:`tibm.study.data.outside_beam`)."""
    from .data import outside_beam

    return outside_beam(((*k, m["mu"]) for k, m in cases.items()), width)


def acceptance(coarse: dict, fine: dict, width: float | None) -> dict:
    """The study tier (``coarse``, f1_measures) against the grid twice as fine (``fine``): the
    counts of cases whose class and tumble count agree, and per continuous measure the cases
    inside the beam model where both have it, those within the criterion, the largest
    difference and the cases outside it (module docstring)."""
    keys = sorted(k for k in fine if k in coarse)
    outside = outside_keys({k: coarse[k] for k in keys}, width)
    out = {"cases": len(keys), "outside": sorted(outside),
           "class_agree": sum(coarse[k]["class"] == fine[k]["class"] for k in keys),
           "tumbles_agree": sum(coarse[k]["tumbles"] == fine[k]["tumbles"] for k in keys)}
    out["counts_pass"] = bool(keys) and (out["class_agree"] >= CLASS_MIN * len(keys) / 24
                                         and out["tumbles_agree"] >= TUMBLES_MIN * len(keys) / 24)
    inside = [k for k in keys if k not in outside]
    for name in MEASURES:
        kinds = {"relative": {"compared": 0, "within": 0, "worst": 0.0, "failing": []}}
        if name == "peak_turning":  # below PEAK_SMALL_DEG: within PEAK_ATOL_DEG, in degrees
            kinds["small"] = {"compared": 0, "within": 0, "worst": 0.0, "failing": []}
        for k in inside:
            a, b = coarse[k][name], fine[k][name]
            if not (np.isfinite(a) and np.isfinite(b)):
                continue
            if name == "aspect_ratio" and (_at_bound(a) or _at_bound(b)):
                kind, diff, ok = "relative", 0.0 if _at_bound(a) == _at_bound(b) else np.inf, _at_bound(a) == _at_bound(b)
            elif name == "peak_turning" and abs(b) < PEAK_SMALL_DEG:
                kind, diff = "small", abs(a - b)
                ok = diff <= PEAK_ATOL_DEG
            else:
                kind, diff = "relative", abs(a - b) / max(abs(b), 1e-12)
                ok = diff <= RTOL
            slot = kinds[kind]
            slot["compared"] += 1
            slot["within"] += bool(ok)
            slot["worst"] = max(slot["worst"], diff)
            if not ok:
                slot["failing"].append({"case": list(k), "study": a, "fine": b})
        out[name] = kinds
    return out


def case_gci(grids: list[tuple[int, dict]]) -> dict[tuple, dict[str, dict]]:
    """Per case in all three grids ((cells across, f1_measures) coarse to fine) and measure
    finite on all three, :func:`~tibm.analysis.convergence.grid_convergence_index`; a Jeffery
    r_e at the fit's bound on any grid has none (a material line's orbit)."""
    (n1, m1), (n2, m2), (n3, m3) = grids
    out = {}
    for k in sorted(set(m1) & set(m2) & set(m3)):
        per = {}
        for name in MEASURES:
            v = [m1[k][name], m2[k][name], m3[k][name]]
            if not all(np.isfinite(v)) or (name == "aspect_ratio" and any(_at_bound(x) for x in v)):
                continue
            per[name] = grid_convergence_index([n1, n2, n3], v)
        out[k] = per
    return out


def class_uncertainty(gcis: dict[tuple, dict[str, dict]], coarse: dict, width: float | None) -> dict[str, dict]:
    """class (of the study tier) -> measure -> the largest relative GCI of the study-tier value
    among that class's check cases inside the beam model, and how many cases it rests on."""
    outside = outside_keys({k: coarse[k] for k in gcis if k in coarse}, width)
    out: dict[str, dict] = {}
    for k, per in gcis.items():
        if k in outside or k not in coarse:
            continue
        for name, g in per.items():
            rel = g["gci"][0]
            if not np.isfinite(rel):
                continue
            slot = out.setdefault(coarse[k]["class"], {}).setdefault(name, {"gci": 0.0, "cases": 0})
            slot["gci"] = max(slot["gci"], rel)
            slot["cases"] += 1
    return out


def grid_cells(folders) -> list[int]:
    """The cells across of each sweep folder's one grid (its sweep.json), coarse to fine.
    ValueError for a folder without a dataset or a single recorded grid, or grids not finer each
    than the one before."""
    from .data import sweep_tier

    cells = []
    for folder in map(Path, folders):
        ny = sweep_tier(folder)[1].get("domain.ny") or []
        if not (folder / dataset.DATASET_FILE).exists() or len(ny) != 1:
            raise ValueError(f"--grids {folder}: no dataset.csv, or a sweep.json that does not record one grid "
                             "(run python -m tibm sweep first)")
        cells.append(int(ny[0]))
    if not all(a < b for a, b in zip(cells, cells[1:])):
        raise ValueError(f"--grids: the grids have {', '.join(map(str, cells))} cells across; two sweeps on grids "
                         "finer than this sweep's, coarse to fine, are required")
    return cells


def uncertainty_of(folders, measured: list[tuple[int, dict]], width: float | None) -> dict:
    """The grid uncertainty from three grids' measures ((cells across, f1_measures) coarse to
    fine, of ``folders``): the grids, the check cases, the class uncertainty
    (:func:`class_uncertainty`) and each measure's observed orders."""
    gcis = case_gci(measured)
    return {"grids": [f"{Path(folder).as_posix()} ({n} across)" for folder, (n, _) in zip(folders, measured)],
            "cases": len(gcis), "by_class": class_uncertainty(gcis, measured[0][1], width),
            "orders": {name: sorted(g[name]["order"] for g in gcis.values() if name in g and g[name]["order"] is not None)
                       for name in MEASURES}}


def sweep_uncertainty(sweep_dir: Path, grids, width: float | None) -> dict:
    """:func:`uncertainty_of` a sweep from its own runs of the check cases and the same cases on
    two finer grids (``grids``, coarse to fine); ValueError as :func:`grid_cells`."""
    folders = [Path(sweep_dir), *(Path(g) for g in grids)]
    cells = grid_cells(folders)
    return uncertainty_of(folders, [(n, f1_measures(folder)) for n, folder in zip(cells, folders)], width)
