"""Sensitive outcomes and their ensembles: what a screen changes, the members' class
probabilities, the majority class the ML stage trains on, and the ensemble sweep's members."""

import csv
import shutil
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml

from tibm.analysis.orbits import CLASSES
from tibm.cli import main
from tibm.ml.data import load_dataset
from tibm.study.ensemble import (MEMBERS, NUDGE_DEG, Ensemble, check_covered, ensembles, grid_yaml, majority_labels,
                                 member_angles, sensitive_cases)
from tibm.study.data import read_study
from tibm.study.report import sensitivity
from tibm.sweep import load_sweep

from test_study import symmetric_sweep

COLUMNS = ["case_id", "status", "filament", "L", "Kb", "G", "mu", "phi", "Ks", "orbit_class", "tumbles",
           "peak_turning_deg", "link_spread"]


def row(case, L, G, Kb, label, tumbles, filament="F1", status="finished"):
    return {"case_id": case, "status": status, "filament": filament, "L": L, "G": G, "Kb": Kb,
            "orbit_class": label, "tumbles": tumbles}


def test_a_screen_finds_the_cases_whose_class_or_count_changes():
    rows = [row("a", 0.1, 32, 1e-3, "complex", 2), row("a", 0.1, 32, 1e-3, "complex", 2, "F2"),
            row("b", 0.2, 16, 0.01, "c-shape", 1), row("c", 0.3, 8, 1.0, "rigid", 1)]
    nudged = [row("x", 0.1, 32, 1e-3, "complex", 2), row("x", 0.1, 32, 1e-3, "s-shape", 2, "F2"),  # F2's class
              row("y", 0.2, 16, 0.01, "c-shape", 2),  # the count
              row("z", 0.3, 8, 1.0, "rigid", 1, status="failed")]  # not finished: not compared
    half_dt = [row("u", 0.3, 8, 1.0000000001, "rigid", 1)]  # the same case to 9 digits
    sensitive, shared = sensitive_cases(rows, {"nudged": nudged, "half_dt": half_dt})
    assert shared == {"nudged": 2, "half_dt": 1}
    assert list(sensitive) == [(0.1, 32, 1e-3), (0.2, 16, 0.01)]
    (change,) = sensitive[0.1, 32, 1e-3]
    assert (change.screen, change.filament, change.before, change.after) == ("nudged", "F2", ("complex", 2), ("s-shape", 2))
    assert sensitive[0.2, 16, 0.01][0].after == ("c-shape", 2)


def test_an_ensemble_gives_probabilities_and_its_majority():
    e = Ensemble((0.1, 32, 1e-3), "F1", Counter({"complex": 5, "s-shape": 4}), Counter({2: 6, 3: 3}))
    assert e.members == 9 and e.majority == "complex" and e.probability == pytest.approx(5 / 9)
    assert e.class_probabilities() == pytest.approx({"s-shape": 4 / 9, "complex": 5 / 9})
    assert list(e.class_probabilities()) == ["s-shape", "complex"]  # the physical order
    tie = Ensemble((0.1, 32, 1e-3), "F1", Counter({"complex": 4, "c-shape": 4, "rigid": 1}), Counter({1: 9}))
    assert tie.majority == "c-shape"  # a tie goes to the class first in CLASSES
    assert CLASSES.index("c-shape") < CLASSES.index("complex")
    # grouped from a sweep's rows by (L, G, Kb) and filament
    rows = [row(f"m{i}", 0.1, 32, 1e-3, "complex" if i < 6 else "s-shape", 2 + (i % 2)) for i in range(MEMBERS)]
    found = ensembles(rows + [row("m9", 0.1, 32, 1e-3, "rigid", 0, status="failed")])
    assert list(found) == [((0.1, 32, 1e-3), "F1")]
    e = found[(0.1, 32, 1e-3), "F1"]
    assert e.members == MEMBERS and e.tumbles == Counter({2: 5, 3: 4})
    assert majority_labels(found) == {((0.1, 32, 1e-3), "F1"): ("complex", pytest.approx(6 / 9))}
    # an ensemble short of a sensitive case, or of members, is refused
    check_covered({(0.1, 32, 1e-3): []}, found, "ens")
    with pytest.raises(ValueError, match=r"\(0.2, 16, 0.01\) has 0 finished member"):
        check_covered({(0.2, 16, 0.01): []}, found, "ens")
    with pytest.raises(ValueError, match=f"has {MEMBERS - 1} finished member"):
        check_covered({(0.1, 32, 1e-3): []}, ensembles(rows[1:]), "ens")


