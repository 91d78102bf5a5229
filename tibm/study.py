"""``python -m tibm study SWEEP_DIR``: the paper's results regenerated from a sweep, as one report.

Reads the sweep folder's dataset.csv and series.h5 (``python -m tibm sweep`` wrote them; both are
committed for the shipped sweeps, so no case folder is needed) and writes ``SWEEP_DIR/report/``
(or --out): ``report.md`` with

* orbit-class maps for F1 and F2 over G, L and Kb (Figs. 3-4);
* time at each inclination for near-rigid and complex filaments at G = 8, 16, 32 (Figs. 7-8);
* inclination against time for G = 32, Kb = 0.05 and three lengths (Figs. 9-10) and for
  L = 0.1, Kb = 0.025 and three shear rates (Figs. 11-12);
* FFT and spectrograms at L = 0.3 over G (Figs. 13-14) and, per G, a c-shape beside a complex
  case (Figs. 15-17);
* the ML stage (:mod:`tibm.ml.report`): Table 2 and Figs. 19-21 beside the paper's numbers, and
  the honest evaluation;
* a short discussion whose numbers are computed from the data.

Cases the paper's figures name but the sweep lacks are skipped with a note in the report. Where
every case's filaments have identical results (a symmetric set-up) the report shows one filament
and says so. With ``--alone ISOLATION_DIR`` (``scenes/isolation_sweep.yaml``'s folder) it adds the
neighbour's effect: each case's filament against the same filament alone.

A sweep whose arrangement columns vary (``scenes/arrangement_sweep.yaml``) gets the interaction
report instead: F1 against F2 by arrangement (D, offset), with the least gap between them, and
the honest protocol with and without the arrangement inputs (:mod:`tibm.ml.interaction`).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from collections import Counter
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

from .analysis.orbits import CLASSES  # noqa: E402

CLASS_COLOURS = ("#4c72b0", "#55a868", "#dd8452", "#c44e52", "#8172b3")  # rigid ... complex
EXIT_BAD_INPUT = 2


def _read_rows(sweep_dir: Path) -> list[dict]:
    path = sweep_dir / "dataset.csv"
    if not path.exists():
        raise ValueError(f"{sweep_dir}: no dataset.csv (run python -m tibm sweep first)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("L", "Kb", "G", "phi"):
            r[k] = float(r[k])
    return rows


def _tier(sweep_dir: Path) -> tuple[str | None, dict]:
    """The tier the sweep folder was run at and its cases' grid sizes and time steps (its
    sweep.json, Sweep.grid_and_step); None and {} where that is not recorded."""
    try:
        record = json.loads((sweep_dir / "sweep.json").read_text())
        return record.get("tier"), record.get("grid_and_step") or {}
    except (OSError, ValueError, AttributeError):
        return None, {}


def _check_same_tier(sweep_dir: Path, alone: Path) -> None:
    """Refuse an isolation sweep run on another grid or time step than the sweep (by what both
    sweep.json record, else by the tier's name)."""
    (tier, settings), (alone_tier, alone_settings) = _tier(sweep_dir), _tier(alone)
    differ = {k: (settings[k], alone_settings[k]) for k in settings.keys() & alone_settings.keys()
              if settings[k] != alone_settings[k]}
    if differ:
        raise ValueError(f"--alone {alone}: " + "; ".join(f"its {k} is {b} and this sweep's {a}" for k, (a, b) in differ.items())
                         + "; the neighbour's effect compares runs on the same grid and time step (run the isolation "
                         "sweep on that grid and time step)")
    if not (settings and alone_settings) and None not in (tier, alone_tier) and tier != alone_tier:
        raise ValueError(f"--alone {alone}: its tier is {alone_tier!r} and this sweep's {tier!r}; the neighbour's "
                         "effect compares runs on the same grid and time step (run the isolation sweep at that tier)")


def _case(rows, L, G, Kb):
    for r in rows:
        if np.isclose(r["L"], L) and np.isclose(r["G"], G) and np.isclose(r["Kb"], Kb) and r["status"] == "finished":
            return r["case_id"]
    return None


def parameter_map(codes: dict[tuple, int], colours, labels, title: str, path: Path) -> Path:
    """A map over Kb (columns) and (G, L) (rows, G = 8 at the bottom) of ``codes`` ((L, G, Kb) ->
    an index into ``colours`` and ``labels``), as the paper's Figs. 3-4 are laid out."""
    Ls, Gs, Kbs = (sorted({k[j] for k in codes}) for j in range(3))
    grid = np.full((len(Gs) * len(Ls), len(Kbs)), np.nan)
    for (L, G, Kb), code in codes.items():
        grid[Gs.index(G) * len(Ls) + Ls.index(L), Kbs.index(Kb)] = code
    fig, ax = plt.subplots(figsize=(8, 3.8))
    ax.imshow(grid, origin="lower", cmap=ListedColormap(colours), vmin=-0.5, vmax=len(colours) - 0.5, aspect="auto")
    ax.set_xticks(range(len(Kbs)))
    ax.set_xticklabels([f"{k:g}" for k in Kbs], rotation=60, fontsize=7)
    ax.set_yticks(range(len(Gs) * len(Ls)))
    ax.set_yticklabels([f"G={g:g}, L={L:g}" for g in Gs for L in Ls], fontsize=7)
    for j in range(1, len(Gs)):
        ax.axhline(j * len(Ls) - 0.5, color="white", linewidth=2)
    ax.set_xlabel("Kb")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in colours]
    ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def class_maps(rows: list[dict], out: Path, names: dict | None = None) -> list[Path]:
    """Figs. 3-4: per filament, the class over Kb and (G, L) (:func:`parameter_map`); ``names``:
    how the title names each filament (e.g. "F1 = F2")."""
    paths = []
    for fil in sorted({r["filament"] for r in rows}):
        codes = {(r["L"], r["G"], r["Kb"]): CLASSES.index(r["orbit_class"]) for r in rows
                 if r["filament"] == fil and r["orbit_class"] in CLASSES}
        paths.append(parameter_map(codes, CLASS_COLOURS, CLASSES, f"orbit class of {(names or {}).get(fil, fil)}",
                                   out / f"class_map_{fil}.png"))
    return paths


