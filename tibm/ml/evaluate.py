"""Cross-validated metrics, as the paper's Table 2 computes them and as they should be.

Paper protocol (Weka's, docs/ml.md): 10-fold stratified CV shuffled with seed 1; the
predictions of all folds are pooled into one evaluation:

* accuracy = correct / n;
* per class c: precision_c = TP_c / predicted as c (0 if never predicted), recall_c = TP_c / n_c,
  F_c = 2 P R / (P + R); ROC area_c = AUC of c against the rest over the pooled scores;
* "weighted" = sum_c metric_c n_c / n (so weighted recall = accuracy, a check we test);
* the 95 % Wilson interval of the accuracy, (p + z^2/2n +- z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n);
* beside them balanced accuracy (mean recall over classes) and macro F1.

The paper chose KNN's k by these test-fold numbers, which flatters it. Honest protocol: every
hyper-parameter is chosen by an inner CV on the training folds only (GridSearchCV inside
cross_val_predict: nested CV), and the outer 10-fold CV is repeated with ``repeats`` different
shuffles; the metrics are their means (with the spread) and the interval is Wilson's at n.
Reporting the best of several configurations scored on the same folds is optimistic again, so
:func:`evaluate_selected` also chooses the configuration inside each outer training fold (by the
inner-CV score) and scores only the chosen one on the test rows: the estimate to quote.
"""

from __future__ import annotations

import functools
import warnings

import numpy as np
import threadpoolctl
from scipy.stats import binomtest
from sklearn.base import clone
from sklearn.metrics import (balanced_accuracy_score, confusion_matrix, f1_score, precision_recall_fscore_support,
                             roc_auc_score)
from sklearn.model_selection import StratifiedKFold

PAPER_SEED = 1
FOLDS = 10


def one_blas_thread(fn):
    """Run ``fn`` with one BLAS thread. The models here are small: BLAS threads only wait on
    each other, and beside other busy processes (joblib's workers, a simulation) they spin, which
    made the nested CV several times slower (docs/performance.md, "What the code's choices rest
    on")."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with threadpoolctl.threadpool_limits(limits=1, user_api="blas"):
            return fn(*args, **kwargs)
    return wrapper


def wilson_interval(correct: int, n: int) -> tuple[float, float]:
    ci = binomtest(int(correct), int(n)).proportion_ci(confidence_level=0.95, method="wilson")
    return float(ci.low), float(ci.high)


def pooled_predictions(estimator, X, y, seed: int = PAPER_SEED, folds: int = FOLDS):
    """(predicted labels, class scores (n, classes present in y)) pooled over a stratified k-fold
    CV; one fit per fold serves both (a class missing from a training fold scores 0)."""
    y_pred, proba, _ = fold_predictions(estimator, X, y, seed, folds)
    return y_pred, proba


def outer_folds(y, seed: int, folds: int = FOLDS) -> list[tuple[np.ndarray, np.ndarray]]:
    """The stratified k-fold split of the rows (it depends on y and the seed only, so every model
    and feature set of one filament sees the same folds)."""
    folds = min(folds, int(np.bincount(y).max()))
    with warnings.catch_warnings():  # a class with fewer rows than folds is simply absent from some test folds
        warnings.simplefilter("ignore", UserWarning)
        return list(StratifiedKFold(folds, shuffle=True, random_state=seed).split(np.zeros(y.size), y))


def fold_predictions(estimator, X, y, seed: int = PAPER_SEED, folds: int = FOLDS):
    """pooled_predictions and, per fold, the fitted estimator's ``best_score_`` (its inner-CV score
    on the training rows; nan for an estimator without a search)."""
    classes = np.unique(y)
    y_pred = np.empty_like(y)
    proba = np.zeros((y.size, classes.size))
    inner = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # classes smaller than the folds; convergence chatter
        for train, test in outer_folds(y, seed, folds):
            model = clone(estimator).fit(X[train], y[train])
            y_pred[test] = model.predict(X[test])
            proba[np.ix_(test, np.searchsorted(classes, model.classes_))] = model.predict_proba(X[test])
            inner.append(float(getattr(model, "best_score_", np.nan)))
    return y_pred, proba, np.array(inner)


def metrics(y, y_pred, proba) -> dict:
    """Table 2's metrics (weighted over the true class counts) and the honest extras."""
    labels = np.unique(y)
    n = int(y.size)
    correct = int(np.sum(y == y_pred))
    p, r, f, _ = precision_recall_fscore_support(y, y_pred, labels=labels, average="weighted", zero_division=0)
    if labels.size == 2:
        roc = roc_auc_score(y == labels[1], proba[:, 1])
    else:
        roc = roc_auc_score(y, proba, multi_class="ovr", average="weighted", labels=labels)
    low, high = wilson_interval(correct, n)
    return {"n": n, "correct": correct, "accuracy": correct / n, "accuracy_low": low, "accuracy_high": high,
            "precision": float(p), "recall": float(r), "f1": float(f), "roc_area": float(roc),
            "balanced_accuracy": float(balanced_accuracy_score(y, y_pred)),
            "macro_f1": float(f1_score(y, y_pred, labels=labels, average="macro", zero_division=0))}


