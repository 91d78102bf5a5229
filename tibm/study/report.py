"""The study's reports put together: data (:mod:`.data`) -> statistics (:mod:`.statistics`) ->
figures (:mod:`.figures`) -> markdown (:mod:`.markdown`), section by section."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..analysis import dataset
from ..analysis.orbits import CLASSES
from .data import (PEAK_TURNING_ATOL_DEG, PEAK_TURNING_RTOL, Study, case_id, first_of_class, measures_by_case,
                   neighbour_pairs, read_rows, read_study, read_sweep_archive)
from .figures import class_maps, figure_set, measure_maps, measures_against_phi, neighbour_map
from .uncertainty import sweep_uncertainty
from . import ensemble
from .claims import BAND_KEYS, interaction_counts, paper_comparison
from .markdown import cases, continuous_section, discussion, kb_cell, md_image, outside_section, plural, sensitivity_section
from .neighbour import arrangement_section, neighbour_section


def progress(msg: str) -> None:
    print(f"[tibm study] {msg}", file=sys.stderr, flush=True)


def build_report(sweep_dir: Path, out: Path, repeats: int = 2, alone: Path | None = None, screens=(),
                 ensemble: Path | None = None, grids=()) -> Path:
    """report.md (and its figures) in ``out`` from the sweep folder; with ``alone``, an isolation
    sweep's folder, also the neighbour's effect; with ``screens`` (sweep folders of the same
    cases under a nudge or a finer dt), the sensitive outcomes, and with ``ensemble`` (the
    ensemble sweep's folder) their distributions, whose majority classes the ML stage trains on;
    with ``grids`` (the check cases on two finer grids), the grid uncertainty of its continuous
    numbers (:mod:`.uncertainty`)."""
    sweep_dir, out = Path(sweep_dir), Path(out)
    study = read_study(sweep_dir, alone, progress, screens, ensemble)
    if grids:  # read before anything is drawn, as the other folders
        progress(f"the grid uncertainty, against {', '.join(Path(g).as_posix() for g in grids)}")
        study.uncertainty = sweep_uncertainty(sweep_dir, grids, study.width)
    sensitive, labels = sensitivity(study) if study.screens else ("", None)  # an ensemble short of a case: said first
    out.mkdir(parents=True, exist_ok=True)
    md = [header(study)]
    progress("orbit-class maps")
    md.append(class_section(study, out))
    md.append(outside_section(study.finished, study.shown, study.name, study.outside_beam, study.width))
    md.append(sensitive)
    name = study.name[study.shown[0]]
    measures = measures_by_case(study, study.shown[0])
    if measures:
        progress("the measures beside the counts")
        maps = measure_maps(measures, name, out, study.outside_beam)
        if study.uncertainty:
            maps.append(measures_against_phi(measures, study.uncertainty, name, out / "measures_against_phi.png",
                                             study.outside_beam))
        md.append(continuous_section(measures, maps, out, name, study.outside_beam, study.uncertainty))
    pairs = (neighbour_pairs(study.finished, study.archive, study.alone_rows, study.alone_archive, study.shown[0])
             if alone is not None else None)
    if study.paper:  # the paper's figures and claims, for a sweep of the paper's cases only
        md.extend(figure_sections(study, out))
        progress("against the paper")
        md.append(paper_comparison(study.finished, study.archive, study.shown, study.name, study.outside_beam,
                                   interaction_counts(pairs, study.outside_beam) if pairs else None))
    if alone is not None:
        progress(f"the neighbour's effect, against {alone}")
        map_path = neighbour_map(pairs, out / "neighbour_map.png", name, study.outside_beam) if pairs else None
        md.append(neighbour_section(pairs, map_path, out, name, Path(alone), study.outside_beam))
    md.append(ml_section(study, out, repeats, labels))
    report = out / "report.md"
    report.write_text("".join(md))
    progress(f"wrote {report}")
    return report


def header(study: Study) -> str:
    fils, shown, name = study.filaments, study.shown, study.name
    made = ("Made by `python -m tibm study` from the sweep folder's dataset.csv (one row per case and filament) and "
            "series.h5 (each finished case's analysis and its series at the output interval) alone: no case folder "
            "is read, and every number and figure below is computed from those two files. ")
    if study.paper:
        md = [f"# The paper's study, regenerated from `{study.sweep_dir.as_posix()}`\n\n", made,
              "The paper's values are quoted beside ours where it gives them.\n"]
    else:
        values = {k: sorted({float(r[k]) for r in study.finished if r.get(k) not in (None, "")}) for k in ("L", "G", "Kb", "mu")}
        t_end = study.t_end
        md = [f"# The study of `{study.sweep_dir.as_posix()}`\n\n", made,
              "Its cases are not among the paper's 144 (L, G, Kb) cases run as long as the paper's, so it is not "
              "compared with the paper's figures and claims.\n\nParameters of the finished cases: "
              + "; ".join(f"{k} = {', '.join(f'{v:g}' for v in vs)}" for k, vs in values.items() if vs)
              + (f"; the runs span t = 0 to {t_end:g}" if t_end is not None else "") + ".\n"]
    md.append(f"\nCases: {study.n_cases}, finished {study.n_finished}, failed or not run {study.n_cases - study.n_finished}.\n")
    if study.symmetric:
        md.append(f"\n{' and '.join(fils)} have the same class and tumble count in all {plural(study.n_finished, 'case')}, and "
                  f"their peak turning agrees to {100 * PEAK_TURNING_RTOL:g} % (or {PEAK_TURNING_ATOL_DEG:g} deg): in this "
                  "set-up they are images of each other under a half turn about the channel centre. They are shown "
                  f"once, as {name[shown[0]]}.\n")
    return "".join(md)


def class_section(study: Study, out: Path) -> str:
    """Figs. 3-4: the class maps, the counts per class and each class's phi range."""
    finished, fils, shown, name = study.finished, study.filaments, study.shown, study.name
    md = ["\n## Orbit classes over G, L and Kb" + (" (Figs. 3-4)" if study.paper else "") + "\n\n"]
    for p in class_maps([r for r in finished if r["filament"] in shown], out, name, study.outside_beam):
        md.append(md_image(p, out, f"orbit class of {name[p.stem.split('_')[-1]]}"))
    md.append("\n| filament | " + " | ".join(CLASSES) + " |\n|---|" + "---|" * len(CLASSES) + "\n")
    for f in shown:
        md.append(f"| {name[f]} | " + " | ".join(str(sum(1 for r in finished if r["filament"] == f and r["orbit_class"] == c))
                                             for c in CLASSES) + " |\n")
    by_case: dict[str, dict] = {}
    for r in finished:
        by_case.setdefault(r["case_id"], {})[r["filament"]] = r["orbit_class"]
    same = sum(1 for v in by_case.values() if len(set(v.values())) == 1)
    if not study.symmetric and len(fils) > 1:
        md.append(f"\n{' and '.join(fils)} have the same class in {same} of {plural(len(by_case), 'case')}.\n")
    md.append(f"\nphi range of each class ({name[shown[0]]}):\n\n| class | cases | phi min | phi max |\n|---|---|---|---|\n")
    for c in CLASSES:
        phis = [r["phi"] for r in finished if r["filament"] == shown[0] and r["orbit_class"] == c]
        if phis:
            md.append(f"| {c} | {len(phis)} | {min(phis):.3g} | {max(phis):.3g} |\n")
    return "".join(md)


def paper_figures(finished: list[dict]) -> tuple[list[tuple], dict]:
    """The paper's figures of picked cases: (title, folder, (L, G, Kb) picks, figure kinds), and a
    note for a figure whose cases this sweep lacks (Figs. 15-17 pick the stiffest c-shape and
    complex case at L = 0.3)."""
    figures = [
        ("Time at each inclination, near-rigid filaments (Fig. 7: L = 0.1, Kb = 1)", "fig07",
         [(0.1, g, 1.0) for g in (8, 16, 32)], ("time_at_angle",)),
        ("Time at each inclination, complex filaments (Fig. 8: L = 0.3, Kb = 1e-4)", "fig08",
         [(0.3, g, 1e-4) for g in (8, 16, 32)], ("time_at_angle",)),
        ("Inclination against time, G = 32, Kb = 0.05, three lengths (Figs. 9-10)", "fig09_10",
         [(L, 32, 0.05) for L in (0.1, 0.2, 0.3)], ("angle",)),
        ("Inclination against time, L = 0.1, Kb = 0.025, three shear rates (Figs. 11-12)", "fig11_12",
         [(0.1, g, 0.025) for g in (8, 16, 32)], ("angle",)),
        ("Deformation spectra at L = 0.3, Kb = 0.01 over G (Figs. 13-14)", "fig13_14",
         BAND_KEYS, ("spectra",)),
    ]
    notes = {}
    for g, fig in ((8, "15"), (16, "16"), (32, "17")):
        kbs = {c: first_of_class(finished, 0.3, g, c) for c in ("c-shape", "complex")}
        title = f"C-shape beside complex at G = {g}, L = 0.3 (Fig. {fig})"
        figures.append((title, f"fig{fig}", [(0.3, g, kb) for kb in kbs.values() if kb is not None], ("spectra",)))
        if None in kbs.values():
            notes[title] = (f"\nNo finished {' or '.join(c for c, kb in kbs.items() if kb is None)} case at L = 0.3, "
                            f"G = {g:g} in this sweep.\n")
    return figures, notes


def figure_sections(study: Study, out: Path) -> list[str]:
    """Figs. 7-17: each figure of picked cases drawn from series.h5, with the cases' tumbles."""
    finished, shown, name = study.finished, study.shown, study.name
    figures, notes = paper_figures(finished)
    md = []
    for title, folder, picks, kinds in figures:
        progress(f"figures: {title.split(' (')[0]}")
        md.append(f"\n## {title}\n\n")
        written, missing = figure_set(study.archive, finished, picks, out / folder)
        written = {Path(p).name for p in written}
        for kind in kinds:
            for f in shown:
                if f"{kind}_{f}.png" in written:
                    md.append(md_image(out / folder / f"{kind}_{f}.png", out, f"{kind} {name[f]}"))
        shown_outside = [k for k in picks if k not in missing and any(np.allclose(k, o) for o in study.outside_beam)]
        if shown_outside:
            md.append(f"\nOutside the beam model (its bending length below the width, no claim drawn): (L, G, Kb) = "
                      f"{cases(shown_outside)}.\n")
        absent = [k for k in missing if case_id(finished, *k) is None]
        unarchived = [k for k in missing if k not in absent]
        if absent:
            md.append("\nNo finished case in this sweep for (L, G, Kb) = " + cases(absent) + ".\n")
        md.append(notes.get(title, ""))
        if unarchived:
            md.append("\nFinished but without series in series.h5 (run the sweep again to archive them): (L, G, Kb) = "
                      + cases(unarchived) + ".\n")
        tumbles = [(r["L"], r["G"], r["Kb"], name[r["filament"]], r["tumbles"], r["orbit_class"]) for r in finished
                   if r["filament"] in shown and any(np.isclose(r["L"], a) and np.isclose(r["G"], b) and np.isclose(r["Kb"], c)
                                                     for a, b, c in picks)]
        if tumbles:
            md.append("\n| L | G | Kb | filament | tumbles | class |\n|---|---|---|---|---|---|\n")
            md.extend(f"| {a:g} | {b:g} | {kb_cell(a, b, c, study.outside_beam)} | {f} | {t} | {k} |\n"
                      for a, b, c, f, t, k in tumbles)
    md.append("\nThe paper counts 4, 2 and 1 rotations for F1 at L = 0.1, 0.2, 0.3 (G = 32, Kb = 0.05) over "
              "t = 2, and 4, 2, 1 for G = 32, 16, 8 at L = 0.1 (Kb = 0.025); our tumbles are half turns "
              "(passages through the vertical) over t = 3.\n")
    return md


def sensitivity(study: Study) -> tuple[str, dict | None]:
    """The sensitive-outcomes section and the ML stage's labels of the sensitive cases (their
    ensemble's majority class and its probability; None without an ensemble)."""
    sensitive, shared = ensemble.sensitive_cases(study.finished, study.screens)
    found = None
    if study.ensemble_rows is not None:
        found = {k: e for k, e in ensemble.ensembles(study.ensemble_rows).items() if k[0] in sensitive}
        ensemble.check_covered(sensitive, found, study.ensemble_dir.as_posix())
    shifts = {folder: ensemble.peak_turning_shift(study.finished, rows) for folder, rows in study.screens.items()}
    text = sensitivity_section(sensitive, shared, study.screen_settings, found, study.ensemble_dir, study.shown, study.name,
                               shifts, study.outside_beam)
    return text, (ensemble.majority_labels(found) if found else None)


def ml_section(study: Study, out: Path, repeats: int, labels: dict | None = None) -> str:
    """Table 2 and Figs. 19-21: the paper's protocol and the honest evaluation (:mod:`tibm.ml.report`);
    ``labels`` replace the single runs' classes of the sensitive cases (:func:`sensitivity`)."""
    from ..ml.data import DatasetError, load_dataset, write_labels
    from ..ml.report import run_ml

    finished, fils, name = study.finished, study.filaments, study.name
    md = ["\n## Predicting the orbit class" + (" (Table 2, Figs. 19-21)" if study.paper else "") + "\n\n"]
    try:
        datasets = load_dataset(study.sweep_dir / dataset.DATASET_FILE, drop_rare=True, labels=labels)
    except DatasetError as exc:
        md.append(f"The ML stage could not run on this dataset: {exc}\n")
        datasets = None
    if not datasets:
        return "".join(md)
    datasets = {f: d for f, d in datasets.items() if f in study.shown}
    progress(f"ML stage: the paper's protocol and the nested CV ({plural(repeats, 'repeat')}; the longest stage)")
    try:
        res = run_ml(datasets, out / "ml", repeats=repeats, same={f: fils if study.symmetric else [f] for f in datasets},
                     paper_values=study.paper)
    except ValueError as exc:  # scikit-learn's: a class with fewer members than a cross-validation's folds
        md.append(f"The ML stage could not run on this dataset: {exc} (a sweep of more cases per class would let it).\n")
        return "".join(md)
    if labels:
        relabelled = [(k, f, c, p) for (k, f), (c, p) in labels.items() if f in datasets]
        md.append(f"Labels: {plural(len(relabelled), 'row')} of the sensitive cases take their ensemble's majority "
                  "class (the others are single runs, class probability 1); their class probabilities, the "
                  f"column `class_probability` of `ml/labels.csv`, range {min(p for *_, p in relabelled):.2f}-"
                  f"{max(p for *_, p in relabelled):.2f}. The classifiers are fitted unweighted.\n\n")
        write_labels(datasets, out / "ml" / "labels.csv")
    md.append("Samples per class (classes with fewer than 2 samples would be left out): "
              + "; ".join(f"{name[f]}: " + ", ".join(f"{c} {n}" for c, n in cc.items()) for f, cc in res["class_counts"].items())
              + ".\n\n")
    def label(r):  # the class the ML stage was given
        return (labels or {}).get((ensemble.case_key(r), r["filament"]), (r["orbit_class"],))[0]

    dropped = {f: [c for c in CLASSES if c not in res["class_counts"][f] and
                   any(r["filament"] == f and label(r) == c for r in finished)] for f in datasets}
    if any(dropped.values()):
        md.append("Left out for having one sample: " + "; ".join(f"{name[f]}: {', '.join(cs)}" for f, cs in dropped.items() if cs)
                  + ".\n\n")
    md.append("Paper's protocol (pooled 10-fold stratified CV, seed 1, inputs L, Kb, G scaled to [0, 1])"
              + ("; ours with the paper's value in brackets:\n\n" if study.paper else ":\n\n"))
    md.append((out / "ml/table2.md").read_text())
    md.append("\n" + md_image(out / "ml/accuracy.png", out, "accuracy"))
    for f in sorted(datasets):
        md.append(md_image(out / f"ml/confusion_{f}.png", out, f"confusion {name[f]}"))
    md.append("\nHonest evaluation (nested CV: hyper-parameters, and in the first table the model and feature "
              f"set too, chosen inside each outer training fold; {plural(res['repeats'], 'repeat')}; "
              "95 % Wilson intervals):\n\n")
    md.append((out / "ml/honest.md").read_text())
    md.append(inside_model_accuracy(study, datasets, res, repeats))
    md.append(discussion(res, name, finished, study.shown, study.paper))
    return "".join(md)


def inside_model_accuracy(study: Study, datasets: dict, res: dict, repeats: int) -> str:
    """The honest estimate with the cases outside the beam model and without them (refitted on
    the others alone, the same protocol); empty where no case is outside."""
    from ..ml.report import selected_evaluation

    outside = {r["case_id"] for r in study.finished if (r["L"], r["G"], r["Kb"]) in study.outside_beam}
    if not outside:
        return ""
    progress(f"ML stage: the honest estimate without the {len(outside)} cases outside the beam model")
    try:
        inside = selected_evaluation({f: d.without(outside) for f, d in datasets.items()}, repeats=repeats)
    except ValueError as exc:  # too few cases of a class once they are left out
        return f"\nWithout the cases outside the beam model the ML stage could not run: {exc}\n"
    md = [f"\nThe honest estimate with the {plural(len(outside), 'case')} outside the beam model and without them "
          "(the same protocol, refitted on the others):\n\n| filament | with them | without them |\n|---|---|---|\n"]
    for f in sorted(datasets):
        a, b = res["selected"][f], inside[f]
        md.append(f"| {study.name[f]} | {a['accuracy']:.3f} [{a['accuracy_low']:.2f}, {a['accuracy_high']:.2f}] "
                  f"({a['n']} rows) | {b['accuracy']:.3f} [{b['accuracy_low']:.2f}, {b['accuracy_high']:.2f}] ({b['n']} rows) |\n")
    return "".join(md)


def build_interaction_report(sweep_dir: Path, out: Path, repeats: int = 2, models=None) -> Path:
    """report.md for a sweep over arrangements of the pair: F1 against F2 by arrangement, and
    whether knowing the arrangement improves the honest prediction of each filament's class."""
    from ..ml.interaction import MODEL_FILE, compare_inputs, comparison_markdown, save_models

    sweep_dir, out = Path(sweep_dir), Path(out)
    rows = read_rows(sweep_dir)
    out.mkdir(parents=True, exist_ok=True)
    finished = [r for r in rows if r["status"] == "finished"]
    progress(f"{sweep_dir}: reading dataset.csv and series.h5")
    archive = read_sweep_archive(sweep_dir, finished)
    n_cases, n_done = len({r["case_id"] for r in rows}), len({r["case_id"] for r in finished})
    md = [f"# F1 and F2 over the arrangements of `{sweep_dir.as_posix()}`\n\n",
          "Made by `python -m tibm study` from the sweep folder's dataset.csv and series.h5 alone; every number "
          "below is computed from those two files.\n",
          f"\nCases: {n_cases}, finished {n_done}, failed or not run {n_cases - n_done}.\n"]
    progress("F1 against F2 by arrangement")
    md.append(arrangement_section(finished, archive))
    progress(f"ML: the honest protocol with and without the arrangement ({plural(repeats, 'repeat')})")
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
    progress(f"wrote {report}")
    return report