def _figure_set(archive: dict, rows, picks: list[tuple[float, float, float]], out: Path) -> tuple[list, list]:
    """combined figures for the cases (L, G, Kb) in the archive; returns (written, missing)."""
    from .analysis.figures import combined_figures

    runs, missing = [], []
    for L, G, Kb in picks:
        cid = _case(rows, L, G, Kb)
        if cid is None or cid not in archive:
            missing.append((L, G, Kb))
            continue
        runs.append(archive[cid])
    return (combined_figures(runs, out) if runs else []), missing


def _archive(sweep_dir: Path, finished: list[dict]) -> dict:
    """The sweep's series.h5, written first from the case folders if it is missing."""
    from .analysis.archive import ARCHIVE_FILE, read_archive, update_archive

    path = sweep_dir / ARCHIVE_FILE
    if not path.exists() and (sweep_dir / "cases").is_dir():
        update_archive(sweep_dir, {r["case_id"]: sweep_dir / "cases" / r["case_id"] for r in finished})
    return read_archive(path)


def _first_of_class(rows, L, G, label):
    """Kb of the stiffest case at (L, G) whose F1 has ``label``."""
    kbs = sorted((r["Kb"] for r in rows if r["filament"] == "F1" and np.isclose(r["L"], L) and np.isclose(r["G"], G)
                  and r["orbit_class"] == label), reverse=True)
    return kbs[0] if kbs else None


def _md_image(path: Path, base: Path, alt: str) -> str:
    return f"![{alt}]({path.relative_to(base).as_posix()})\n"


PEAK_TURNING_RTOL, PEAK_TURNING_ATOL_DEG = 0.02, 0.5  # "identical" filaments (identical_filaments)


def _progress(msg: str) -> None:
    print(f"[tibm study] {msg}", file=sys.stderr, flush=True)


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def identical_filaments(finished: list[dict]) -> bool:
    """True if every case has more than one filament and all its filaments have the same class
    and tumble count and a peak turning within PEAK_TURNING_RTOL (or PEAK_TURNING_ATOL_DEG): a
    symmetric set-up, where one filament stands for all. (The implicit coupling's iteration stops
    at a tolerance, not at round-off, so the images differ a little, most in chaotic orbits.)"""
    by_case: dict[str, list[dict]] = {}
    for r in finished:
        by_case.setdefault(r["case_id"], []).append(r)

    def turning_close(a, b):
        try:
            return bool(np.isclose(float(a), float(b), rtol=PEAK_TURNING_RTOL, atol=PEAK_TURNING_ATOL_DEG))
        except ValueError:
            return a == b

    def agree(a, b):
        return (a["orbit_class"] == b["orbit_class"] and str(a["tumbles"]) == str(b["tumbles"])
                and turning_close(a.get("peak_turning_deg", ""), b.get("peak_turning_deg", "")))

    return bool(by_case) and all(len(v) > 1 and all(agree(v[0], r) for r in v[1:]) for v in by_case.values())


