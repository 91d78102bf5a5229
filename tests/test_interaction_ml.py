"""The ML stage on arrangement sweeps: knowing the arrangement helps exactly when the class depends on it."""

import csv

import numpy as np

from tibm.ml.interaction import arrangement_inputs, compare_inputs, comparison_markdown

FAST = ("DT",)  # the model the protocol uses here (it chooses among all six in the ML command)


def write_dataset(path, label_of):
    """Two filaments over L x G x Kb x offset; the class given by label_of(L, Kb, G, offset)."""
    cols = ["case_id", "status", "filament", "L", "Kb", "G", "mu", "orbit_class", "D", "offset", "angle",
            "L_other", "Kb_other", "angle_other"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        i = 0
        for L in (0.1, 0.2, 0.3):
            for G in (8, 16, 32):
                for Kb in (0.001, 0.01, 0.1):
                    for off in (0.0, 0.05):
                        i += 1
                        for f, sign in (("F1", 1), ("F2", -1)):
                            w.writerow([f"c{i}", "finished", f, L, Kb, G, 10, label_of(L, Kb, G, off), 0.3 * sign,
                                        off * sign, -5.0, L, Kb, -5.0])


def test_the_arrangement_helps_when_the_class_depends_on_it(tmp_path):
    path = tmp_path / "dataset.csv"
    write_dataset(path, lambda L, Kb, G, off: "complex" if off > 0 else "rigid")
    inputs = arrangement_inputs(path)
    # D is constant per filament and L_other, Kb_other, angle equal to inputs or constant: only the offset varies
    assert inputs["F1"]["inputs"] == ["offset"] and inputs["F1"]["with"].shape == (54, 4)
    # what the other columns were held to, for predict to check an arrangement against
    assert inputs["F1"]["fixed"] == {"D": {"value": 0.3}, "angle": {"value": -5.0}, "L_other": {"equals": "L"},
                                     "Kb_other": {"equals": "Kb"}, "angle_other": {"value": -5.0}}
    assert inputs["F2"]["ranges"]["offset"] == [-0.05, 0.0]
    res = compare_inputs(path, repeats=1, models=FAST)
    f1 = res["F1"]
    assert f1["with"]["accuracy"] == 1.0 and f1["base"]["accuracy"] < 0.7
    assert f1["mcnemar"]["only_with_right"] > 15 and f1["mcnemar"]["p"] < 1e-4
    assert "F1: knowing the arrangement improves the prediction" in comparison_markdown(res)
    saved = f1["saved"]  # refitted on all rows: it separates the offsets
    assert saved["inputs"] == ["L", "Kb", "G", "offset"] and saved["cv_accuracy"] == 1.0
    assert list(saved["estimator"].predict([[0.2, 0.01, 16, 0.05], [0.2, 0.01, 16, 0.0]])) == [4, 0]


def test_the_arrangement_adds_nothing_when_the_class_ignores_it(tmp_path):
    path = tmp_path / "dataset.csv"
    write_dataset(path, lambda L, Kb, G, off: "complex" if L > 0.15 else "rigid")
    res = compare_inputs(path, repeats=1, models=FAST)
    assert res["F1"]["base"]["accuracy"] > 0.95 and res["F1"]["with"]["accuracy"] > 0.95
    assert res["F1"]["mcnemar"]["p"] > 0.05
    assert "does not measurably change" in comparison_markdown(res)
