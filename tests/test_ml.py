"""tibm.ml: metrics against a hand computation, accuracy on a synthetic phi-threshold dataset,
the ml and predict commands, and bad datasets."""

import csv
import itertools
import json
import os
from pathlib import Path

import numpy as np
import pytest

from tibm.cli import main
from tibm.ml.data import Dataset, load_dataset
from tibm.ml.evaluate import evaluate_nested, evaluate_paper, metrics, wilson_interval
from tibm.ml.models import honest_search, paper_pipeline
from tibm.ml.report import accuracy_figure, table2

KB = [1.0e-4, 2.5e-4, 5.0e-4, 1.0e-3, 2.5e-3, 5.0e-3, 7.5e-3, 0.01, 0.025, 0.05, 0.075, 0.1, 0.25, 0.5, 0.75, 1.0]
THRESHOLDS = (6.0, 20.0, 200.0, 1000.0)  # rigid | springy | c-shape | s-shape | complex
NAMES = ("rigid", "springy", "c-shape", "s-shape", "complex")


def code(phi, shift=1.0):
    return int(np.searchsorted(np.array(THRESHOLDS) * shift, phi, side="right"))


def write_dataset(path, kb=KB, drop=()):
    """The paper's grid (3 L x 3 G x Kb), labelled by phi thresholds; F2's are 30 % higher."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case_id", "status", "filament", "L", "Kb", "G", "mu", "phi", "orbit_class", "tumbles"])
        for i, (L, G, Kb) in enumerate(itertools.product([0.1, 0.2, 0.3], [8, 16, 32], kb)):
            phi = 10 * G * L**3 / Kb
            for fil, shift in (("F1", 1.0), ("F2", 1.3)):
                label = NAMES[code(phi, shift)]
                if label not in drop:
                    w.writerow([f"c{i}", "finished", fil, L, Kb, G, 10, phi, label, 1])
    return path


def test_metrics_match_a_hand_computation():
    y = np.array([0, 0, 0, 1, 1, 2])
    y_pred = np.array([0, 0, 1, 1, 2, 2])
    proba = np.array([[.8, .1, .1], [.6, .3, .1], [.3, .6, .1], [.2, .7, .1], [.1, .4, .5], [.1, .2, .7]])
    m = metrics(y, y_pred, proba)
    # per class (P, R): c0 (2/2, 2/3), c1 (1/2, 1/2), c2 (1/2, 1/1); weights 3, 2, 1 of 6
    assert m["accuracy"] == pytest.approx(4 / 6)
    assert m["precision"] == pytest.approx((3 * 1 + 2 * 0.5 + 1 * 0.5) / 6)
    assert m["recall"] == pytest.approx(m["accuracy"])  # weighted recall is accuracy
    f = [2 * 1 * (2 / 3) / (1 + 2 / 3), 0.5, 2 * 0.5 * 1 / 1.5]
    assert m["f1"] == pytest.approx((3 * f[0] + 2 * f[1] + 1 * f[2]) / 6)
    assert m["macro_f1"] == pytest.approx(sum(f) / 3)
    assert m["balanced_accuracy"] == pytest.approx((2 / 3 + 1 / 2 + 1) / 3)

    def auc(c):  # Mann-Whitney: P(score of a c sample > score of another), ties half
        pos, neg = proba[y == c, c], proba[y != c, c]
        return np.mean([(p > q) + 0.5 * (p == q) for p in pos for q in neg])

    assert m["roc_area"] == pytest.approx((3 * auc(0) + 2 * auc(1) + 1 * auc(2)) / 6)
    low, high = wilson_interval(121, 144)  # the 95 % Wilson interval of 121 / 144: [0.77, 0.89]
    assert (round(low, 2), round(high, 2)) == (0.77, 0.89)


def synthetic(n_kb):
    kb = np.geomspace(1e-4, 1.0, n_kb)
    L, G, Kb = np.array(list(itertools.product([0.1, 0.2, 0.3], [8, 16, 32], kb))).T
    phi = 10 * G * L**3 / Kb
    return Dataset("F1", L, Kb, G, np.full_like(L, 10.0), np.array([code(p) for p in phi]), [])


def test_knn_and_the_phi_model_learn_phi_thresholds():
    d = synthetic(48)
    knn, _ = evaluate_paper(paper_pipeline("KNN k=1", 3, 5), d.features("raw"), d.y)
    assert knn["accuracy"] >= 0.9, knn
    for name in ("NB", "KNN", "DT"):
        m = evaluate_nested(honest_search(name, 1, 5), d.features("logphi"), d.y, repeats=1)
        assert m["accuracy"] >= 0.9, (name, m)
    # on raw inputs a linear SVM cannot draw phi's curved boundaries: the physics feature helps
    raw = evaluate_nested(honest_search("SVM", 3, 5), d.features("raw"), d.y, repeats=1)
    phi = evaluate_nested(honest_search("SVM", 1, 5), d.features("logphi"), d.y, repeats=1)
    assert phi["accuracy"] > raw["accuracy"] + 0.05


def test_ml_and_predict_commands(tmp_path, capsys):
    data = write_dataset(tmp_path / "dataset.csv", kb=KB[::2])  # half the Kb values: 72 cases, every class
    # the honest protocol among four of its models (ANN and GB, the slow ones, run in test_study)
    assert main(["ml", str(data), "--out", str(tmp_path / "ml"), "--repeats", "1", "--models", "NB,SVM,KNN,DT"]) == 0
    out = tmp_path / "ml"
    for name in ("table2.md", "table2.csv", "honest.md", "honest.csv", "accuracy.png", "confusion_F1.png",
                 "confusion_F2.png", "model.joblib", "results.json"):
        assert (out / name).stat().st_size > 100, name
    res = json.loads((out / "results.json").read_text())
    for f in ("F1", "F2"):
        rows = res["paper_protocol"][f]["rows"]
        assert rows["KNN"]["chosen"] in ("KNN k=1", "KNN k=2", "KNN k=3")
        for r in rows.values():
            assert r["recall"] == pytest.approx(r["accuracy"])
        best = res["saved_models"][f]
        assert best["cv_accuracy"] >= 0.9
        assert {r["model"] for r in res["honest"] if r["filament"] == f} == {"NB", "SVM", "KNN", "DT"}
    table = (out / "table2.md").read_text()
    assert "0.889" in table and "0.929" in table  # the paper's KNN F2 beside ours
    # a dataset that is not the paper's study: ours alone, no bracket and no hatched bar
    header, rows = table2(res["paper_protocol"]["F2"], [])
    assert not any("(" in str(cell) for row in rows for cell in row[1:6]), rows
    assert rows[3][1] == f"{res['paper_protocol']['F2']['rows']['KNN']['accuracy']:.3f}"
    figure = accuracy_figure(res["paper_protocol"], tmp_path / "ours.png", paper_values=False)
    assert figure.stat().st_size > 5000
    capsys.readouterr()
    assert main(["predict", "--length", "0.2", "--bending", "0.01", "--shear-rate", "16",
                 "--model", str(out / "model.joblib")]) == 0
    printed = capsys.readouterr().out
    assert "phi = 128" in printed
    # phi = 128: c-shape for both filaments by the thresholds the data were made with
    assert "F1: c-shape" in printed and "F2: c-shape" in printed
    # a model on (L, Kb, G) knows only the paper's arrangement: another one is refused
    assert main(["predict", "--length", "0.2", "--bending", "0.01", "--shear-rate", "16", "--separation", "0.5",
                 "--model", str(out / "model.joblib")]) == 2
    err = capsys.readouterr().err
    assert "D = 0.5 (set by --separation)" in err and "the paper's arrangement" in err and "Traceback" not in err
    # outside the L, Kb, G and phi it was trained on, a model is not asked without --extrapolate
    far = ["predict", "--length", "5", "--bending", "1e-15", "--shear-rate", "16", "--model", str(out / "model.joblib")]
    assert main(far) == 2
    err = capsys.readouterr().err
    assert "outside what the model was trained on: L = 5 (trained on 0.1 to 0.3)" in err and "--extrapolate" in err
    assert main([*far, "--extrapolate"]) == 0
    captured = capsys.readouterr()
    assert "warning: F1: extrapolating: L = 5" in captured.err and "F1: " in captured.out


@pytest.mark.parametrize("edit, expected", [
    (lambda rows: [r[:8] + r[9:] for r in rows], "missing column(s) orbit_class"),
    (lambda rows: rows[:1] + [rows[1][:8] + ["wobbly"] + rows[1][9:]] + rows[2:], "orbit_class: got 'wobbly'"),
    (lambda rows: rows[:1] + [r for r in rows[1:] if r[8] != "springy" or r[0] == "c7"], "too few samples"),
    (lambda rows: rows[:1] + [rows[1][:3] + ["-0.1"] + rows[1][4:]] + rows[2:], "column L: got '-0.1'"),
])
def test_bad_datasets_exit_2_with_a_message(tmp_path, capsys, edit, expected):
    path = write_dataset(tmp_path / "dataset.csv")
    with open(path) as f:
        rows = list(csv.reader(f))
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(edit(rows))
    assert main(["ml", str(path), "--out", str(tmp_path / "ml")]) == 2
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err


def test_unknown_model_exits_2(tmp_path, capsys):
    data = write_dataset(tmp_path / "dataset.csv")
    assert main(["ml", str(data), "--out", str(tmp_path / "ml"), "--models", "KNN,XGB"]) == 2
    err = capsys.readouterr().err
    assert "--models: got 'KNN,XGB'; allowed: a comma-separated choice of NB, SVM, ANN, KNN, DT, GB" in err
    assert not (tmp_path / "ml").exists()


def test_drop_rare_and_predict_without_a_model(tmp_path, capsys):
    path = write_dataset(tmp_path / "dataset.csv")
    with open(path) as f:
        rows = list(csv.reader(f))
    kept = rows[:1] + [r for r in rows[1:] if r[8] != "springy" or r[0] == "c7"]
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(kept)
    data = load_dataset(path, drop_rare=True)
    assert all("springy" not in d.labels for d in data.values())
    assert main(["predict", "--length", "0.2", "--bending", "0.01", "--shear-rate", "16",
                 "--model", str(tmp_path / "none.joblib")]) == 2
    assert "no such model" in capsys.readouterr().err


def test_selection_inside_the_folds_scores_only_the_configuration_each_fold_chose():
    """Per outer fold the configuration with the best inner-CV score is the one whose test rows count."""
    from tibm.ml.evaluate import evaluate_selected, outer_folds

    y = np.repeat([0, 1], 20)
    folds = outer_folds(y, seed=100)
    right = {"seed": 100, "y_pred": y.copy(), "proba": np.eye(2)[y], "inner": np.full(len(folds), 0.9)}
    wrong = {"seed": 100, "y_pred": 1 - y, "proba": np.eye(2)[1 - y], "inner": np.full(len(folds), 0.5)}
    wrong["inner"][0] = 0.95  # in the first fold the wrong one looks better on its training rows
    sel = evaluate_selected({"A": [right], "B": [wrong]}, y)
    assert sel["chosen"] == [["B"] + ["A"] * (len(folds) - 1)]
    assert sel["accuracy"] == pytest.approx(1 - folds[0][1].size / y.size)  # only fold 0's rows are wrong


def test_predict_finds_the_shipped_model_from_any_directory(tmp_path, monkeypatch, capsys):
    from tibm.ml import cli as ml_cli

    monkeypatch.chdir(tmp_path)  # no renders/ here
    assert ml_cli.STUDY_MODEL.exists()
    assert main(["predict", "--length", "0.2", "--bending", "0.01", "--shear-rate", "16"]) == 0
    assert "F1" in capsys.readouterr().out
    monkeypatch.setattr(ml_cli, "STUDY_MODEL", tmp_path / "gone.joblib")
    assert main(["predict", "--length", "0.2", "--bending", "0.01", "--shear-rate", "16"]) == 2
    err = capsys.readouterr().err
    assert f"looked for renders/ml/model.joblib and {tmp_path / 'gone.joblib'}" in err and "--model PATH" in err


ROOT = Path(__file__).resolve().parents[1]
PROBE = """
import hashlib, sys, warnings
if sys.argv[1] == "pin":
    from tibm.reproducible import pin
    assert pin(["ml"])
