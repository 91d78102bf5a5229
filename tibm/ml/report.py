"""The ML stage end to end: Table 2, the honest evaluation, Figs. 19-21 and the saved model.

``run_ml(datasets, out)`` writes into ``out``:

* ``table2.md`` / ``table2.csv``: the paper's protocol on the paper's inputs (L, Kb, G), one
  table per filament with the models as rows, ours beside the paper's numbers; KNN as the paper
  reports it (the best of k = 1, 2, 3 on the test folds);
* ``honest.md`` / ``honest.csv``: the honest estimate (the model and feature set chosen inside
  each outer training fold too, :func:`tibm.ml.evaluate.evaluate_selected`) and, beside it,
  nested, repeated CV for every model and feature set (raw, log phi, raw + log phi), with
  Wilson intervals, balanced accuracy and macro F1;
* ``accuracy.png`` (Fig. 19), ``confusion_F1.png`` and ``confusion_F2.png`` (Figs. 20-21, the
  paper's KNN);
* ``model.joblib``: per filament the best model of the honest evaluation, refitted on all rows,
  with its feature set (``python -m tibm predict`` reads it); ``results.json``: every number.
"""

from __future__ import annotations

import csv
import io
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import joblib  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..analysis.orbits import CLASSES  # noqa: E402
from .data import FEATURE_SETS, Dataset  # noqa: E402
from .evaluate import evaluate_paper, evaluate_selected, nested_runs, one_blas_thread, summarise_runs  # noqa: E402
from .models import HONEST_MODELS, PAPER_MODELS, honest_search, paper_pipeline, ranking, refit  # noqa: E402

METRICS = ("accuracy", "precision", "recall", "f1", "roc_area")
# Table 2 of the paper (docs/ml.md): model -> filament -> metric
PAPER_TABLE2 = {
    "NB": {"F1": (0.583, 0.640, 0.583, 0.545, 0.844), "F2": (0.479, 0.511, 0.479, 0.433, 0.763)},
    "SVM": {"F1": (0.465, 0.560, 0.465, 0.475, 0.619), "F2": (0.431, 0.398, 0.431, 0.354, 0.567)},
    "ANN": {"F1": (0.701, 0.700, 0.701, 0.678, 0.895), "F2": (0.597, 0.601, 0.597, 0.596, 0.802)},
    "KNN": {"F1": (0.861, 0.864, 0.861, 0.859, 0.915), "F2": (0.889, 0.878, 0.875, 0.875, 0.929)},
    "DT": {"F1": (0.819, 0.819, 0.819, 0.818, 0.903), "F2": (0.757, 0.754, 0.757, 0.755, 0.866)},
}
TABLE2_MODELS = ("NB", "SVM", "ANN", "KNN", "DT")
MODEL_FILE = "model.joblib"


def _paper_rows(data: Dataset) -> dict:
    X = data.features("raw")
    n_classes = data.present.size
    rows, confusions = {}, {}
    for name in PAPER_MODELS:
        rows[name], confusions[name] = evaluate_paper(paper_pipeline(name, X.shape[1], n_classes), X, data.y)
    best_k = max((n for n in PAPER_MODELS if n.startswith("KNN")), key=lambda n: rows[n]["accuracy"])
    rows["KNN"] = {**rows[best_k], "chosen": best_k}
    confusions["KNN"] = confusions[best_k]
    return {"rows": rows, "confusion": {k: v.tolist() for k, v in confusions.items()},
            "classes": [CLASSES[c] for c in data.present]}


@one_blas_thread
def _honest_runs(data: Dataset, kind: str, name: str, repeats: int) -> tuple[str, str, str, list[dict]]:
    X = data.features(kind)
    return data.filament, kind, name, nested_runs(honest_search(name, X.shape[1], data.present.size), X, data.y, repeats)