def test_the_members_start_within_the_nudge_and_member_zero_is_the_study_run(tmp_path):
    angles = np.array(member_angles())
    assert angles.shape == (MEMBERS, 2) and np.all(angles[0] == -5.0)
    assert np.all(np.abs(angles[1:] + 5.0) <= NUDGE_DEG) and np.all(angles[1:] != -5.0)
    assert len({tuple(a) for a in angles}) == MEMBERS
    assert np.abs(angles[1:, 0] - angles[1:, 1]).min() > 0  # each filament nudged on its own
    # the grid as the ensemble sweep file lists it: each case's member 0 is the paper sweep's run
    # of it at the study tier (the same scene, the same case id), the others differ in the angles
    study = load_sweep(Path("scenes/paper_sweep.yaml"), "study")
    base = yaml.safe_load(Path("scenes/paper_sweep.yaml").read_text())
    keys = [(0.1, 32, 1.0e-4), (0.3, 16, 2.5e-4)]
    sweep_file = tmp_path / "ensemble.yaml"
    sweep_file.write_text(yaml.safe_dump({"name": "ensemble", "base": str(Path("scenes/paper_cshape.yaml").resolve()),
                                          "tiers": {"study": base["tiers"]["study"]}, "tier": "study"})
                          + grid_yaml(keys))
    members = load_sweep(sweep_file)
    assert len(members.cases) == len(keys) * MEMBERS
    ids = {(c.params["filaments.*.length"], c.params["flow.shear_rate"], c.params["filaments.*.bending"]): c.id
           for c in study.cases}
    for i, key in enumerate(keys):
        own = members.cases[i * MEMBERS:(i + 1) * MEMBERS]
        assert own[0].id == ids[key] and not {c.id for c in own[1:]} & set(ids.values())
        np.testing.assert_allclose([[f.angle for f in c.scene.filaments] for c in own], angles)
        assert {c.scene.filaments[0].length for c in own} == {key[0]}


