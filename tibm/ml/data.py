"""The ML dataset: a sweep's dataset.csv read, checked and turned into features.

Rows are (case, filament) pairs; the columns needed are ``filament, L, Kb, G, orbit_class``
(``mu`` defaults to 10 where absent, ``status`` other than ``finished`` drops the row). Classes
are coded as integers in the physical order of :data:`tibm.analysis.orbits.CLASSES` (rigid <
springy < c-shape < s-shape < complex): scikit-learn breaks a tied KNN vote toward the smallest
code, so the order is part of the protocol (docs/ml.md).

Feature sets (every pipeline scales its inputs to [0, 1] inside itself, as the paper does):

* ``raw``: (L, Kb, G), the paper's inputs;
* ``logphi``: log phi, phi = mu G L^3 / Kb (Eq. 24), the one physical group;
* ``raw+logphi``: both.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.dataset import read_columns
from ..analysis.orbits import CLASSES

REQUIRED_COLUMNS = ("filament", "L", "Kb", "G", "orbit_class")
FEATURE_SETS = ("raw", "logphi", "raw+logphi")
MIN_PER_CLASS = 2  # a class needs this many samples to be in both sides of a stratified split
DEFAULT_MU = 10.0


class DatasetError(ValueError):
    """A dataset the ML stage cannot use; the message names the file, the column or class, the
    value and what is allowed."""


@dataclass
class Dataset:
    """One filament's rows: inputs, labels (codes into CLASSES) and case ids."""

    filament: str
    L: np.ndarray
    Kb: np.ndarray
    G: np.ndarray
    mu: np.ndarray
    y: np.ndarray
    case_id: list[str]
    class_probability: np.ndarray | None = None  # of each label: 1 for a single run, an ensemble's majority share

    def __post_init__(self):
        if self.class_probability is None:
            self.class_probability = np.ones(self.y.size)

    @property
    def phi(self) -> np.ndarray:
        return self.mu * self.G * self.L**3 / self.Kb

    def features(self, kind: str) -> np.ndarray:
        return make_features(kind, self.L, self.Kb, self.G, self.mu)

    @property
    def labels(self) -> list[str]:
        return [CLASSES[i] for i in self.y]

    @property
    def present(self) -> np.ndarray:
        """The class codes that occur, ascending."""
        return np.unique(self.y)

    def without(self, case_ids) -> "Dataset":
        """The same filament's rows less those of the cases ``case_ids``."""
        drop = set(case_ids)
        keep = np.array([c not in drop for c in self.case_id], dtype=bool)
        return Dataset(self.filament, self.L[keep], self.Kb[keep], self.G[keep], self.mu[keep], self.y[keep],
                       [c for c, k in zip(self.case_id, keep) if k], self.class_probability[keep])


def make_features(kind: str, L, Kb, G, mu=DEFAULT_MU) -> np.ndarray:
    """Feature matrix (n, d) of the named set from the inputs (arrays or scalars)."""
    L, Kb, G, mu = (np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (L, Kb, G, mu))
    logphi = np.log(mu * np.abs(G) * L**3 / Kb)
    if kind == "raw":
        return np.column_stack([L, Kb, G])
    if kind == "logphi":
        return logphi[:, None]
    if kind == "raw+logphi":
        return np.column_stack([L, Kb, G, logphi])
    raise ValueError(f"feature set {kind!r}; allowed: {', '.join(FEATURE_SETS)}")


def _float(path, line, column, text) -> float:
    try:
        value = float(text)
    except ValueError:
        raise DatasetError(f"{path}, line {line}: column {column}: got {text!r}; a number is required") from None
    if not np.isfinite(value) or value <= 0:
        raise DatasetError(f"{path}, line {line}: column {column}: got {text!r}; a finite positive number is required")
    return value


def _case_key(L: float, G: float, Kb: float) -> tuple[float, float, float]:
    return (round(L, 9), round(G, 9), round(Kb, 9))


def load_dataset(path, min_per_class: int = MIN_PER_CLASS, drop_rare: bool = False,
                 labels: dict | None = None) -> dict[str, Dataset]:
    """Read dataset.csv into one :class:`Dataset` per filament (F1, F2, ...).

    ``labels``, ((L, G, Kb), filament) -> (class, probability), replaces the labels of those
    rows: an ensemble's majority class and its share of the members (:mod:`tibm.study.ensemble`),
    kept as the dataset's ``class_probability``; every other row's is 1."""
    labels = labels or {}
    path = Path(path)
    try:
        columns, rows = read_columns(path)
    except FileNotFoundError:
        raise DatasetError(f"{path}: no such dataset file") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise DatasetError(f"{path}: unreadable as CSV ({exc})") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise DatasetError(f"{path}: missing column(s) {', '.join(missing)}; needed: {', '.join(REQUIRED_COLUMNS)} "
                           f"(found: {', '.join(columns) or 'none'})")
    by_filament: dict[str, list] = {}
    for line, row in enumerate(rows, start=2):
        if row.get("status", "finished") != "finished":
            continue
        label = row["orbit_class"].strip()
        if label not in CLASSES:
            raise DatasetError(f"{path}, line {line}: orbit_class: got {label!r}; allowed: {', '.join(CLASSES)}")
        mu = _float(path, line, "mu", row["mu"]) if row.get("mu") not in (None, "") else DEFAULT_MU
        L, Kb, G = (_float(path, line, c, row[c]) for c in ("L", "Kb", "G"))
        label, probability = labels.get((_case_key(L, G, Kb), row["filament"]), (label, 1.0))
        by_filament.setdefault(row["filament"], []).append(
            (L, Kb, G, mu, CLASSES.index(label), row.get("case_id", str(line)), probability))
    if not by_filament:
        raise DatasetError(f"{path}: no finished rows")
    out = {}
    for name, items in sorted(by_filament.items()):
        L, Kb, G, mu, y, ids, probability = zip(*items)
        y = np.array(y)
        codes, counts = np.unique(y, return_counts=True)
        rare = {CLASSES[c]: int(n) for c, n in zip(codes, counts) if n < min_per_class}
        if rare and not drop_rare:
            raise DatasetError(f"{path}: filament {name}: too few samples of class(es) "
                               + ", ".join(f"{k} ({v})" for k, v in rare.items())
                               + f"; each class needs at least {min_per_class} (or pass --drop-rare)")
        keep = ~np.isin(y, [CLASSES.index(k) for k in rare])
        if len(np.unique(y[keep])) < 2:
            raise DatasetError(f"{path}: filament {name}: fewer than 2 classes with at least {min_per_class} "
                               f"samples; a classifier needs two")
        arr = lambda v: np.asarray(v, dtype=np.float64)[keep]  # noqa: E731
        out[name] = Dataset(name, arr(L), arr(Kb), arr(G), arr(mu), y[keep], [i for i, k in zip(ids, keep) if k],
                            arr(probability))
    return out


def write_labels(datasets: dict[str, Dataset], path) -> Path:
    """The labels the classifiers were given, one row per (case, filament): ``case_id, filament, L,
    Kb, G, orbit_class, class_probability`` (6 significant digits)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["case_id,filament,L,Kb,G,orbit_class,class_probability"]
    for name, d in sorted(datasets.items()):
        lines.extend(f"{cid},{name},{L:.6g},{Kb:.6g},{G:.6g},{CLASSES[y]},{p:.6g}"
                     for cid, L, Kb, G, y, p in zip(d.case_id, d.L, d.Kb, d.G, d.y, d.class_probability))
    path.write_text("\n".join(lines) + "\n")
    return path