def evaluate_paper(estimator, X, y) -> tuple[dict, np.ndarray]:
    """The paper's protocol: metrics and the confusion matrix (rows true, columns predicted, over
    the classes present in y)."""
    y_pred, proba = pooled_predictions(estimator, X, y)
    return metrics(y, y_pred, proba), confusion_matrix(y, y_pred, labels=np.unique(y))


def nested_runs(search, X, y, repeats: int = 3) -> list[dict]:
    """The honest protocol's fits: per repeat (outer shuffle seed 100 + r) the pooled test-fold
    predictions, class scores and each fold's inner-CV score."""
    runs = []
    for r in range(repeats):
        y_pred, proba, inner = fold_predictions(search, X, y, seed=100 + r)
        runs.append({"seed": 100 + r, "y_pred": y_pred, "proba": proba, "inner": inner})
    return runs


def summarise_runs(runs: list[dict], y) -> dict:
    """Means over the repeats, the spread of the accuracy and Wilson's interval at n."""
    per = [metrics(y, r["y_pred"], r["proba"]) for r in runs]
    out = {k: float(np.mean([m[k] for m in per])) for k in per[0] if k not in ("n", "correct")}
    out["n"] = int(y.size)
    out["accuracy_std"] = float(np.std([m["accuracy"] for m in per]))
    out["accuracy_low"], out["accuracy_high"] = wilson_interval(round(out["accuracy"] * y.size), y.size)
    out["repeats"] = len(runs)
    return out


def evaluate_nested(search, X, y, repeats: int = 3) -> dict:
    """The honest protocol: nested CV (``search`` tunes inside each training fold), repeated with
    ``repeats`` shuffles; means, the spread of the accuracy and Wilson's interval at n."""
    return summarise_runs(nested_runs(search, X, y, repeats), y)


def evaluate_selected(configs: dict[str, list[dict]], y) -> dict:
    """The honest estimate of choosing the configuration too: in each outer training fold the
    configuration (model and feature set) with the best inner-CV score is chosen, and only its
    predictions on that fold's test rows count. ``configs``: name -> :func:`nested_runs` output,
    all with the same repeats (hence the same folds). Returns the metrics and, per repeat, the
    configuration chosen in each fold."""
    runs, chosen = [], []
    for r in range(len(next(iter(configs.values())))):
        y_pred, proba, picks = selected_predictions(configs, y, r)
        runs.append({"y_pred": y_pred, "proba": proba})
        chosen.append(picks)
    return {**summarise_runs(runs, y), "chosen": chosen}


def selected_predictions(configs: dict[str, list[dict]], y, r: int) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Repeat r of :func:`evaluate_selected`: the pooled test-fold predictions and class scores
    of the configuration chosen in each outer training fold, and the choices."""
    names = sorted(configs)
    y_pred = np.empty_like(y)
    proba = np.zeros_like(configs[names[0]][r]["proba"])
    picks = []
    for i, (_, test) in enumerate(outer_folds(y, configs[names[0]][r]["seed"])):
        best = max(names, key=lambda n: (configs[n][r]["inner"][i], n))  # ties: a fixed order
        y_pred[test] = configs[best][r]["y_pred"][test]
        proba[test] = configs[best][r]["proba"][test]
        picks.append(best)
    return y_pred, proba, picks
