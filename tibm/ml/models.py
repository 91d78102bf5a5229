"""The classifiers as scikit-learn Pipelines: the paper's five with Weka's defaults, their
hyper-parameter grids for nested cross-validation, and gradient boosting beyond the paper.

Weka -> scikit-learn (docs/ml.md): NaiveBayes = GaussianNB; SMO = linear SVC, C = 1;
IBk = KNeighborsClassifier(k); J48 = entropy tree, >= 2 samples a leaf; MultilayerPerceptron =
one logistic hidden layer of (inputs + classes) / 2 units, SGD with learning rate 0.3 and
momentum 0.2, 500 epochs (mini-batches of 32 rather than Weka's single samples, for time), inputs
scaled to [-1, 1]. Every other pipeline scales to [0, 1]; the
scaler is fitted inside each training fold.

SVC's ``probability=True`` is deprecated (scikit-learn 1.9); ``SoftmaxSVC`` gives the ROC its
scores as a softmax of the one-vs-rest decision values instead (the ROC area depends only on their
order per class).
"""

from __future__ import annotations

import warnings

import numpy as np
from sklearn.ensemble import GradientBoostingClassifier
from sklearn.model_selection import GridSearchCV, StratifiedKFold
from sklearn.naive_bayes import GaussianNB
from sklearn.neighbors import KNeighborsClassifier
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import MinMaxScaler
from sklearn.svm import SVC
from sklearn.tree import DecisionTreeClassifier

PAPER_MODELS = ("NB", "SVM", "ANN", "KNN k=1", "KNN k=2", "KNN k=3", "DT")
HONEST_MODELS = ("NB", "SVM", "ANN", "KNN", "DT", "GB")
SEED = 0


class SoftmaxSVC(SVC):
    """SVC whose predict_proba is the softmax of its one-vs-rest decision function."""

    def predict_proba(self, X):
        d = self.decision_function(X)
        if d.ndim == 1:  # two classes
            d = np.column_stack([-d, d])
        e = np.exp(d - d.max(axis=1, keepdims=True))
        return e / e.sum(axis=1, keepdims=True)


def _scaled(model, low=0.0) -> Pipeline:
    return Pipeline([("scale", MinMaxScaler((low, 1.0))), ("model", model)])


def paper_pipeline(name: str, n_features: int, n_classes: int) -> Pipeline:
    """One of PAPER_MODELS with Weka's default settings."""
    if name == "NB":
        return _scaled(GaussianNB())
    if name == "SVM":
        return _scaled(SoftmaxSVC(kernel="linear", C=1.0))
    if name.startswith("KNN k="):
        return _scaled(KNeighborsClassifier(n_neighbors=int(name.split("=")[1])))
    if name == "DT":
        return _scaled(DecisionTreeClassifier(criterion="entropy", min_samples_leaf=2, random_state=SEED))
    if name == "ANN":
        hidden = max(1, (n_features + n_classes) // 2)
        return _scaled(MLPClassifier(hidden_layer_sizes=(hidden,), activation="logistic", solver="sgd",
                                     learning_rate_init=0.3, momentum=0.2, batch_size=32, max_iter=500,
                                     random_state=SEED), low=-1.0)
    raise ValueError(f"model {name!r}; allowed: {', '.join(PAPER_MODELS)}")


def honest_search(name: str, n_features: int, n_classes: int, inner_folds: int = 3):
    """One of HONEST_MODELS with its hyper-parameters chosen by an inner stratified CV (a
    GridSearchCV; with one candidate where the settings are fixed, so that every model has the
    inner-CV score that choosing among the models needs)."""
    grids = {
        "NB": (_scaled(GaussianNB()), {"model__var_smoothing": [1e-9, 1e-3, 1e-1]}),
        "SVM": (_scaled(SoftmaxSVC()), {"model__kernel": ["linear", "rbf"], "model__C": [1, 10, 100]}),
        # the network and boosting are the slow ones: one setting each, fixed beforehand, no grid
        "ANN": (_scaled(MLPClassifier(hidden_layer_sizes=(10,), activation="logistic", solver="lbfgs", alpha=1e-2,
                                      max_iter=150, random_state=SEED), low=-1.0), {}),
        "KNN": (_scaled(KNeighborsClassifier()), {"model__n_neighbors": [1, 2, 3, 5, 7],
                                                  "model__weights": ["uniform", "distance"]}),
        "DT": (_scaled(DecisionTreeClassifier(criterion="entropy", random_state=SEED)),
               {"model__min_samples_leaf": [1, 2, 4], "model__max_depth": [None, 3, 6]}),
        "GB": (_scaled(GradientBoostingClassifier(n_estimators=30, max_depth=2, learning_rate=0.3,
                                                  random_state=SEED)), {}),
    }
    if name not in grids:
        raise ValueError(f"model {name!r}; allowed: {', '.join(HONEST_MODELS)}")
    pipe, grid = grids[name]
    return GridSearchCV(pipe, grid or [{}], cv=StratifiedKFold(inner_folds, shuffle=True, random_state=SEED),
                        scoring="accuracy", error_score="raise")


def ranking(summary: dict) -> tuple[float, float]:
    """How a saved model is chosen among evaluated configurations: accuracy (to 6 places), then macro F1."""
    return round(summary["accuracy"], 6), summary["macro_f1"]


def refit(name: str, X, y) -> tuple[object, dict]:
    """``honest_search(name)`` on all rows: the estimator fitted with the hyper-parameters its
    inner CV chooses there, and those parameters (what a saved model is)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # small classes in the inner folds, lbfgs iteration caps
        search = honest_search(name, X.shape[1], np.unique(y).size).fit(X, y)
    return getattr(search, "best_estimator_", search), getattr(search, "best_params_", {})