def build_report(sweep_dir: Path, out: Path, repeats: int = 2, alone: Path | None = None) -> Path:
    """report.md (and its figures) in ``out`` from the sweep folder; with ``alone``, an isolation
    sweep's folder, also the neighbour's effect."""
    sweep_dir, out = Path(sweep_dir), Path(out)
    rows = _read_rows(sweep_dir)
    # the isolation sweep read first: a wrong folder is said before anything is drawn
    alone_rows = [r for r in _read_rows(Path(alone)) if r["status"] == "finished"] if alone is not None else []
    if alone is not None:
        _check_same_tier(sweep_dir, Path(alone))
    out.mkdir(parents=True, exist_ok=True)
    finished = [r for r in rows if r["status"] == "finished"]
    _progress(f"{sweep_dir}: reading dataset.csv and series.h5")
    archive = _archive(sweep_dir, finished)
    fils = sorted({r["filament"] for r in finished})
    symmetric = identical_filaments(finished)
    shown = fils[:1] if symmetric else fils  # the filaments the report shows
    name = {f: (" = ".join(fils) if symmetric else f) for f in shown}
    md = [f"# The paper's study, regenerated from `{sweep_dir.as_posix()}`\n\n",
          "Made by `python -m tibm study` from the sweep folder's dataset.csv (one row per case and filament) and "
          "series.h5 (each finished case's analysis and its series at the output interval) alone: no case folder "
          "is read, and every number and figure below is computed from those two files. "
          "The paper's values are quoted beside ours where it gives them.\n"]
    n_cases = len({r["case_id"] for r in rows})
    n_done = len({r["case_id"] for r in finished})
    md.append(f"\nCases: {n_cases}, finished {n_done}, failed or not run {n_cases - n_done}.\n")
    if symmetric:
        md.append(f"\n{' and '.join(fils)} have the same class and tumble count in all {_plural(n_done, 'case')}, and "
                  f"their peak turning agrees to {100 * PEAK_TURNING_RTOL:g} % (or {PEAK_TURNING_ATOL_DEG:g} deg): in this "
                  "set-up they are images of each other under a half turn about the channel centre. They are shown "
                  f"once, as {name[shown[0]]}.\n")

    _progress("orbit-class maps")
    md.append("\n## Orbit classes over G, L and Kb (Figs. 3-4)\n\n")
    for p in class_maps([r for r in finished if r["filament"] in shown], out, name):
        md.append(_md_image(p, out, f"orbit class of {name[p.stem.split('_')[-1]]}"))
    md.append("\n| filament | " + " | ".join(CLASSES) + " |\n|---|" + "---|" * len(CLASSES) + "\n")
    for f in shown:
        md.append(f"| {name[f]} | " + " | ".join(str(sum(1 for r in finished if r["filament"] == f and r["orbit_class"] == c))
                                             for c in CLASSES) + " |\n")
    by_case: dict[str, dict] = {}
    for r in finished:
        by_case.setdefault(r["case_id"], {})[r["filament"]] = r["orbit_class"]
    same = sum(1 for v in by_case.values() if len(set(v.values())) == 1)
    if not symmetric and len(fils) > 1:
        md.append(f"\n{' and '.join(fils)} have the same class in {same} of {_plural(len(by_case), 'case')}.\n")
    md.append(f"\nphi range of each class ({name[shown[0]]}):\n\n| class | cases | phi min | phi max |\n|---|---|---|---|\n")
    for c in CLASSES:
        phis = [r["phi"] for r in finished if r["filament"] == shown[0] and r["orbit_class"] == c]
        if phis:
            md.append(f"| {c} | {len(phis)} | {min(phis):.3g} | {max(phis):.3g} |\n")

    sections = [
        ("Time at each inclination, near-rigid filaments (Fig. 7: L = 0.1, Kb = 1)", "fig07",
         [(0.1, g, 1.0) for g in (8, 16, 32)], ("time_at_angle",)),
        ("Time at each inclination, complex filaments (Fig. 8: L = 0.3, Kb = 1e-4)", "fig08",
         [(0.3, g, 1e-4) for g in (8, 16, 32)], ("time_at_angle",)),
        ("Inclination against time, G = 32, Kb = 0.05, three lengths (Figs. 9-10)", "fig09_10",
         [(L, 32, 0.05) for L in (0.1, 0.2, 0.3)], ("angle",)),
        ("Inclination against time, L = 0.1, Kb = 0.025, three shear rates (Figs. 11-12)", "fig11_12",
         [(0.1, g, 0.025) for g in (8, 16, 32)], ("angle",)),
        ("Deformation spectra at L = 0.3, Kb = 0.01 over G (Figs. 13-14)", "fig13_14",
         [(0.3, g, 0.01) for g in (8, 16, 32)], ("spectra",)),
    ]
    notes = {}
    for g, fig in ((8, "15"), (16, "16"), (32, "17")):
        kbs = {c: _first_of_class(finished, 0.3, g, c) for c in ("c-shape", "complex")}
        title = f"C-shape beside complex at G = {g}, L = 0.3 (Fig. {fig})"
        sections.append((title, f"fig{fig}", [(0.3, g, kb) for kb in kbs.values() if kb is not None], ("spectra",)))
        if None in kbs.values():
            notes[title] = (f"\nNo finished {' or '.join(c for c, kb in kbs.items() if kb is None)} case at L = 0.3, "
                            f"G = {g:g} in this sweep.\n")
    for title, folder, picks, kinds in sections:
        _progress(f"figures: {title.split(' (')[0]}")
        md.append(f"\n## {title}\n\n")
        written, missing = _figure_set(archive, finished, picks, out / folder)
        written = {Path(p).name for p in written}
        for kind in kinds:
            for f in shown:
                if f"{kind}_{f}.png" in written:
                    md.append(_md_image(out / folder / f"{kind}_{f}.png", out, f"{kind} {name[f]}"))
        absent = [k for k in missing if _case(finished, *k) is None]
        unarchived = [k for k in missing if k not in absent]
        if absent:
            md.append("\nNo finished case in this sweep for (L, G, Kb) = " + _cases(absent) + ".\n")
        md.append(notes.get(title, ""))
        if unarchived:
            md.append("\nFinished but without series in series.h5 (run the sweep again to archive them): (L, G, Kb) = "
                      + _cases(unarchived) + ".\n")
        tumbles = [(r["L"], r["G"], r["Kb"], name[r["filament"]], r["tumbles"], r["orbit_class"]) for r in finished
                   if r["filament"] in shown and any(np.isclose(r["L"], a) and np.isclose(r["G"], b) and np.isclose(r["Kb"], c)
                                                     for a, b, c in picks)]
        if tumbles:
            md.append("\n| L | G | Kb | filament | tumbles | class |\n|---|---|---|---|---|---|\n")
            md.extend(f"| {a:g} | {b:g} | {c:g} | {f} | {t} | {k} |\n" for a, b, c, f, t, k in tumbles)
    md.append("\nThe paper counts 4, 2 and 1 rotations for F1 at L = 0.1, 0.2, 0.3 (G = 32, Kb = 0.05) over "
              "t = 2, and 4, 2, 1 for G = 32, 16, 8 at L = 0.1 (Kb = 0.025); our tumbles are half turns "
              "(passages through the vertical) over t = 3.\n")

    _progress("against the paper")
    md.append(paper_comparison(finished, archive, shown, name))
    if alone is not None:
        _progress(f"the neighbour's effect, against {alone}")
        pairs = neighbour_pairs(finished, archive, alone_rows, _archive(Path(alone), alone_rows), shown[0])
        md.append(neighbour_section(pairs, out, name[shown[0]], Path(alone)))

    md.append("\n## Predicting the orbit class (Table 2, Figs. 19-21)\n\n")
    from .ml.data import DatasetError, load_dataset
    from .ml.report import run_ml

    try:
        datasets = load_dataset(sweep_dir / "dataset.csv", drop_rare=True)
    except DatasetError as exc:
        md.append(f"The ML stage could not run on this dataset: {exc}\n")
        datasets = None
    if datasets:
        datasets = {f: d for f, d in datasets.items() if f in shown}
        _progress(f"ML stage: the paper's protocol and the nested CV ({_plural(repeats, 'repeat')}; the longest stage)")
        res = run_ml(datasets, out / "ml", repeats=repeats, same={f: fils if symmetric else [f] for f in datasets})
        md.append("Samples per class (classes with fewer than 2 samples would be left out): "
                  + "; ".join(f"{name[f]}: " + ", ".join(f"{c} {n}" for c, n in cc.items()) for f, cc in res["class_counts"].items())
                  + ".\n\n")
        dropped = {f: [c for c in CLASSES if c not in res["class_counts"][f] and
                       any(r["filament"] == f and r["orbit_class"] == c for r in finished)] for f in datasets}
        if any(dropped.values()):
            md.append("Left out for having one sample: " + "; ".join(f"{name[f]}: {', '.join(cs)}" for f, cs in dropped.items() if cs)
                      + ".\n\n")
        md.append("Paper's protocol (pooled 10-fold stratified CV, seed 1, inputs L, Kb, G scaled to [0, 1]); "
                  "ours with the paper's value in brackets:\n\n")
        md.append((out / "ml/table2.md").read_text())
        md.append("\n" + _md_image(out / "ml/accuracy.png", out, "accuracy"))
        for f in sorted(datasets):
            md.append(_md_image(out / f"ml/confusion_{f}.png", out, f"confusion {name[f]}"))
        md.append("\nHonest evaluation (nested CV: hyper-parameters, and in the first table the model and feature "
                  f"set too, chosen inside each outer training fold; {_plural(res['repeats'], 'repeat')}; "
                  "95 % Wilson intervals):\n\n")
        md.append((out / "ml/honest.md").read_text())
        md.append(_discussion(res, name, finished, shown))
    report = out / "report.md"
    report.write_text("".join(md))
    _progress(f"wrote {report}")
    return report


