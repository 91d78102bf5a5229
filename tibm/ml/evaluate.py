"""Cross-validated metrics, as the paper's Table 2 computes them and as they should be.

Paper protocol (Weka's, ml-protocol.md): 10-fold stratified CV shuffled with seed 1; the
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
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.stats import binomtest
from sklearn.base import clone
from sklearn.metrics import (balanced_accuracy_score, confusion_matrix, f1_score, precision_recall_fscore_support,
                             roc_auc_score)
from sklearn.model_selection import StratifiedKFold

PAPER_SEED = 1
FOLDS = 10


def wilson_interval(correct: int, n: int) -> tuple[float, float]:
    ci = binomtest(int(correct), int(n)).proportion_ci(confidence_level=0.95, method="wilson")
    return float(ci.low), float(ci.high)


def pooled_predictions(estimator, X, y, seed: int = PAPER_SEED, folds: int = FOLDS):
    """(predicted labels, class scores (n, classes present in y)) pooled over a stratified k-fold
    CV; one fit per fold serves both (a class missing from a training fold scores 0)."""
    classes = np.unique(y)
    folds = min(folds, int(np.bincount(y).max()))
    cv = StratifiedKFold(folds, shuffle=True, random_state=seed)
    y_pred = np.empty_like(y)
    proba = np.zeros((y.size, classes.size))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # classes smaller than the folds; convergence chatter
        for train, test in cv.split(X, y):
            model = clone(estimator).fit(X[train], y[train])
            y_pred[test] = model.predict(X[test])
            proba[np.ix_(test, np.searchsorted(classes, model.classes_))] = model.predict_proba(X[test])
    return y_pred, proba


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


def evaluate_nested(search, X, y, repeats: int = 3) -> dict:
    """The honest protocol: nested CV (``search`` tunes inside each training fold), repeated with
    ``repeats`` shuffles; means, the spread of the accuracy and Wilson's interval at n."""
    runs = [metrics(y, *pooled_predictions(search, X, y, seed=100 + r)) for r in range(repeats)]
    out = {k: float(np.mean([m[k] for m in runs])) for k in runs[0] if k not in ("n", "correct")}
    out["n"] = int(y.size)
    out["accuracy_std"] = float(np.std([m["accuracy"] for m in runs]))
    out["accuracy_low"], out["accuracy_high"] = wilson_interval(round(out["accuracy"] * y.size), y.size)
    out["repeats"] = repeats
    return out
