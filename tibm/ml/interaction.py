"""Does knowing the arrangement of the pair help predict a filament's orbit class?

A sweep over arrangements (``scenes/arrangement_sweep.yaml``) writes, beside (L, Kb, G), each
row's arrangement (dataset.csv's ARRANGEMENT_COLUMNS: the other midpoint's separation D and
offset, the initial angles, the other filament's L and Kb). Per filament, the honest protocol
(:func:`tibm.ml.evaluate.evaluate_selected`: the model chosen inside each outer training fold
among HONEST_MODELS, its hyper-parameters by the inner CV) is run twice on the same folds: on
(L, Kb, G) alone and on (L, Kb, G) with the arrangement inputs that vary in the dataset (a
column equal to an input in every row, such as L_other in a sweep of equal filaments, adds
nothing and is left out). The two pooled predictions of the first repeat are compared by an
exact McNemar test: b rows right only without the arrangement, c rows right only with it,
p = the two-sided binomial probability of so uneven a split of b + c.

Per filament the configuration with the best mean accuracy on the arrangement inputs is then
refitted on all rows and saved (``arrangement_model.joblib``, :func:`save_models`) with what it
was trained on: its inputs and their ranges, and for each arrangement column that is not an
input, the value it had in every row or the input it equalled (``python -m tibm predict``
refuses an arrangement outside those).

scikit-learn only (no Taichi).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import joblib
from scipy.stats import binomtest

from ..analysis.dataset import ARRANGEMENT_COLUMNS, read_rows
from ..analysis.orbits import CLASSES
from .evaluate import evaluate_selected, nested_runs, one_blas_thread, selected_predictions, summarise_runs
from .models import HONEST_MODELS, honest_search, ranking, refit

BASE_INPUTS = ("L", "Kb", "G")
MODEL_FILE = "arrangement_model.joblib"


def arrangement_inputs(path: Path) -> dict[str, dict]:
    """Per filament of dataset.csv's finished rows: the base inputs, the varying arrangement
    inputs, the labels (codes into CLASSES) and what the other arrangement columns were fixed
    to (``fixed``: column -> ``{"value": v}`` or ``{"equals": input}``). Empty if no
    arrangement column varies."""
    rows = read_rows(path, finished=True)
    if not rows or any(k not in rows[0] for k in ("filament", "orbit_class", *BASE_INPUTS)):
        return {}  # not a dataset this comparison can read (load_dataset says why)
    out = {}
    for fil in sorted({r["filament"] for r in rows}):
        sub = [r for r in rows if r["filament"] == fil and r.get("orbit_class") in CLASSES]
        if not sub:
            continue
        base = np.array([[float(r[k]) for k in BASE_INPUTS] for r in sub])
        extra, names, fixed = [], [], {}
        for col in ARRANGEMENT_COLUMNS:
            if not all(r.get(col) not in (None, "") for r in sub):
                continue
            v = np.array([float(r[col]) for r in sub])
            same = [BASE_INPUTS[j] for j in range(base.shape[1]) if np.allclose(v, base[:, j])]
            if same:
                fixed[col] = {"equals": same[0]}
            elif np.ptp(v) == 0:
                fixed[col] = {"value": float(v[0])}
            else:
                extra.append(v)
                names.append(col)
        if names:
            X = np.column_stack([base, *extra])
            out[fil] = {"base": base, "with": X, "inputs": names, "fixed": fixed,
                        "ranges": {k: [float(X[:, j].min()), float(X[:, j].max())]
                                   for j, k in enumerate((*BASE_INPUTS, *names))},
                        "y": np.array([CLASSES.index(r["orbit_class"]) for r in sub])}
    return out


def _selected(X, y, repeats: int, models) -> tuple[dict, dict]:
    n_classes = np.unique(y).size
    configs = {name: nested_runs(honest_search(name, X.shape[1], n_classes), X, y, repeats) for name in models}
    sel = evaluate_selected(configs, y)
    return sel, configs


def _fit_best(d: dict, configs: dict[str, list[dict]]) -> dict:
    """The best configuration on the arrangement inputs (:func:`~tibm.ml.models.ranking`),
    refitted on all of the filament's rows, with what predict must know of its training data."""
    scores = {name: summarise_runs(runs, d["y"]) for name, runs in configs.items()}
    best = max(sorted(scores), key=lambda n: ranking(scores[n]))
    fitted, params = refit(best, d["with"], d["y"])
    return {"estimator": fitted, "model": best, "params": params, "inputs": [*BASE_INPUTS, *d["inputs"]],
            "fixed": d["fixed"], "ranges": d["ranges"], "cv_accuracy": scores[best]["accuracy"],
            "classes": [CLASSES[c] for c in fitted.classes_]}