# the paper's rotation counts over t = 2 (Figs. 9-12, F1): (L, G, Kb) -> count
PAPER_ROTATIONS = {(0.1, 32, 0.05): 4, (0.2, 32, 0.05): 2, (0.3, 32, 0.05): 1,
                   (0.1, 32, 0.025): 4, (0.1, 16, 0.025): 2, (0.1, 8, 0.025): 1}
PAPER_SPAN = 2.0
# the paper's Fig. 2 cases: (L, G, Kb) -> its class
PAPER_FIG2 = {(0.3, 8, 0.5): "rigid", (0.3, 16, 0.5): "springy", (0.3, 16, 0.01): "c-shape / s-shape / complex"}
# linear stability of a straight inextensible line held at -45 deg in unbounded 2-D Stokes shear:
# the first (C) mode is unstable above phi = 10.6, the second (S) above 46.8 (docs/analysis.md, "Buckling onset, the linear estimate")
LINEAR_PHI_C, LINEAR_PHI_S = 10.6, 46.8
BUCKLED = ("c-shape", "s-shape", "complex")


def jeffery_aspect_ratio(shear_rate: float, half_turns: float, span: float) -> float:
    """The Jeffery aspect ratio r_e >= 1 whose orbit makes ``half_turns`` half turns in ``span``
    (half period pi (r + 1/r) / G); nan where no Jeffery orbit is that fast (r + 1/r < 2)."""
    q = abs(shear_rate) * span / (np.pi * half_turns)  # r + 1/r
    return float((q + np.sqrt(q * q - 4.0)) / 2.0) if q >= 2.0 else float("nan")


def buckling_time(t: np.ndarray, total_turning_deg: np.ndarray) -> float:
    """The first output at which the filament is bent past the springy limit (total turning
    above SPRINGY_MAX_TURNING_DEG: a C, S or complex shape has begun); nan if it never is."""
    from .analysis.orbits import SPRINGY_MAX_TURNING_DEG

    k = np.flatnonzero(np.asarray(total_turning_deg) > SPRINGY_MAX_TURNING_DEG)
    return float(t[k[0]]) if k.size else float("nan")


def neighbour_pairs(finished: list[dict], archive: dict, alone: list[dict], alone_archive: dict,
                    filament: str = "F1") -> list[dict]:
    """Per (L, G, Kb) in both sweeps: ``filament`` beside its neighbour against the same filament
    alone (the isolation sweep's F1): classes, tumbles, first tumble time, peak turning, buckling time."""
    alone_by = {(r["L"], r["G"], r["Kb"]): r for r in alone if r["filament"] == "F1" and r["status"] == "finished"}
    out = []
    for r in finished:
        if r["filament"] != filament:
            continue
        key = next((k for k in alone_by if np.allclose(k, (r["L"], r["G"], r["Kb"]))), None)
        if key is None:
            continue
        a = alone_by[key]
        item = {"L": r["L"], "G": r["G"], "Kb": r["Kb"], "phi": r["phi"],
                "class_pair": r["orbit_class"], "class_alone": a["orbit_class"],
                "tumbles_pair": str(r["tumbles"]), "tumbles_alone": str(a["tumbles"]),
                "peak_pair": _number(r.get("peak_turning_deg")), "peak_alone": _number(a.get("peak_turning_deg"))}
        for side, entry, name in (("pair", archive.get(r["case_id"]), filament),
                                  ("alone", alone_archive.get(a["case_id"]), "F1")):
            first = buckle = float("nan")
            if entry is not None:
                t, series, analysis = entry
                j = next((i for i, f in enumerate(analysis["filaments"]) if f["name"] == name), 0)
                times = analysis["filaments"][j]["tumbles"]["times"]
                first = float(times[0]) if times else float("nan")
                buckle = buckling_time(t, series[j]["total_turning_deg"])
            item[f"first_tumble_{side}"], item[f"buckling_{side}"] = first, buckle
        out.append(item)
    return out


