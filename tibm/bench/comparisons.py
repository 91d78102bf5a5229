"""Sweeps against sweeps, case by case, from their dataset.csv and series.h5: the class and
tumble count (fast settings against finer ones), the cases a change of model changed, and the
measures beside the counts."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis.dataset import ARRANGEMENT_COLUMNS, read_rows


MEASURES_RTOL = 0.03
COMPARED_MEASURES = ("peak_turning", "first_tumble", "half_period", "aspect_ratio", "buckling")


def _finished_rows(paths, arrangement: bool = False) -> dict:
    """(L, G, Kb, filament) -> (orbit class, tumbles) of the finished cases in the dataset files;
    with ``arrangement``, (L, G, Kb, filament, *arrangement columns), every value but the filament
    F1's row's, so that F1 and F2 of a case differ in the filament alone."""
    out = {}
    for path in paths:
        if not Path(path).exists():
            continue
        rows = read_rows(path, finished=True)
        # the arrangement columns (empty with one filament) tell a case apart from another of
        # the same (L, G, Kb) in an arrangement sweep
        columns = ARRANGEMENT_COLUMNS if arrangement else ()
        case = {r["case_id"]: (float(r["L"]), float(r["G"]), float(r["Kb"]),
                               *(float(r[c]) if r.get(c) else None for c in columns))
                for r in rows if r["filament"] == "F1"}
        for r in rows:
            if r["case_id"] in case:
                k = case[r["case_id"]]
                out[(*k[:3], r["filament"], *k[3:])] = (r["orbit_class"], int(r["tumbles"]))
    return out


def bench_agreement(pairs) -> list[dict]:
    """Orbit class and tumble count of the fast settings against finer ones, case by case.

    A pair's optional fourth entry names the filaments compared (default F1 alone: in the paper's
    arrangement F2 is F1 turned, docs/scenes.md); with F2 as well, cases are matched by their
    arrangement columns too, and ``split_agree`` counts the cases in which both settings agree on
    whether F1 and F2 differ (in class or tumble count)."""
    rows = []
    for label, fast_paths, ref_paths, *rest in pairs:
        filaments = rest[0] if rest else ("F1",)
        both = len(filaments) > 1
        fast, ref = _finished_rows(fast_paths, both), _finished_rows(ref_paths, both)
        keys = sorted((k for k in ref if k in fast and k[3] in filaments),
                      key=lambda k: tuple(-1.0 if v is None else v for v in k))
        if not keys:
            print(f"    {label}: no cases in both (run the sweeps first)", flush=True)
            continue
        # the arrangement columns that vary over the cases tell a differing case apart (F2's L, Kb
        # or angle only where it is not F1's)
        def values(k):
            return {"L": k[0], "Kb": k[2], **dict(zip(ARRANGEMENT_COLUMNS, k[4:]))}

        own = {"L_other": "L", "Kb_other": "Kb", "angle_other": "angle"}
        varying = [c for c in ARRANGEMENT_COLUMNS if len({values(k)[c] for k in keys}) > 1
                   and (c not in own or any(values(k)[c] != values(k)[own[c]] for k in keys))] if both else []
        differ = [{"L": k[0], "G": k[1], "Kb": k[2], "filament": k[3],
                   **({"arrangement": {c: values(k)[c] for c in varying}} if both else {}),
                   "fast": fast[k], "fine": ref[k]}
                  for k in keys if fast[k] != ref[k]]
        row = {"comparison": label, "cases": len(keys),
               "class_agree": sum(fast[k][0] == ref[k][0] for k in keys),
               "tumbles_agree": sum(fast[k][1] == ref[k][1] for k in keys), "differ": differ}
        if both:
            def split(rows, k):  # F1's key -> whether F2 of the same case differs from F1
                f2 = (*k[:3], "F2", *k[4:])
                return rows[k] != rows[f2] if f2 in rows else None

            f1 = [k for k in keys if k[3] == "F1"]
            splits = [(split(fast, k), split(ref, k)) for k in f1]
            splits = [s for s in splits if None not in s]
            row.update(pairs=len(splits), split_agree=sum(a == b for a, b in splits),
                       split_fast=sum(a for a, _ in splits), split_fine=sum(b for _, b in splits))
        rows.append(row)
        print(f"    {label}: {len(keys)} cases, class {row['class_agree']}, tumbles {row['tumbles_agree']}"
              + (f"; F1 and F2 differ in {row['split_fast']} / {row['split_fine']} of {row['pairs']} pairs, "
                 f"the same verdict in {row['split_agree']}" if both else ""), flush=True)
    return rows


def bench_measures(pairs, rtol: float = MEASURES_RTOL) -> list[dict]:
    """F1's measures beside the counts, fast settings against fine, case by case (sweep folders:
    dataset.csv and series.h5): for each measure, the cases where both have it, those within
    ``rtol`` of each other, the largest relative difference and the median ratio fast / fine (how
    far a change of model moves a measure, where no case is within ``rtol``). A Jeffery r_e at
    the fit's bound in both agrees (a material line's orbit in both); at the bound in one only,
    it does not."""
    from ..analysis.tumbling import JEFFERY_MAX_ASPECT_RATIO
    from ..study.uncertainty import f1_measures

    rows = []
    for label, fast_dir, fine_dir in pairs:
        fast, fine = f1_measures(Path(fast_dir)), f1_measures(Path(fine_dir))
        keys = sorted(k for k in fine if k in fast)
        if not keys:
            print(f"    {label}: no cases in both (run the sweeps first)", flush=True)
            continue
        row = {"comparison": label, "cases": len(keys), "rtol": rtol}
        for name in COMPARED_MEASURES:
            pairs_ = [(fast[k][name], fine[k][name]) for k in keys if np.isfinite(fast[k][name]) and np.isfinite(fine[k][name])]
            if name == "aspect_ratio":
                at_bound = lambda v: v >= 0.99 * JEFFERY_MAX_ASPECT_RATIO  # noqa: E731
                rel = [0.0 if at_bound(a) and at_bound(b) else abs(a / b - 1.0) for a, b in pairs_]
            else:
                rel = [abs(a - b) / max(abs(b), 1e-12) for a, b in pairs_]
            ratios = [a / b for a, b in pairs_ if b != 0]
            row[name] = {"compared": len(rel), "within": sum(r <= rtol for r in rel), "max_rel": max(rel, default=None),
                         "median_ratio": float(np.median(ratios)) if ratios else None}
        rows.append(row)
        print(f"    {label}: " + ", ".join(f"{n} {row[n]['within']}/{row[n]['compared']}" for n in
                                           COMPARED_MEASURES), flush=True)
    return rows


def bench_changes(pairs) -> list[dict]:
    """Per tier, the cases (F1) whose class or tumble count changed between two datasets of the same
    cases, and the number of cases of each class before and after."""
    from ..analysis.orbits import CLASSES

    rows = []
    for label, before_path, after_path in pairs:
        before, after = _finished_rows([before_path]), _finished_rows([after_path])
        keys = sorted(k for k in after if k in before and k[3] == "F1")
        if not keys:
            print(f"    {label}: no cases in both (run the sweeps first)", flush=True)
            continue
        changed = [{"L": k[0], "G": k[1], "Kb": k[2], "before": before[k], "after": after[k]}
                   for k in keys if before[k] != after[k]]
        rows.append({"tier": label, "cases": len(keys), "changed": changed,
                     "class_changed": sum(before[k][0] != after[k][0] for k in keys),
                     "tumbles_changed": sum(before[k][1] != after[k][1] for k in keys),
                     "before": {c: sum(before[k][0] == c for k in keys) for c in CLASSES},
                     "after": {c: sum(after[k][0] == c for k in keys) for c in CLASSES}})
        print(f"    {label}: {len(keys)} cases, class changed in {rows[-1]['class_changed']}, "
              f"tumbles in {rows[-1]['tumbles_changed']}", flush=True)
    return rows