@one_blas_thread
def compare_inputs(path: Path, repeats: int = 2, models=HONEST_MODELS) -> dict[str, dict]:
    """Per filament: the honest, model-selected accuracy on (L, Kb, G) and with the arrangement,
    the McNemar comparison of the two on the first repeat's folds (``models``: those chosen
    among), and under ``saved`` the best model on the arrangement inputs refitted on all rows
    (:func:`save_models` writes it; :func:`comparison_json` leaves the estimator out)."""
    results = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for fil, d in arrangement_inputs(path).items():
            y = d["y"]
            if np.bincount(y).max() < 2 or np.unique(y).size < 2:
                continue
            base, base_runs = _selected(d["base"], y, repeats, models)
            withs, with_runs = _selected(d["with"], y, repeats, models)
            pred_base = selected_predictions(base_runs, y, 0)[0]  # the first repeat, as evaluate_selected pooled it
            pred_with = selected_predictions(with_runs, y, 0)[0]
            b = int(np.sum((pred_base == y) & (pred_with != y)))
            c = int(np.sum((pred_base != y) & (pred_with == y)))
            p = float(binomtest(min(b, c), b + c, 0.5).pvalue) if b + c else 1.0
            results[fil] = {"n": int(y.size), "inputs": d["inputs"],
                            "base": {k: base[k] for k in ("accuracy", "accuracy_low", "accuracy_high", "macro_f1")},
                            "with": {k: withs[k] for k in ("accuracy", "accuracy_low", "accuracy_high", "macro_f1")},
                            "mcnemar": {"only_base_right": b, "only_with_right": c, "p": p},
                            "saved": _fit_best(d, with_runs)}
    return results


def comparison_json(results: dict[str, dict]) -> str:
    """The comparison as JSON, the saved models described without their estimators."""
    plain = {f: {**r, "saved": {k: v for k, v in r["saved"].items() if k != "estimator"}} for f, r in results.items()}
    return json.dumps(plain, indent=2) + "\n"


def save_models(results: dict[str, dict], path: Path) -> Path:
    """The per-filament models on the arrangement inputs, as ``python -m tibm predict --model`` reads them."""
    joblib.dump({"models": {f: r["saved"] for f, r in results.items()}, "classes": list(CLASSES)}, path)
    return path


def comparison_markdown(results: dict[str, dict]) -> str:
    """The comparison as a markdown table with a sentence per filament."""
    if not results:
        return "No arrangement input varies in this dataset: nothing to compare.\n"
    md = ["| filament | rows | arrangement inputs | accuracy on (L, Kb, G) | with the arrangement | "
          "right only without / only with | McNemar p |\n|---|---|---|---|---|---|---|\n"]
    for f, r in results.items():
        b, w, m = r["base"], r["with"], r["mcnemar"]
        md.append(f"| {f} | {r['n']} | {', '.join(r['inputs'])} | {b['accuracy']:.3f} [{b['accuracy_low']:.2f}, "
                  f"{b['accuracy_high']:.2f}] | {w['accuracy']:.3f} [{w['accuracy_low']:.2f}, {w['accuracy_high']:.2f}] | "
                  f"{m['only_base_right']} / {m['only_with_right']} | {m['p']:.3g} |\n")
    md.append("\n")
    for f, r in results.items():
        d = r["with"]["accuracy"] - r["base"]["accuracy"]
        verdict = ("improves the prediction" if d > 0 and r["mcnemar"]["p"] < 0.05 else
                   "worsens the prediction" if d < 0 and r["mcnemar"]["p"] < 0.05 else
                   "does not measurably change the prediction")
        md.append(f"* {f}: knowing the arrangement {verdict} ({d:+.3f} in accuracy, McNemar p = {r['mcnemar']['p']:.3g}).\n")
    return "".join(md)