def _write(folder: Path, rows: list[dict]) -> None:
    folder.mkdir(exist_ok=True)
    with open(folder / "dataset.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, restval="")
        w.writeheader()
        w.writerows(rows)


def test_the_ml_stage_takes_the_majority_labels(tmp_path):
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    symmetric_sweep(sweep)
    plain = load_dataset(sweep / "dataset.csv")
    key = (0.2, 32, 0.05)
    i = next(j for j, (L, G, Kb) in enumerate(zip(plain["F1"].L, plain["F1"].G, plain["F1"].Kb))
             if np.allclose((L, G, Kb), key))
    assert plain["F1"].labels[i] == "c-shape" and np.all(plain["F1"].class_probability == 1)
    relabelled = load_dataset(sweep / "dataset.csv", labels={(key, "F1"): ("rigid", 5 / 9)})
    assert relabelled["F1"].labels[i] == "rigid" and relabelled["F1"].class_probability[i] == pytest.approx(5 / 9)
    changed = [j for j in range(plain["F1"].y.size) if plain["F1"].y[j] != relabelled["F1"].y[j]]
    assert changed == [i] and relabelled["F2"].labels == plain["F2"].labels


def test_the_study_reports_sensitive_cases_and_their_ensemble(tmp_path, capsys):
    sweep, screen, members = tmp_path / "sweep", tmp_path / "screen", tmp_path / "ensemble"
    sweep.mkdir()
    symmetric_sweep(sweep)
    with open(sweep / "dataset.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    # the screen: the same cases, one of which tumbles once more under the nudge
    moved = [dict(r, tumbles=int(r["tumbles"]) + 1) if (r["L"], r["G"], r["Kb"]) == ("0.2", "32", "0.05") else r
             for r in rows]
    moved = [dict(r, peak_turning_deg=float(r["peak_turning_deg"]) * 1.012) if (r["L"], r["G"], r["Kb"]) == ("0.1", "8", "0.1")
             else r for r in moved]  # and one case turns 1.2 % more
    _write(screen, moved)
    (screen / "sweep.json").write_text('{"name": "paper", "tier": "study_perturbed", "grid_and_step": '
                                       '{"domain.nx": [512], "domain.ny": [128], "time.dt": [6.25e-4]}}')
    # without an ensemble: the section lists the case and the ensemble sweep's grid for it
    section, labels = sensitivity(read_study(sweep, screens=[screen]))
    assert (f"`{screen.as_posix()}` (tier study_perturbed, 512x128, dt 0.000625): 14 cases in both; peak turning "
            "moves by 1.2 % at most (median 0 %)") in section
    assert "1 case change:" in section and section.count("| 0.2 | 32 | 0.05 |") == 2  # F1 and F2
    assert "filaments.*.length, flow.shear_rate, filaments.*.bending: [[0.2, 32, 0.05]]" in section
    assert labels is None
    # an ensemble short of the case is refused before anything is drawn
    _write(members, [])
    assert main(["study", str(sweep), "--screen", str(screen), "--ensemble", str(members),
                 "--out", str(tmp_path / "r2")]) == 2
    err = capsys.readouterr().err
    assert "the sensitive case (L, G, Kb) = (0.2, 32, 0.05) has 0 finished member(s)" in err and "Traceback" not in err
    assert not (tmp_path / "r2").exists()
    # the ensemble: 6 of 9 members rigid (tumbling twice), 3 c-shape (once), where the single run is a c-shape
    template = next(r for r in rows if (r["L"], r["G"], r["Kb"], r["filament"]) == ("0.2", "32", "0.05", "F1"))
    assert template["orbit_class"] == "c-shape"
    _write(members, [dict(template, case_id=f"m{i}", filament=f, orbit_class="rigid" if i < 6 else "c-shape",
                          tumbles=2 if i < 6 else 1) for i in range(MEMBERS) for f in ("F1", "F2")])
    assert main(["study", str(sweep), "--screen", str(screen), "--ensemble", str(members), "--repeats", "1",
                 "--out", str(tmp_path / "r3")]) == 0
    report = (tmp_path / "r3/report.md").read_text()
    section = report.split("## Sensitive outcomes")[1].split("\n## ")[0]
    assert "| 0.2 | 32 | 0.05 | F1 = F2 | 9 | rigid 0.67, c-shape 0.33 | 1: 3, 2: 6 | rigid | 0.67 |" in section
    assert "Labels: 1 row of the sensitive cases take their ensemble's majority class" in report
    with open(tmp_path / "r3/ml/labels.csv", newline="") as fh:
        labels = {(r["L"], r["G"], r["Kb"]): r for r in csv.DictReader(fh) if r["filament"] == "F1"}
    assert labels["0.2", "32", "0.05"]["orbit_class"] == "rigid"
    assert float(labels["0.2", "32", "0.05"]["class_probability"]) == pytest.approx(6 / 9, rel=1e-5)
    assert {r["class_probability"] for k, r in labels.items() if k != ("0.2", "32", "0.05")} == {"1"}
    # an ensemble without the screens that make it one is refused
    shutil.rmtree(tmp_path / "r3")
    assert main(["study", str(sweep), "--ensemble", str(members), "--out", str(tmp_path / "r3")]) == 2
    assert "give the screens that find the sensitive cases too" in capsys.readouterr().err