def _number(text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


NEIGHBOUR_COLOURS = ("#d9d9d9", "#f2b447", "#c44e52")  # same orbit, tumbles changed, class changed


def neighbour_map(pairs: list[dict], path: Path, name: str) -> Path:
    """Where the neighbour changes the orbit (:func:`parameter_map`): the same orbit, a changed
    tumble count, or a changed class."""
    codes = {(p["L"], p["G"], p["Kb"]): 2 if p["class_pair"] != p["class_alone"]
             else 1 if p["tumbles_pair"] != p["tumbles_alone"] else 0 for p in pairs}
    return parameter_map(codes, NEIGHBOUR_COLOURS, ("same class and tumbles", "tumble count changed", "class changed"),
                         f"{name} beside its neighbour, against alone", path)


def _median_shift(values) -> str:
    v = [x for x in values if np.isfinite(x)]
    return f"{np.median(v):+.3g} ({len(v)})" if v else "-"


def neighbour_section(pairs: list[dict], out: Path, name: str, alone_dir: Path) -> str:
    """The report's section on what the neighbour changes, every number computed from ``pairs``."""
    from .ml.evaluate import wilson_interval

    md = [f"\n## The neighbour's effect ({name} against the same filament alone)\n\n",
          f"The isolation baseline `{Path(alone_dir).as_posix()}` runs each (L, G, Kb) case with one filament alone "
          f"in the same channel, at F1's place, on the same grid and time step. Matched cases: {len(pairs)}.\n\n"]
    if not pairs:
        return "".join(md) + "No case of this sweep is in the isolation sweep.\n"
    md.append(_md_image(neighbour_map(pairs, out / "neighbour_map.png", name), out, "neighbour map"))
    n = len(pairs)
    changed = [p for p in pairs if p["class_pair"] != p["class_alone"]]
    tumbles = [p for p in pairs if p["tumbles_pair"] != p["tumbles_alone"]]
    lo, hi = wilson_interval(len(changed), n)
    md.append(f"\nThe neighbour changes the orbit class in {len(changed)} of {_plural(n, 'case')} "
              f"({100 * len(changed) / n:.0f} %, 95 % Wilson interval [{100 * lo:.0f}, {100 * hi:.0f}] %) and the "
              f"tumble count in {len(tumbles)}.")
    # a complex orbit's tumble count is the measure most sensitive to the initial data: a 1e-4 deg
    # nudge of the initial angles moves some by one or two (docs/validation.md, "Accuracy of the
    # sweep tiers"), so changes of that kind are counted apart from the others
    by_one = [p for p in tumbles if p["class_pair"] == p["class_alone"] == "complex"
              and abs(_number(p["tumbles_pair"]) - _number(p["tumbles_alone"])) == 1]
    if tumbles:
        per_G = ", ".join(f"G = {G:g}: {sum(p['G'] == G for p in by_one)}" for G in sorted({p["G"] for p in by_one}))
        md.append(f" Of the tumble-count changes, {len(by_one)} {'is' if len(by_one) == 1 else 'are'} by one tumble "
                  f"in an orbit complex both beside its neighbour and alone{f' ({per_G})' if by_one else ''}, the "
                  "kind of change a nudge of the initial angles far below the discretisation error can also make; "
                  f"{len(tumbles) - len(by_one)} {'is' if len(tumbles) - len(by_one) == 1 else 'are'} of another kind.")
    md.append("\n\n| G | L | cases | class changed | tumbles changed | median shift of the first tumble | "
              "median shift of the buckling time | median change of the peak turning (deg) |\n"
              "|---|---|---|---|---|---|---|---|\n")
    blocks = {}
    for G in sorted({p["G"] for p in pairs}):
        for L in sorted({p["L"] for p in pairs}):
            sub = [p for p in pairs if p["G"] == G and p["L"] == L]
            if not sub:
                continue
            k = sum(p["class_pair"] != p["class_alone"] for p in sub)
            blocks[(G, L)] = (k, len(sub))
            md.append(f"| {G:g} | {L:g} | {len(sub)} | {k} | {sum(p['tumbles_pair'] != p['tumbles_alone'] for p in sub)} | "
                      f"{_median_shift(p['first_tumble_pair'] - p['first_tumble_alone'] for p in sub)} | "
                      f"{_median_shift(p['buckling_pair'] - p['buckling_alone'] for p in sub)} | "
                      f"{_median_shift(p['peak_pair'] - p['peak_alone'] for p in sub)} |\n")
    md.append("\nShifts are paired less alone (time in the flow's units), with the number of cases in which both "
              "runs have the event in brackets; a negative shift: the neighbour brings it earlier.\n")
    if changed:
        md.append("\nClasses beside the neighbour / alone: " + ", ".join(
            f"{c} {sum(p['class_pair'] == c for p in pairs)} / {sum(p['class_alone'] == c for p in pairs)}"
            for c in CLASSES) + ". The changes, alone to beside the neighbour: " + ", ".join(
            f"{a} to {b} {k}" for (a, b), k in Counter((p["class_alone"], p["class_pair"]) for p in changed)
            .most_common()) + ".\n")
        md.append("\nCases whose class the neighbour changes (paired / alone): "
                  + "; ".join(f"L = {p['L']:g}, G = {p['G']:g}, Kb = {p['Kb']:g}: {p['class_pair']} / {p['class_alone']}"
                              for p in changed) + ".\n")

    def share(k, m):
        lo, hi = wilson_interval(k, m)
        return f"{k} of {m} ({100 * k / m:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}])"

    lengths = sorted({p["L"] for p in pairs})
    if len(lengths) > 1:
        md.append("\nBy length, the class changes in " + "; ".join(
            f"{share(sum(p['class_pair'] != p['class_alone'] for p in pairs if p['L'] == L), sum(p['L'] == L for p in pairs))} "
            f"at L = {L:g}" for L in lengths) + " (95 % Wilson intervals).\n")
    claim = next((v for k, v in blocks.items() if np.allclose(k, (32, 0.2))), None)
    if claim:
        k, m = claim
        rest_k, rest_m = len(changed) - k, n - m
        md.append(f"\nThe paper concludes that F1 \"significantly impacts\" F2 at L ~ 0.2, G ~ 32. Here the neighbour "
                  f"changes the class in {k} of {_plural(m, 'case')} of that block and in {rest_k} of {rest_m} elsewhere"
                  + (f" ({100 * k / m:.0f} % against {100 * rest_k / rest_m:.0f} %)" if rest_m else "") + ".")
        if rest_m:
            # does the block stand out? Fisher's exact test on the 2 x 2 table (block / elsewhere x
            # changed / not), two-sided: exact at these counts, where a chi-squared test is not
            from scipy.stats import fisher_exact

            p_value = fisher_exact([[k, m - k], [rest_k, rest_m - rest_k]]).pvalue
            verdict = ("the block does not stand out" if p_value >= 0.05 else
                       f"the block stands out, with {'more' if k / m > rest_k / rest_m else 'fewer'} changes")
            md.append(f" With intervals: {share(k, m)} in the block, {share(rest_k, rest_m)} elsewhere; "
                      f"Fisher's exact test p = {p_value:.2g}: {verdict}.")
        md.append("\n")
    return "".join(md)


def _key(value) -> float:
    return round(float(value), 9)


def _differs(v: dict) -> bool:
    return v["F1"]["orbit_class"] != v["F2"]["orbit_class"] or str(v["F1"]["tumbles"]) != str(v["F2"]["tumbles"])


def arrangement_section(finished: list[dict], archive: dict) -> str:
    """F1 against F2 in each arrangement (the values of the arrangement columns that vary in the
    sweep, as F1's rows give them): the cases where their classes or tumble counts differ, and
    the least gap between them (near contacts flagged)."""
    from .ml.evaluate import wilson_interval
    from .ml.interaction import ARRANGEMENT_COLUMNS

    by_case: dict[str, dict] = {}
    for r in finished:
        by_case.setdefault(r["case_id"], {})[r["filament"]] = r
    cases = [v for v in by_case.values() if "F1" in v and "F2" in v and v["F1"].get("D") not in (None, "")]
    if not cases:
        return "\n## F1 against F2, by arrangement\n\nNo finished two-filament case.\n"
    def same_as_own(c):  # L_other equal to L in every case (equal filaments) says nothing
        own = {"L_other": "L", "Kb_other": "Kb"}.get(c)
        return own is not None and all(np.isclose(float(v["F1"][c]), float(v["F1"][own])) for v in cases)

    cols = [c for c in ARRANGEMENT_COLUMNS if len({_key(v["F1"][c]) for v in cases}) > 1 and not same_as_own(c)]
    cols = cols or ["D"]
    md = ["\n## F1 against F2, by arrangement\n\n",
          "Arrangement columns as F1's rows give them (D and offset: F2's midpoint less F1's at t = 0, along and "
          "across the flow; `_other`: F2's value). F1 and F2 differ where their classes or tumble counts do; the "
          "least gap is over the run, in grid cells (a near contact: under 2 cells, where the two filaments' "
          "delta stencils overlap).\n\n",
          "| " + " | ".join(cols) + " | cases | class differs | tumbles differ | near contacts | median least gap (cells) |\n"
          "|" + "---|" * (len(cols) + 5) + "\n"]
    groups: dict[tuple, list] = {}
    for v in cases:
        groups.setdefault(tuple(_key(v["F1"][c]) for c in cols), []).append(v)
    for key, sub in sorted(groups.items()):
        pairs = [archive.get(v["F1"]["case_id"], (None, None, {}))[2].get("pair") for v in sub]
        gaps = [p["min_gap_cells"] for p in pairs if p]
        near = sum(1 for p in pairs if p and p["near_contact"])
        md.append("| " + " | ".join(f"{k:g}" for k in key) + f" | {len(sub)} | "
                  f"{sum(v['F1']['orbit_class'] != v['F2']['orbit_class'] for v in sub)} | "
                  f"{sum(str(v['F1']['tumbles']) != str(v['F2']['tumbles']) for v in sub)} | "
                  + (f"{near} | {np.median(gaps):.3g} |\n" if gaps else "- | - |\n"))
    for j, c in enumerate(cols):
        md.append(f"\nBy {c} alone (the share of cases whose F1 and F2 differ in class or tumble count, with its 95 % "
                  f"Wilson interval):\n\n| {c} | cases | differ | share |\n|---|---|---|---|\n")
        for value in sorted({k[j] for k in groups}):
            sub = [v for k, g in groups.items() if k[j] == value for v in g]
            k = sum(_differs(v) for v in sub)
            lo, hi = wilson_interval(k, len(sub))
            md.append(f"| {value:g} | {len(sub)} | {k} | {100 * k / len(sub):.0f} % [{100 * lo:.0f}, {100 * hi:.0f}] |\n")
    differ = [v for v in cases if _differs(v)]
    if differ:
        md.append("\nCases where F1 and F2 differ (class and tumbles, F1 / F2): "
                  + "; ".join(f"L = {v['F1']['L']:g}, G = {v['F1']['G']:g}, Kb = {v['F1']['Kb']:g}, "
                              + ", ".join(f"{c} = {_key(v['F1'][c]):g}" for c in cols)
                              + f": {v['F1']['orbit_class']} {v['F1']['tumbles']} / {v['F2']['orbit_class']} "
                              f"{v['F2']['tumbles']}" for v in differ) + ".\n")
    return "".join(md)


def build_interaction_report(sweep_dir: Path, out: Path, repeats: int = 2, models=None) -> Path:
    """report.md for a sweep over arrangements of the pair: F1 against F2 by arrangement, and
    whether knowing the arrangement improves the honest prediction of each filament's class."""
    from .ml.interaction import MODEL_FILE, compare_inputs, comparison_markdown, save_models

    sweep_dir, out = Path(sweep_dir), Path(out)
    rows = _read_rows(sweep_dir)
    out.mkdir(parents=True, exist_ok=True)
    finished = [r for r in rows if r["status"] == "finished"]
    _progress(f"{sweep_dir}: reading dataset.csv and series.h5")
    archive = _archive(sweep_dir, finished)
    n_cases, n_done = len({r["case_id"] for r in rows}), len({r["case_id"] for r in finished})
    md = [f"# F1 and F2 over the arrangements of `{sweep_dir.as_posix()}`\n\n",
          "Made by `python -m tibm study` from the sweep folder's dataset.csv and series.h5 alone; every number "
          "below is computed from those two files.\n",
          f"\nCases: {n_cases}, finished {n_done}, failed or not run {n_cases - n_done}.\n"]
    _progress("F1 against F2 by arrangement")
    md.append(arrangement_section(finished, archive))
    _progress(f"ML: the honest protocol with and without the arrangement ({_plural(repeats, 'repeat')})")
    md.append("\n## Does knowing the arrangement help predict the class?\n\n"
              "The honest protocol (model and hyper-parameters chosen inside each outer training fold) on (L, Kb, G) "
              "and on (L, Kb, G) with the arrangement inputs that vary here, on the same folds; 95 % Wilson "
              "intervals; McNemar's exact test on the first repeat.\n\n")
    kw = {"models": models} if models else {}
    comparison = compare_inputs(sweep_dir / "dataset.csv", repeats=repeats, **kw)
    md.append(comparison_markdown(comparison))
    if comparison:
        model = save_models(comparison, out / MODEL_FILE)
        md.append(f"\nThe best model on the arrangement inputs, refitted on all rows, is `{model.name}` beside this "
                  "report: " + "; ".join(f"{f} {r['saved']['model']} on ({', '.join(r['saved']['inputs'])}), mean "
                                         f"accuracy {r['saved']['cv_accuracy']:.3f}" for f, r in comparison.items())
                  + f". `python -m tibm predict --model {model.as_posix()} --length L --bending KB --shear-rate G` "
                  "with the arrangement options (`--separation`, `--offset`, `--f2-bending`, `--f2-angle`, ...) "
                  "asks it.\n")
    report = out / "report.md"
    report.write_text("".join(md))
    _progress(f"wrote {report}")
    return report


def _against_paper_best(accuracy: float, low: float, high: float, best: float = 0.889) -> str:
    """Our accuracy with its interval against the paper's best KNN accuracy (on its own data)."""
    where = ("above" if low > best else "below" if high < best else
             "not clearly above" if accuracy > best else "not clearly below" if accuracy < best else "level with")
    return f"{where} the paper's best ({best:.3f}, on the paper's data) once its interval is counted"


def _cases(keys) -> str:
    """(L, G, Kb) triples as "(0.1, 16, 1), (0.1, 32, 1)"."""
    return ", ".join(f"({a:g}, {b:g}, {c:g})" for a, b, c in keys)


def _fmt_r(r: float) -> str:
    return "none (faster than any Jeffery orbit)" if np.isnan(r) else f"{r:.2f}"


def paper_comparison(finished: list[dict], archive: dict, shown: list[str], name: dict) -> str:
    """The paper's tumbling counts, buckling onset and class map against ours (markdown)."""
    f0 = shown[0]
    rows = {(r["L"], r["G"], r["Kb"]): r for r in finished if r["filament"] == f0}
    md = ["\n## Against the paper\n\n",
          f"Tumbling ({name[f0]}; Figs. 9-12). The paper counts rotations over t = {PAPER_SPAN:g} without saying "
          "whether a rotation is a half turn (the filament's direction reversed, our tumble) or a full one. A rigid "
          "rod's Jeffery orbit makes a half turn every pi (r_e + 1/r_e) / G; the last two columns give the aspect "
          "ratio r_e a Jeffery orbit needs to make the paper's count either way, beside the r_e fitted to our run "
          "(near-rigid classes only).\n\n",
          f"| L | G | Kb | our class | our tumbles by t = {PAPER_SPAN:g} | over the run | our fitted r_e | paper's count "
          "| r_e for the paper's count as half turns | as full turns |\n|---|---|---|---|---|---|---|---|---|---|\n"]
    for (L, G, Kb), n in PAPER_ROTATIONS.items():
        r = next((v for k, v in rows.items() if np.allclose(k, (L, G, Kb))), None)
        if r is None:
            md.append(f"| {L:g} | {G:g} | {Kb:g} | no finished case | | | | {n} | "
                      f"{_fmt_r(jeffery_aspect_ratio(G, n, PAPER_SPAN))} | {_fmt_r(jeffery_aspect_ratio(G, 2 * n, PAPER_SPAN))} |\n")
            continue
        entry = archive.get(r["case_id"])
        a = next((f for f in entry[2]["filaments"] if f["name"] == f0), None) if entry else None
        by_span = sum(1 for t in a["tumbles"]["times"] if t <= PAPER_SPAN) if a else "not archived"
        fit = f"{a['jeffery']['aspect_ratio']:.2f}" if a and a.get("jeffery") else "-"
        md.append(f"| {L:g} | {G:g} | {Kb:g} | {r['orbit_class']} | {by_span} | {r['tumbles']} | {fit} | {n} | "
                  f"{_fmt_r(jeffery_aspect_ratio(G, n, PAPER_SPAN))} | {_fmt_r(jeffery_aspect_ratio(G, 2 * n, PAPER_SPAN))} |\n")

    md.append("\nBuckling onset: per (G, L), the largest phi = mu G L^3 / Kb whose filament stays unbuckled (rigid or "
              "springy) and the smallest that buckles (c-shape, s-shape or complex). For comparison: the paper's "
              "Fig. 2 cases, " + "; ".join(f"L = {L:g}, G = {G:g}, Kb = {Kb:g} (phi = {10 * G * L**3 / Kb:.3g}): {c}"
                                           for (L, G, Kb), c in PAPER_FIG2.items())
              + f"; and a linear estimate, the first shape mode of a straight line held at -45 deg in unbounded 2-D "
              f"Stokes shear unstable above phi = {LINEAR_PHI_C:g} (C) and {LINEAR_PHI_S:g} (S).\n\n"
              "| G | L | unbuckled up to phi | buckled from phi | buckled cases (of the Kb values) |\n|---|---|---|---|---|\n")
    Gs, Ls = sorted({k[1] for k in rows}), sorted({k[0] for k in rows})
    for G in Gs:
        for L in Ls:
            sub = [v for k, v in rows.items() if k[1] == G and k[0] == L]
            flat = [v["phi"] for v in sub if v["orbit_class"] not in BUCKLED]
            bent = [v["phi"] for v in sub if v["orbit_class"] in BUCKLED]
            md.append(f"| {G:g} | {L:g} | {max(flat):.3g} | " if flat else f"| {G:g} | {L:g} | - | ")
            md.append(f"{min(bent):.3g} | {len(bent)} of {len(sub)} |\n" if bent else f"- | 0 of {len(sub)} |\n")

    md.append("\nClass map by the paper's sub-groups (its Figs. 3-4 are read in nine blocks of shear rate and length; "
              "its text: the low-shear, short block is dominated by rigid orbits and the high-shear, long block by "
              "complex ones). Ours, the classes of each block over its Kb values:\n\n"
              "| G | L | " + " | ".join(CLASSES) + " | most common |\n|---|---|" + "---|" * (len(CLASSES) + 1) + "\n")
    for G in Gs:
        for L in Ls:
            sub = [v["orbit_class"] for k, v in rows.items() if k[1] == G and k[0] == L]
            counts = [sub.count(c) for c in CLASSES]
            md.append(f"| {G:g} | {L:g} | " + " | ".join(str(c) for c in counts)
                      + f" | {CLASSES[int(np.argmax(counts))]} |\n")
    return "".join(md)


def _discussion(res: dict, name: dict, finished: list[dict], shown: list[str]) -> str:
    lines = ["\n## Discussion\n\n"]
    for f in sorted(res["saved_models"]):
        knn = res["paper_protocol"][f]["rows"]["KNN"]
        honest = [r for r in res["honest"] if r["filament"] == f]
        sel = res["selected"][f]
        raw_knn = next(r for r in honest if r["model"] == "KNN" and r["features"] == "raw")
        top_choice = next(iter(sel["chosen"]))
        lines.append(
            f"* {name[f]}: the paper's protocol gives KNN ({knn['chosen']}) accuracy {knn['accuracy']:.3f} "
            f"[{knn['accuracy_low']:.2f}, {knn['accuracy_high']:.2f}] and ROC area {knn['roc_area']:.3f} (paper, "
            f"KNN on F2: 0.889 and 0.929). With k chosen inside the training folds KNN on the same inputs reaches "
            f"{raw_knn['accuracy']:.3f} [{raw_knn['accuracy_low']:.2f}, {raw_knn['accuracy_high']:.2f}]. Choosing the "
            f"model and inputs inside each training fold as well gives {sel['accuracy']:.3f} "
            f"[{sel['accuracy_low']:.2f}, {sel['accuracy_high']:.2f}] (most often chosen: {top_choice}), "
            + _against_paper_best(sel["accuracy"], sel["accuracy_low"], sel["accuracy_high"]) + ".\n")
        best = {kind: max((r["accuracy"] for r in honest if r["features"] == kind), default=float("nan"))
                for kind in ("raw", "logphi", "raw+logphi")}
        lines.append(f"* {name[f]}, best single configuration by inputs (optimistic, picked on the same folds): "
                     f"raw (L, Kb, G) {best['raw']:.3f}, log phi alone {best['logphi']:.3f}, both {best['raw+logphi']:.3f}.\n")
    for f in shown:
        counts = [int(r["tumbles"]) for r in finished if r["filament"] == f and str(r["tumbles"]).isdigit()]
        if counts:
            values, n = np.unique(counts, return_counts=True)
            lines.append(f"* Tumbles (half turns) of {name[f]} over the run: "
                         + ", ".join(f"{_plural(int(v), 'tumble')} in {_plural(int(c), 'case')}" for v, c in zip(values, n))
                         + ". The paper counts up to 4-6 rotations over t = 2 for L = 0.1 at G = 32.\n")
    return "".join(lines)


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm study", description="The paper's results from a sweep.")
    p.add_argument("sweep_dir", type=Path)
    p.add_argument("--out", type=Path, help="report folder (default: SWEEP_DIR/report)")
    p.add_argument("--repeats", type=int, default=2, help="repeats of the nested CV (default 2)")
    p.add_argument("--alone", type=Path, metavar="ISOLATION_DIR",
                   help="an isolation sweep's folder (scenes/isolation_sweep.yaml): adds the neighbour's effect")
    args = p.parse_args(argv)
    from .ml.interaction import arrangement_inputs

    try:
        out = args.out or args.sweep_dir / "report"
        if (args.sweep_dir / "dataset.csv").exists() and arrangement_inputs(args.sweep_dir / "dataset.csv"):
            if args.alone is not None:  # the isolation baseline is per (L, G, Kb) of the paper's arrangement
                raise ValueError(f"--alone {args.alone}: {args.sweep_dir} is a sweep over arrangements; the neighbour's "
                                 "effect is measured on a sweep of the paper's arrangement (scenes/paper_sweep.yaml)")
            report = build_interaction_report(args.sweep_dir, out, args.repeats)  # a sweep over arrangements
        else:
            report = build_report(args.sweep_dir, out, args.repeats, args.alone)
    except ValueError as exc:
        print(f"error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return 0