def _fmt(v) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def _table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_fmt(v) for v in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def _csv(header: list[str], rows: list[list]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows([[_fmt(v) for v in r] for r in rows])
    return buf.getvalue()


def table2(paper_f: dict, filaments: list[str]) -> tuple[list[str], list[list]]:
    """Table 2 for one dataset: rows the models, columns the metrics, each cell ours with the
    paper's value for ``filaments`` in brackets (both of the paper's where F1 and F2 are one;
    none where ``filaments`` is empty: a dataset that is not the paper's study)."""
    header = ["model"] + [m.replace("_", " ") for m in METRICS] + ["balanced accuracy", "accuracy 95 % interval"]
    rows = []
    for m in TABLE2_MODELS:
        r = paper_f["rows"][m]
        name = m + (f" ({r['chosen'].split()[-1]})" if m == "KNN" else "")
        cells = []
        for i, metric in enumerate(METRICS):
            ref = " / ".join(f"{PAPER_TABLE2[m][f][i]:.3f}" for f in filaments if f in PAPER_TABLE2[m])
            cells.append(f"{r[metric]:.3f} ({ref})" if ref else f"{r[metric]:.3f}")
        rows.append([name, *cells, r["balanced_accuracy"], f"[{r['accuracy_low']:.2f}, {r['accuracy_high']:.2f}]"])
    return header, rows


def accuracy_figure(paper: dict, path: Path, paper_values: bool = True) -> Path:
    """Fig. 19: accuracy per model and filament (ours with Wilson intervals, the paper's hatched
    beside them where ``paper_values``)."""
    fils = sorted(paper)
    fig, ax = plt.subplots(figsize=(7, 3.4))
    bars = 2 if paper_values else 1
    width = 0.8 / (bars * len(fils))
    x = np.arange(len(TABLE2_MODELS))
    colours = ("black", "tab:green", "tab:blue", "tab:red")
    for j, f in enumerate(fils):
        acc = [paper[f]["rows"][m]["accuracy"] for m in TABLE2_MODELS]
        err = [[a - paper[f]["rows"][m]["accuracy_low"] for a, m in zip(acc, TABLE2_MODELS)],
               [paper[f]["rows"][m]["accuracy_high"] - a for a, m in zip(acc, TABLE2_MODELS)]]
        ax.bar(x + (bars * j) * width, acc, width, yerr=err, color=colours[j % 4], capsize=2,
               label=f"{f} ours" if paper_values else f)
        if paper_values:
            ref = [PAPER_TABLE2[m][f][0] if f in PAPER_TABLE2[m] else np.nan for m in TABLE2_MODELS]
            ax.bar(x + (2 * j + 1) * width, ref, width, color="white", edgecolor=colours[j % 4], hatch="//",
                   label=f"{f} paper")
    ax.set_xticks(x + width * ((bars * len(fils) - 1) / 2))
    ax.set_xticklabels(TABLE2_MODELS)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("accuracy (10-fold CV)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def confusion_figure(paper_f: dict, filament: str, path: Path) -> Path:
    """Figs. 20-21: the confusion matrix of the paper's KNN for one filament."""
    cm = np.asarray(paper_f["confusion"]["KNN"])
    names = paper_f["classes"]
    fig, ax = plt.subplots(figsize=(3.8, 3.4))
    ax.imshow(cm, cmap="Blues")
    for i in range(cm.shape[0]):
        for j in range(cm.shape[1]):
            ax.text(j, i, str(cm[i, j]), ha="center", va="center", color="white" if cm[i, j] > cm.max() / 2 else "black")
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(names, fontsize=7)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    ax.set_title(f"{filament}: {paper_f['rows']['KNN']['chosen']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def fit_best(data: Dataset, honest: list[dict]) -> dict:
    """The best honest model (:func:`~tibm.ml.models.ranking`) refitted on all of one filament's rows."""
    best = max((r for r in honest if r["filament"] == data.filament), key=ranking)
    fitted, params = refit(best["model"], data.features(best["features"]), data.y)
    # what it was trained on: predict refuses to extrapolate beyond these without --extrapolate
    ranges = {k: [float(np.min(v)), float(np.max(v))]
              for k, v in (("L", data.L), ("Kb", data.Kb), ("G", data.G), ("phi", data.phi))}
    return {"estimator": fitted, "features": best["features"], "model": best["model"], "params": params,
            "cv_accuracy": best["accuracy"], "classes": [CLASSES[c] for c in fitted.classes_], "ranges": ranges}


def _honest_fits(datasets: dict[str, Dataset], repeats: int, jobs: int, models) -> list[tuple]:
    """Nested, repeated CV of every model of ``models`` on every feature set, per dataset:
    (filament, feature set, model, the runs) each."""
    tasks = [(d, kind, name) for d in datasets.values() for kind in FEATURE_SETS for name in models]
    return joblib.Parallel(n_jobs=jobs)(joblib.delayed(_honest_runs)(d, k, n, repeats) for d, k, n in tasks)


def _selected(datasets: dict[str, Dataset], fits: list[tuple]) -> dict[str, dict]:
    """Per dataset, the honest estimate with the configuration chosen inside each outer training
    fold (:func:`~tibm.ml.evaluate.evaluate_selected`) and how often each was chosen."""
    selected = {}
    for f, d in datasets.items():
        sel = evaluate_selected({f"{n} on {k}": runs for g, k, n, runs in fits if g == f}, d.y)
        picks = [p for rep in sel.pop("chosen") for p in rep]
        sel["chosen"] = {c: picks.count(c) for c in sorted(set(picks), key=lambda c: (-picks.count(c), c))}
        selected[f] = sel
    return selected


@one_blas_thread
def selected_evaluation(datasets: dict[str, Dataset], repeats: int = 2, jobs: int = -1, models=HONEST_MODELS) -> dict:
    """The honest estimate alone (model and feature set chosen inside each outer training fold),
    per dataset: what the study quotes for a subset of the rows (the cases inside the beam model)."""
    return _selected(datasets, _honest_fits(datasets, repeats, jobs, models))


@one_blas_thread
def run_ml(datasets: dict[str, Dataset], out, repeats: int = 2, jobs: int = -1,
           same: dict[str, list[str]] | None = None, models=HONEST_MODELS, paper_values: bool = True) -> dict:
    """Everything in the module docstring; returns results.json's content.

    ``models``: the honest protocol's models (of HONEST_MODELS) to evaluate and choose among.

    ``same``: dataset name -> the filaments it stands for (default: itself), for datasets that
    are one for several filaments (F1 and F2 of a symmetric set-up): the paper's numbers of all
    of them are quoted beside it, where ``paper_values`` (False for a dataset that is not the paper's
    study: its Table 2 and Fig. 19 show ours alone)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    same = same or {f: [f] for f in datasets}
    start = time.perf_counter()
    paper = {f: _paper_rows(d) for f, d in datasets.items()}
    fits = _honest_fits(datasets, repeats, jobs, models)
    honest = [{"filament": f, "features": k, "model": n, **summarise_runs(runs, datasets[f].y)} for f, k, n, runs in fits]
    selected = _selected(datasets, fits)
    md, csv_rows = [], []
    for f in sorted(paper):
        header, rows = table2(paper[f], same[f] if paper_values else [])
        key = f" (paper: {' / '.join(same[f])} in brackets)" if paper_values else ""
        md.append(f"{' = '.join(same[f])}{key}\n\n" + _table(header, rows))
        csv_rows += [[" = ".join(same[f]), *r] for r in rows]
    (out / "table2.md").write_text("\n".join(md))
    (out / "table2.csv").write_text(_csv(["filament", *header], csv_rows))
    hcols = ["filament", "features", "model", "accuracy", "accuracy_low", "accuracy_high", "accuracy_std",
             "precision", "recall", "f1", "roc_area", "balanced_accuracy", "macro_f1"]
    scols = ["filament", "accuracy", "accuracy_low", "accuracy_high", "accuracy_std", "balanced_accuracy", "macro_f1",
             "chosen in the outer folds (of 10 x repeats)"]
    srows = [[" = ".join(same[f]), *(selected[f][c] for c in scols[1:-1]),
              ", ".join(f"{c} {n}" for c, n in selected[f]["chosen"].items())] for f in sorted(selected)]
    hrows = [[" = ".join(same[r["filament"]]), *(r[c] for c in hcols[1:])] for r in honest]
    (out / "honest.md").write_text(
        "Model and feature set chosen inside each outer training fold (the estimate to quote):\n\n"
        + _table(scols, srows) + "\nEach configuration on its own (the best of these is optimistic: "
        "it was picked on the same folds):\n\n" + _table(hcols, hrows))
    (out / "honest.csv").write_text(_csv(hcols, hrows))
    figures = [accuracy_figure(paper, out / "accuracy.png", paper_values)]
    figures += [confusion_figure(paper[f], f, out / f"confusion_{f}.png") for f in sorted(paper)]
    models = {f: fit_best(d, honest) for f, d in datasets.items()}
    joblib.dump({"models": models, "classes": list(CLASSES), "stands_for": same}, out / MODEL_FILE)
    results = {"samples": {f: int(d.y.size) for f, d in datasets.items()},
               "class_counts": {f: {CLASSES[c]: int(n) for c, n in zip(*np.unique(d.y, return_counts=True))}
                                for f, d in datasets.items()},
               "paper_protocol": paper, "honest": honest, "selected": selected, "repeats": repeats,
               "stands_for": same,
               "saved_models": {f: {k: v for k, v in m.items() if k not in ("estimator", "ranges")}
                                for f, m in models.items()}}
    # results.json holds what the data give, not the wall time, so that a report rebuilt from the
    # same sweep is the same file
    (out / "results.json").write_text(json.dumps(results, indent=2, default=str) + "\n")
    return {**results, "wall_s": time.perf_counter() - start}