import numpy as np
from tibm.ml.data import load_dataset
from tibm.ml.models import honest_search
warnings.simplefilter("ignore")
d = load_dataset("renders/sweep/paper-full/dataset.csv", drop_rare=True)["F1"]
X = d.features("raw+logphi")
m = honest_search("ANN", X.shape[1], len(np.unique(d.y))).fit(X, d.y)
print(hashlib.sha256(m.predict_proba(X).tobytes()).hexdigest())
"""


def test_the_ml_commands_pin_the_kernels_their_network_depends_on():
    """The honest protocol's network fitted on the paper sweep, in a fresh process: OpenBLAS's
    Sandybridge kernels (what another CPU would pick) change its probabilities unpinned; pinned
    (as ``python -m tibm ml | study | predict`` pin them), they are those of this machine's
    default kernels, bit for bit. On a CPU with AVX-512, NumPy's AVX-512 loops change them
    unpinned too (the pin keeps NumPy to its AVX2 loops)."""
    import platform
    import subprocess
    import sys

    if platform.machine().lower() not in ("x86_64", "amd64"):  # the pin is for x86-64's kernels; elsewhere none
        code = "import sys; from tibm.reproducible import pin; sys.exit(int(pin(['ml'])))"
        assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0
        return

    def run(mode, coretype=None):
        env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES")}
        env.update({"OPENBLAS_CORETYPE": coretype} if coretype else {})
        out = subprocess.run([sys.executable, "-c", PROBE, mode], capture_output=True, text=True, env=env, cwd=ROOT)
        assert out.returncode == 0, out.stderr
        return out.stdout.strip()

    pinned = run("pin")
    assert run("pin", "Sandybridge") == pinned
    assert run("none", "Sandybridge") != pinned  # the sensitivity the pin removes
    from numpy._core._multiarray_umath import __cpu_features__  # what this CPU offers NumPy

    if __cpu_features__.get("AVX512F"):  # NumPy dispatches to AVX-512 here unless pinned
        assert run("none") != pinned
