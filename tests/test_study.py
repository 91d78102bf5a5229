"""The study report rebuilt from a sweep folder's committed files alone (dataset.csv, series.h5)."""

import csv
import re

import numpy as np

from tibm.analysis.dataset import ARCHIVED_SERIES, read_archive, write_archive
from tibm.analysis.run import analyze_filament, filament_series
from tibm.cli import main

PICKED = [(0.1, 32, 0.05), (0.2, 32, 0.05)]  # two of Figs. 9-10's three lengths; L = 0.3 left out


def rod(L, G, t):
    """A rigid rod turning as a material line from -5 deg (theta' = -G sin^2 theta)."""
    theta = np.arctan2(1.0, 1.0 / np.tan(np.radians(-5.0)) + G * t)  # cot theta = cot theta0 + G t
    s = np.linspace(-L / 2, L / 2, 20)
    return np.stack([np.cos(theta)[:, None] * s, np.sin(theta)[:, None] * s], axis=-1)


def symmetric_sweep(folder, cases=None, t_end=3.0):
    """dataset.csv (F1 = F2) and series.h5 for PICKED plus a grid of other finished cases (of the
    paper's grid, over its t = 3), or for ``cases`` over t_end."""
    t = np.linspace(0.0, t_end, int(round(100 * t_end)) + 1)
    rows, entries = [], {}
    if cases is None:
        cases = PICKED + [(L, G, kb) for L in (0.1, 0.2, 0.3) for G in (8, 16) for kb in (1e-3, 0.1)]
    for i, (L, G, Kb) in enumerate(cases):
        X = rod(L, G, t)
        a = analyze_filament(t, X, shear_rate=G, mu=10.0, length=L, bending=Kb)
        cid = f"case{i:02d}"
        phi = 10 * G * L**3 / Kb
        label = "rigid" if phi < 20 else "c-shape" if phi < 500 else "complex"  # the ML stage's labels
        for f, off in (("F1", 1.0), ("F2", 1.005)):  # images to the iteration's tolerance, not to round-off
            rows.append([cid, "finished", f, L, Kb, G, 10, phi, 1e4, label,
                         a["tumbles"]["count"], off * a["orbit"]["evidence"]["peak_turning_deg"], 0.001 * off])
        s = filament_series(t, X)
        series = [{k: s[k] for k in ARCHIVED_SERIES}] * 2
        entries[cid] = (t, series, {"scene": cid, "filaments": [{"name": "F1", **a}, {"name": "F2", **a}]})
    with open(folder / "dataset.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case_id", "status", "filament", "L", "Kb", "G", "mu", "phi", "Ks", "orbit_class", "tumbles",
                    "peak_turning_deg", "link_spread"])
        w.writerows(rows)
    write_archive(folder / "series.h5", entries)
    return entries


def test_archive_round_trip(tmp_path):
    entries = symmetric_sweep(tmp_path)
    back = read_archive(tmp_path / "series.h5")
    assert sorted(back) == sorted(entries)
    t, series, analysis = back["case00"]
    np.testing.assert_allclose(series[0]["alpha_deg"], entries["case00"][1][0]["alpha_deg"], rtol=1e-6)
    assert series[0]["alpha_deg"].dtype == np.float32 and analysis == entries["case00"][2] | analysis


def test_study_report_from_committed_files_only(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    symmetric_sweep(sweep)
    assert not (sweep / "cases").exists()
    assert main(["study", str(sweep), "--repeats", "1"]) == 0
    err = capsys.readouterr().err
    assert err.count("[tibm study]") >= 10  # a progress line per stage
    report = (sweep / "report/report.md").read_text()
    # symmetric: said once, shown once
    assert "F1 and F2 have the same class and tumble count in all 14 cases" in report
    assert "angle_F2.png" not in report and "class_map_F2.png" not in report
    assert "| F1 = F2 | " in report
    # Figs. 9-10: the two archived lengths drawn from series.h5, the missing one said to be missing
    section = report.split("## Inclination against time, G = 32")[1].split("\n## ")[0]
    assert "![angle F1 = F2](fig09_10/angle_F1.png)" in section
    assert (sweep / "report/fig09_10/angle_F1.png").stat().st_size > 5000
    assert "No finished case in this sweep for (L, G, Kb) = (0.3, 32, 0.05)." in section
    table = [line for line in section.splitlines() if line.startswith("| 0.")]
    assert [line.split(" | ")[0] for line in table] == ["| 0.1", "| 0.2"]  # the table lists only what exists
    # no section says a case is missing that its own table lists
    for sec in report.split("\n## ")[1:]:
        missing = re.findall(r"L = ([\d.]+), G = (\d+), Kb = ([\d.e-]+)", sec.split("\n|")[0])
        listed = {tuple(line.split(" | ")[:3]) for line in sec.splitlines() if line.startswith("| 0.")}
        assert not {(f"| {a}", b, c) for a, b, c in missing} & listed, sec[:80]
    # the paper comparison: Jeffery aspect ratios for its counts (4 half turns at G = 32 in t = 2: r_e = 4.89)
    against = report.split("## Against the paper")[1].split("\n## ")[0]
    assert "| 0.1 | 32 | 0.05 |" in against and "| 4 | 4.89 | 2.06 |" in against
    assert "| 0.3 | 32 | 0.05 | no finished case |" in against
    assert "No finished c-shape or complex case at L = 0.3, G = 32 in this sweep." in report
    # plurals and the honest headline
    assert not re.search(r"\b1 (cases|tumbles|repeats)\b", report)
    assert "Model and feature set chosen inside each outer training fold" in report
    # the study's model stands for both filaments, and predict says so
    capsys.readouterr()
    assert main(["predict", "--length", "0.2", "--bending", "0.01", "--shear-rate", "16",
                 "--model", str(sweep / "report/ml/model.joblib")]) == 0
    assert "F1 = F2: " in capsys.readouterr().out


def test_a_sweep_of_other_cases_gets_a_report_of_its_own_not_the_papers(tmp_path, capsys, monkeypatch):
    from tibm.study.data import paper_cases, read_study
    from tibm.study.report import header

    grid, t_end = paper_cases()  # from the shipped sweep file: 3 L x 3 G x 16 Kb over t = 3
    assert grid["L"] == [0.1, 0.2, 0.3] and grid["G"] == [8, 16, 32] and len(grid["Kb"]) == 16 and t_end == 3.0
    own = tmp_path / "own"
    own.mkdir()
    symmetric_sweep(own, cases=[(L, G, kb) for L in (0.15, 0.25) for G in (10, 20) for kb in (1e-3, 0.1)], t_end=0.5)
    study = read_study(own)
    assert not study.paper and study.t_end == 0.5
    text = header(study)
    assert text.startswith(f"# The study of `{own.as_posix()}`\n") and "The paper's study" not in text
    assert "L = 0.15, 0.25; G = 10, 20; Kb = 0.001, 0.1; mu = 10; the runs span t = 0 to 0.5." in text
    assert read_study(_paper_like(tmp_path)).paper  # the paper's cases over t = 3: the paper's framing
    import tibm.ml.report as ml_report

    asked = {}

    def too_few_cases(*args, **kwargs):  # this sweep has too few cases per class for the ML stage
        asked.update(kwargs)
        raise ValueError("n_splits=3 cannot be greater than the number of members in each class.")

    monkeypatch.setattr(ml_report, "run_ml", too_few_cases)
    assert main(["study", str(own), "--repeats", "1"]) == 0
    assert asked["paper_values"] is False  # its Table 2 and Fig. 19 without the paper's numbers (test_ml)
    report = (own / "report/report.md").read_text()
    for paper_only in ("Figs. 3-4", "Figs. 9-10", "No finished case in this sweep", "## Against the paper",
                       "over t = 3", "The paper counts", "0.889"):
        assert paper_only not in report, paper_only
    assert "## Orbit classes over G, L and Kb\n" in report


def test_cases_outside_the_beam_model_are_listed_marked_and_judged_apart(tmp_path, monkeypatch):
    """A sweep whose sweep.json records a filament 0.016 wide: the cases with (Kb / mu G)^(1/3)
    below it (Kb = 1e-3 at G = 32: 0.0146; inside: Kb = 1e-3 at G = 16, 0.0184) are listed in one
    section with their numbers and crossed in the class map; the honest estimate is given with
    them and without them, refitted on the others."""
    import tibm.ml.report as ml_report
    from tibm.geometry import bending_length
    from tibm.study.data import read_study
    from tibm.study.report import inside_model_accuracy

    own = tmp_path / "own"
    own.mkdir()
    symmetric_sweep(own, cases=[(L, G, kb) for L in (0.15, 0.25) for G in (16, 32) for kb in (1e-3, 0.1)], t_end=0.5)
    (own / "sweep.json").write_text('{"name": "own", "tier": "study", "grid_and_step": {}, "filament_model": '
                                    '{"ib.delta": ["gaussian"], "ib.width": [0.016], "ib.cross_section": ["rotlet"]}}')
    assert bending_length(1e-3, 10, 32) < 0.016 < bending_length(1e-3, 10, 16)
    study = read_study(own)
    assert study.width == 0.016 and study.outside_beam == {(0.15, 32.0, 0.001), (0.25, 32.0, 0.001)}
    assert main(["study", str(own), "--repeats", "1"]) == 0
    report = (own / "report/report.md").read_text()
    section = report.split("## Cases outside the beam model")[1].split("\n## ")[0]
    assert "2 cases of 8 have a bending length l_b = (Kb / mu G)^(1/3) below the filament's width w = 0.016" in section
    listed = [line for line in section.splitlines() if line.startswith("| 0.")]
    assert [line.split(" | ")[:4] for line in listed] == [["| 0.15", "32", "0.001", "0.91"], ["| 0.25", "32", "0.001", "0.91"]]

    from tibm.study import figures

    crossed = []
    real = figures._mark_outside
    monkeypatch.setattr(figures, "_mark_outside", lambda ax, outside, *a: crossed.append(len(outside)) or real(ax, outside, *a))
    figures.class_maps([r for r in study.finished if r["filament"] == "F1"], tmp_path, {"F1": "F1"}, study.outside_beam)
    assert crossed == [2]

    asked = {}

    def evaluation(datasets, repeats):  # the honest estimate on the rows inside the model
        asked.update({f: sorted(set(d.case_id)) for f, d in datasets.items()})
        return {f: {"accuracy": 1.0, "accuracy_low": 0.6, "accuracy_high": 1.0, "n": d.y.size} for f, d in datasets.items()}

    monkeypatch.setattr(ml_report, "selected_evaluation", evaluation)
    from tibm.ml.data import load_dataset

    datasets = {f: d for f, d in load_dataset(own / "dataset.csv", drop_rare=True).items() if f in study.shown}
    res = {"selected": {f: {"accuracy": 0.75, "accuracy_low": 0.41, "accuracy_high": 0.93, "n": d.y.size}
                        for f, d in datasets.items()}}
    text = inside_model_accuracy(study, datasets, res, repeats=1)
    outside_ids = {r["case_id"] for r in study.finished if (r["L"], r["G"], r["Kb"]) in study.outside_beam}
    assert asked["F1"] and not outside_ids & set(asked["F1"]) and len(asked["F1"]) == 6
    assert "| F1 = F2 | 0.750 [0.41, 0.93] (8 rows) | 1.000 [0.60, 1.00] (6 rows) |" in text


def test_a_figure_of_a_case_outside_the_beam_model_says_so(tmp_path):
    from tibm.study.data import read_study
    from tibm.study.report import figure_sections

    folder = tmp_path / "one"
    folder.mkdir()
    symmetric_sweep(folder, cases=[(0.3, 8, 1e-4)])  # Fig. 8's first case: l_b = (1e-4 / 80)^(1/3) = 0.0108
    study = read_study(folder)
    study.width = 0.016
    text = "".join(figure_sections(study, tmp_path / "report"))
    fig08 = text.split("## Time at each inclination, complex filaments")[1].split("\n## ")[0]
    assert "Outside the beam model (its bending length below the width, no claim drawn): (L, G, Kb) = (0.3, 8, 0.0001)." in fig08
    assert "| 0.3 | 8 | 0.0001 × | F1 = F2 |" in fig08
    assert "Outside the beam model" not in text.split("## Time at each inclination, complex filaments")[0]


def test_the_grid_uncertainty_goes_with_every_continuous_number_of_the_measures_table(tmp_path, capsys):
    """--grids: the check cases on two finer grids (here the same runs, so every GCI is 0); a
    grid that is not finer is refused with exit 2."""
    cases = [(L, G, kb) for L in (0.15, 0.25) for G in (16, 32) for kb in (1e-3, 0.1)]
    folders = []
    for name, ny in (("own", 128), ("mid", 192), ("fine", 256)):
        folder = tmp_path / name
        folder.mkdir()
        symmetric_sweep(folder, cases=cases)  # over t = 3: the rods tumble, a Jeffery fit each
        (folder / "sweep.json").write_text(
            f'{{"name": "{name}", "tier": "t", "grid_and_step": {{"domain.nx": [{4 * ny}], "domain.ny": [{ny}], '
            '"time.dt": [6.25e-4]}, "filament_model": {"ib.delta": ["gaussian"], "ib.width": [0.016], '
            '"ib.cross_section": ["rotlet"]}}')
        folders.append(folder)
    own, mid, fine = folders
    assert main(["study", str(own), "--repeats", "1", "--grids", str(mid), str(fine)]) == 0
    report = (own / "report/report.md").read_text()
    section = report.split("## Beside the counts")[1].split("\n## ")[0]
    assert f"from the 8 check cases run on {own.as_posix()} (128 across), {mid.as_posix()} (192 across)" in section
    assert "| rigid | 0 % (" in section
    table = [line for line in section.splitlines() if line.startswith("| 16 | 0.15 |") or line.startswith("| 32 | 0.15 |")]
    assert "± 0 %" in table[0] and "(and 1 outside the model)" in table[1]  # Kb = 1e-3 at G = 32: outside
    assert "![measures against phi](measures_against_phi.png)" in section and (own / "report/measures_against_phi.png").exists()
    capsys.readouterr()
    assert main(["study", str(own), "--grids", str(fine), str(mid)]) == 2
    assert "--grids: the grids have 128, 256, 192 cells across" in capsys.readouterr().err


def test_a_measure_carries_its_class_grid_uncertainty_as_an_error_bar():
    from tibm.study.figures import phi_points

    nan = float("nan")
    measures = {(0.1, 8, 1.0): {"class": "rigid", "phi": 0.08, "first_tumble": 1.5},
                (0.1, 16, 1.0): {"class": "rigid", "phi": 0.16, "first_tumble": 0.75},
                (0.3, 32, 1e-4): {"class": "complex", "phi": 8.6e4, "first_tumble": 0.4},  # outside
                (0.3, 16, 0.01): {"class": "complex", "phi": 432, "first_tumble": 0.5},
                (0.2, 8, 0.1): {"class": "c-shape", "phi": 6.4, "first_tumble": nan}}  # no tumble: no point
    uncertainty = {"by_class": {"rigid": {"first_tumble": {"gci": 0.02, "cases": 3}}}}
    points = phi_points(measures, uncertainty, "first_tumble", outside={(0.3, 32, 1e-4)})
    assert set(points) == {"rigid", "complex"}
    x, y, bar = points["rigid"]
    assert np.allclose(x, [0.08, 0.16]) and np.allclose(y, [12, 12]) and np.allclose(bar, [0.24, 0.24])
    x, y, bar = points["complex"]
    assert np.allclose(x, [432]) and np.allclose(y, [8]) and bar is None  # no grid estimate for complex


def _paper_like(tmp_path):
    folder = tmp_path / "paper_like"
    folder.mkdir()
    symmetric_sweep(folder, cases=[(0.1, 8, 0.5), (0.2, 16, 0.01)])
    return folder


def test_study_of_a_folder_without_a_dataset_exits_2(tmp_path, capsys):
    assert main(["study", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err
    assert "no dataset.csv" in err and "Traceback" not in err
    # a wrong isolation folder is said before anything is drawn
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    symmetric_sweep(sweep)
    assert main(["study", str(sweep), "--alone", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'nothing'}: no dataset.csv" in err and "Traceback" not in err
    assert not (sweep / "report").exists()
    # an isolation sweep of another tier (grid and dt) is refused
    alone = tmp_path / "alone"
    alone.mkdir()
    symmetric_sweep(alone)
    (sweep / "sweep.json").write_text('{"name": "paper", "tier": "full"}')
    (alone / "sweep.json").write_text('{"name": "isolation", "tier": "quick"}')
    assert main(["study", str(sweep), "--alone", str(alone)]) == 2
    err = capsys.readouterr().err
    assert "its tier is 'quick' and this sweep's 'full'" in err and not (sweep / "report").exists()
    # the same tier name with another time step is refused too, by the recorded grid and step
    (sweep / "sweep.json").write_text('{"name": "paper", "tier": "quick", "grid_and_step": '
                                      '{"domain.nx": [256], "domain.ny": [64], "time.dt": [2.0e-4]}}')
    (alone / "sweep.json").write_text('{"name": "isolation", "tier": "quick", "grid_and_step": '
                                      '{"domain.nx": [256], "domain.ny": [64], "time.dt": [4.0e-4]}}')
    assert main(["study", str(sweep), "--alone", str(alone)]) == 2
    err = capsys.readouterr().err
    assert "its time.dt is [0.0004] and this sweep's [0.0002]" in err and not (sweep / "report").exists()
    # and the same grid and step with another filament (force-only points against the cross-section)
    grid = '"grid_and_step": {"domain.nx": [512], "domain.ny": [128], "time.dt": [6.25e-4]}'
    for folder, section in ((sweep, "rotlet"), (alone, "none")):
        (folder / "sweep.json").write_text(f'{{"name": "x", "tier": "study", {grid}, "filament_model": {{"ib.delta": '
                                           f'["gaussian"], "ib.width": [0.016], "ib.cross_section": ["{section}"]}}}}')
    assert main(["study", str(sweep), "--alone", str(alone)]) == 2
    err = capsys.readouterr().err
    assert "its ib.cross_section is ['none'] and this sweep's ['rotlet']" in err and not (sweep / "report").exists()


def test_neighbour_section_counts_what_the_neighbour_changes(tmp_path):
    from tibm.study.data import neighbour_pairs, read_rows
    from tibm.study.figures import neighbour_map
    from tibm.study.neighbour import neighbour_section
    from tibm.analysis.dataset import read_archive

    pair, alone = tmp_path / "pair", tmp_path / "alone"
    pair.mkdir()
    alone.mkdir()
    symmetric_sweep(pair)
    symmetric_sweep(alone)
    # the isolation sweep: F1 only, and two cases changed: (0.2, 32, 0.05) to complex with 3
    # tumbles, (0.1, 8, 0.1) to 5 tumbles
    rows = [r for r in csv.DictReader(open(alone / "dataset.csv")) if r["filament"] == "F1"]
    for r in rows:
        if (r["L"], r["G"], r["Kb"]) == ("0.2", "32", "0.05"):
            r["orbit_class"], r["tumbles"] = "complex", "3"
        if (r["L"], r["G"], r["Kb"]) == ("0.1", "8", "0.1"):
            r["tumbles"] = "5"
    with open(alone / "dataset.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    finished = [r for r in read_rows(pair) if r["status"] == "finished"]
    alone_rows = read_rows(alone)
    pairs = neighbour_pairs(finished, read_archive(pair / "series.h5"), alone_rows, read_archive(alone / "series.h5"))
    assert len(pairs) == 14
    # the same rod in both: every time shift is zero where the event exists
    assert all(p["first_tumble_pair"] == p["first_tumble_alone"] for p in pairs if np.isfinite(p["first_tumble_pair"]))
    map_path = neighbour_map(pairs, tmp_path / "neighbour_map.png", "F1 = F2")
    text = neighbour_section(pairs, map_path, tmp_path, "F1 = F2", alone)
    assert "changes the orbit class in 1 of 14 cases (7 %" in text and "and the tumble count in 2." in text
    assert "Of the tumble-count changes, 0 are by one tumble in an orbit complex both" in text and "; 2 are of another kind." in text
    # a complex orbit whose count moves by one is set apart as within the orbit's sensitivity
    nudged = [dict(p, class_pair="complex", class_alone="complex", tumbles_pair="4", tumbles_alone="5")
              if (p["L"], p["G"], p["Kb"]) == (0.1, 8, 0.1) else p for p in pairs]
    assert ("Of the tumble-count changes, 1 is by one tumble in an orbit complex both beside its neighbour and alone "
            "(G = 8: 1)") in neighbour_section(nudged, map_path, tmp_path, "F1 = F2", alone)
    assert "L = 0.2, G = 32, Kb = 0.05: rigid / complex" in text or "L = 0.2, G = 32, Kb = 0.05: c-shape / complex" in text
    assert "changes the class in 1 of 1 case of that block and in 0 of 13 elsewhere (100 % against 0 %)" in text
    paired_class = next(p["class_pair"] for p in pairs if (p["L"], p["G"], p["Kb"]) == (0.2, 32, 0.05))
    assert f"The changes, alone to beside the neighbour: complex to {paired_class} 1." in text
    n_complex = sum(p["class_pair"] == "complex" for p in pairs)
    assert f"complex {n_complex} / {n_complex + 1}." in text  # complex is the last class
    # one change in the 14: Fisher's exact test p = 1/14, not below 0.05; the shares by length
    assert ("With intervals: 1 of 1 (100 % [21, 100]) in the block, 0 of 13 (0 % [0, 23]) elsewhere; Fisher's exact "
            "test p = 0.071: the block does not stand out.") in text
    assert "By length, the class changes in 0 of " in text and " at L = 0.1; 1 of " in text
    # the same cases four times over: 4 of 4 in the block against 0 of 52, p = 1 / C(56, 4)
    assert "p = 2.7e-06: the block stands out, with more changes." in neighbour_section(pairs * 4, map_path, tmp_path, "F1 = F2", alone)
    # the claim is tested on the cases inside the beam model only, the others said to be left out
    text = neighbour_section(pairs, map_path, tmp_path, "F1 = F2", alone, {(0.1, 8, 0.1)})
    assert ("changes the class in 1 of 1 case of that block and in 0 of 12 elsewhere (100 % against 0 %), 1 case "
            "outside the beam model left out.") in text
    assert "of that block" not in neighbour_section(pairs, map_path, tmp_path, "F1 = F2", alone, {(0.2, 32, 0.05)})
    assert (tmp_path / "neighbour_map.png").stat().st_size > 5000


def test_a_median_shift_of_rounding_only_prints_as_zero():
    from tibm.study.markdown import median_shift

    assert median_shift([0.31 - 0.3 - 0.01, 2.2e-17, np.nan]) == "+0 (2)"  # two times read off the same instants
    assert median_shift([-0.0166, -0.02, 0.5]) == "-0.0166 (3)" and median_shift([np.nan]) == "-"


def test_interaction_report_of_an_arrangement_sweep(tmp_path, capsys):
    from tibm.study import build_interaction_report

    sweep = tmp_path / "arr"
    sweep.mkdir()
    entries = symmetric_sweep(sweep)  # 14 cases; now give them arrangements, F2 differing where offset > 0
    rows = list(csv.DictReader(open(sweep / "dataset.csv")))
    for i, r in enumerate(rows):
        case = int(r["case_id"][4:])
        off = 0.05 if case % 2 else 0.0
        sign = 1 if r["filament"] == "F1" else -1
        r.update(D=0.3 * sign, offset=off * sign, angle=-5.0, L_other=r["L"], Kb_other=r["Kb"], angle_other=-5.0)
        if off and r["filament"] == "F2":
            r["tumbles"] = str(int(r["tumbles"]) + 1)
    with open(sweep / "dataset.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for cid, (t, series, analysis) in entries.items():
        analysis["pair"] = {"min_gap_cells": 3.0 if int(cid[4:]) == 1 else 10.0, "near_contact": int(cid[4:]) == 1}
    write_archive(sweep / "series.h5", entries)
    report = build_interaction_report(sweep, sweep / "report", repeats=1, models=("DT",)).read_text()
    table = report.split("## F1 against F2, by arrangement")[1]
    assert "| offset | cases | class differs |" in table and "| 0 | 7 | 0 | 0 | 0 | 10 |" in table
    assert "| 0.05 | 7 | 0 | 7 | 1 | 10 |" in table
    assert "By offset alone" in table and "| 0.05 | 7 | 7 | 100 % [" in table and "| 0 | 7 | 0 | 0 % [" in table
    assert "## Does knowing the arrangement help predict the class?" in report and "| F1 | 14 | offset |" in report
    # the model on the arrangement inputs is saved beside the report and predict asks it
    assert "`arrangement_model.joblib` beside this report: F1 DT on (L, Kb, G, offset)" in report
    model = str(sweep / "report/arrangement_model.joblib")
    capsys.readouterr()
    assert main(["predict", "--length", "0.2", "--bending", "0.001", "--shear-rate", "8", "--offset", "0.05",
                 "--model", model]) == 0
    printed = capsys.readouterr()
    assert "F1: " in printed.out and "; DT on L, Kb, G, offset)" in printed.out and printed.err == ""
    # an arrangement the sweep did not vary is refused, naming the option; one outside the range is noted
    assert main(["predict", "--length", "0.2", "--bending", "0.001", "--shear-rate", "8", "--f2-bending", "0.01",
                 "--model", model]) == 2
    err = capsys.readouterr().err
    assert "F1: Kb_other = 0.01 (set by --f2-bending), but the model" in err and "Kb_other = Kb in every row" in err
    assert main(["predict", "--length", "0.2", "--bending", "0.001", "--shear-rate", "8", "--offset", "0.2",
                 "--model", model]) == 0
    assert "outside the training range: offset = 0.2 (trained on 0 to 0.05)" in capsys.readouterr().err
    # the neighbour's effect belongs to a sweep of the paper's arrangement: --alone here is refused
    assert main(["study", str(sweep), "--alone", str(sweep)]) == 2
    assert "is a sweep over arrangements" in capsys.readouterr().err


def test_accuracy_against_the_paper_counts_the_interval():
    from tibm.study.markdown import against_paper_best as _against_paper_best

    assert _against_paper_best(0.823, 0.75, 0.87).startswith("below the paper's best (0.889")
    assert _against_paper_best(0.889, 0.72, 0.96).startswith("level with")
    assert _against_paper_best(0.92, 0.85, 0.96).startswith("not clearly above")
    assert _against_paper_best(0.86, 0.80, 0.90).startswith("not clearly below")
    assert _against_paper_best(0.97, 0.93, 0.99).startswith("above")


def test_continuous_measures_of_a_jeffery_rod_and_of_a_material_line():
    """The measures beside the counts on orbits whose answers are known: a Jeffery rod of r_e = 5
    (half period pi (r_e + 1/r_e) / G; three half turns in the run) and a material line from -5 deg
    (the vertical at G t = cot 5 deg, then alignment: no period, the fit at its bound)."""
    from tibm.analysis.tumbling import JEFFERY_MAX_ASPECT_RATIO
    from tibm.study.statistics import continuous_measures
    from tibm.analytic import jeffery_angle

    G, L, t = 16.0, 0.2, np.linspace(0.0, 3.0, 601)
    s = np.linspace(-L / 2, L / 2, 20)
    unwrap = lambda th: np.unwrap(2 * th) / 2  # noqa: E731
    orbits = {"jeffery": unwrap(jeffery_angle(G * t, np.radians(-5.0), 5.0)),
              "line": np.arctan2(1.0, 1.0 / np.tan(np.radians(-5.0)) + G * t)}
    measures = {}
    for name, theta in orbits.items():
        X = np.stack([np.cos(theta)[:, None] * s, np.sin(theta)[:, None] * s], axis=-1)
        a = analyze_filament(t, X, shear_rate=G, mu=10.0, length=L, bending=1.0)
        entry = (t, [{k: v for k, v in filament_series(t, X).items() if k in ARCHIVED_SERIES}],
                 {"filaments": [{"name": "F1", **a}]})
        measures[name] = (a["orbit_class"], a["tumbles"]["count"], continuous_measures(entry, "F1", a["orbit_class"]))
    cls, count, m = measures["jeffery"]
    assert cls == "rigid" and count == 3
    assert abs(m["half_period"] / (np.pi * (5.0 + 0.2) / G) - 1.0) < 0.01 and abs(m["aspect_ratio"] / 5.0 - 1.0) < 0.01
    assert np.isnan(m["buckling"])
    cls, count, m = measures["line"]
    assert cls == "rigid" and count == 1
    assert abs(G * m["first_tumble"] - 1.0 / np.tan(np.radians(5.0))) < G * 0.005  # to the output spacing
    assert np.isnan(m["half_period"]) and m["aspect_ratio"] >= 0.99 * JEFFERY_MAX_ASPECT_RATIO


def test_bench_compares_the_measures_beside_the_counts_case_by_case(tmp_path):
    """bench's agreement section on two sweep folders: the same data agree in every measure; one
    case's tumble times 5 % later is the one first tumble outside 3 %."""
    import copy

    from tibm.bench.comparisons import bench_measures

    fast, fine = tmp_path / "fast", tmp_path / "fine"
    fast.mkdir()
    fine.mkdir()
    entries = symmetric_sweep(fast)
    symmetric_sweep(fine)
    moved = copy.deepcopy(entries)
    t, series, analysis = moved["case03"]
    f1 = analysis["filaments"][0]
    f1["tumbles"] = {**f1["tumbles"], "times": [1.05 * x for x in f1["tumbles"]["times"]]}
    for which, scale in ((entries, 1.0), (moved, 1.04)):  # a c-shape's mean time between tumbles, 4 % longer in fine
        f1 = which["case01"][2]["filaments"][0]
        f1["tumbles"] = {**f1["tumbles"], "mean_period": 0.5 * scale}
    write_archive(fast / "series.h5", entries)
    write_archive(fine / "series.h5", moved)
    row = bench_measures([("fast against fine", fast, fine)])[0]
    n = row["cases"]
    assert n == len(entries) and row["peak_turning"] == {"compared": n, "within": n, "max_rel": 0.0, "median_ratio": 1.0}
    first, half = row["first_tumble"], row["half_period"]
    assert first["within"] == first["compared"] - 1 and abs(first["max_rel"] - 0.05 / 1.05) < 1e-9
    assert half["compared"] == 1 and half["within"] == 0 and abs(half["max_rel"] - 0.04 / 1.04) < 1e-9
    assert abs(half["median_ratio"] - 1 / 1.04) < 1e-12  # fast / fine


def test_the_papers_claims_are_checked_one_by_one():
    from tibm.study.claims import paper_claims

    def r(label):
        return {"orbit_class": label}

    rows = {(0.1, 8, kb): r("rigid") for kb in (0.1, 0.5, 1.0)} | {(0.1, 8, 1e-4): r("complex")}
    rows |= {(0.3, 32, 1e-4): r("complex"), (0.3, 32, 0.5): r("c-shape"), (0.3, 32, 1.0): r("c-shape"),
             (0.3, 8, 0.5): r("springy"), (0.3, 16, 0.5): r("springy"), (0.3, 16, 0.01): r("c-shape")}
    # the paper's counts read as full turns (twice its count of our half turns), and one case missing
    counts = {(0.1, 32, 0.05): 8, (0.2, 32, 0.05): 4, (0.3, 32, 0.05): 2, (0.1, 32, 0.025): 3, (0.1, 16, 0.025): 3}
    table = paper_claims(rows, counts)
    assert "| G = 8, L = 0.1 is mostly rigid (Figs. 3-4) | rigid most common, rigid 3 of 4 | holds |" in table
    assert "| G = 32, L = 0.3 is mostly complex (Figs. 3-4) | c-shape most common, complex 1 of 3 | does not hold |" in table
    assert "at L = 0.1, 0.2, 0.3: 4, 2, 1 | our tumbles by t = 2: 8, 4, 2 | counts holds, order holds |" in table
    assert "at G = 32, 16, 8: 4, 2, 1 | our tumbles by t = 2: 3, 3, - | counts no case, order no case |" in table
    assert "| L = 0.3, G = 8, Kb = 0.5 is rigid (Fig. 2) | springy | does not hold |" in table
    assert "| L = 0.3, G = 16, Kb = 0.5 is springy (Fig. 2) | springy | holds |" in table
    assert "| L = 0.3, G = 16, Kb = 0.01 is c-shape / s-shape / complex (Fig. 2) | c-shape | holds |" in table
    counts[0.1, 8, 0.025] = 1  # all there, the order right, the counts not the paper's
    assert "at G = 32, 16, 8: 4, 2, 1 | our tumbles by t = 2: 3, 3, 1 | counts does not hold, order does not hold |" \
        in paper_claims(rows, counts)
    counts[0.1, 32, 0.025] = 5
    assert "at G = 32, 16, 8: 4, 2, 1 | our tumbles by t = 2: 5, 3, 1 | counts does not hold, order holds |" \
        in paper_claims(rows, counts)
    # cases outside the beam model: no claim drawn from them; a block is judged on its other cases
    outside = {(0.1, 8, 1e-4), (0.3, 32, 1e-4), (0.1, 32, 0.025)}
    table = paper_claims(rows, counts, outside)
    assert "| G = 8, L = 0.1 is mostly rigid (Figs. 3-4) | rigid most common, rigid 3 of 3 (and 1 outside the model) | holds |" in table
    assert "complex 0 of 2 (and 1 outside the model) | does not hold |" in table
    assert "at G = 32, 16, 8: 4, 2, 1 | our tumbles by t = 2: 5, 3, 1 | counts outside the model, order outside the model |" in table
    assert "at L = 0.1, 0.2, 0.3: 4, 2, 1 | our tumbles by t = 2: 8, 4, 2 | counts holds, order holds |" in table
    # F2 against F1 (Figs. 9-10: 6, 4 against 4, 2): the symmetric set-up's F2 is F1's image
    same = {f: {(0.1, 32, 0.05): 4, (0.2, 32, 0.05): 2} for f in ("F1", "F2")}
    assert ("| F2 tumbles more than F1 at G = 32, Kb = 0.05 (Figs. 9-10): at L = 0.1, 0.2, F2 6, 4 against F1 4, 2 "
            "| our tumbles by t = 2: F2 4, 2 against F1 4, 2 | does not hold |") in paper_claims(rows, counts, by_filament=same)
    more = {"F1": same["F1"], "F2": {(0.1, 32, 0.05): 6, (0.2, 32, 0.05): 3}}
    assert "F2 6, 3 against F1 4, 2 | holds |" in paper_claims(rows, counts, by_filament=more)
    assert "F2 -, - against F1 4, 2 | no case |" in paper_claims(rows, counts, by_filament={"F1": same["F1"]})
    # the neighbour's effect in the L ~ 0.2, G ~ 32 block against elsewhere, Fisher's exact test
    assert "in 5 of 6" in paper_claims(rows, counts, interaction=(5, 6, 3, 100)) and \
        "| holds |" in paper_claims(rows, counts, interaction=(5, 6, 3, 100)).splitlines()[-1]
    assert paper_claims(rows, counts, interaction=(1, 6, 10, 100)).splitlines()[-1].endswith("| does not hold |")
    # the energy bands (Fig. 13: F1's 2, 6, 14 at G = 8, 16, 32; F1 more than F2 at G = 32), at the levels 0.05, 0.1, 0.2
    keys = [(0.3, G, 0.01) for G in (8, 16, 32)]
    bands = {"F1": dict(zip(keys, ([1, 2, 2], [1, 1, 1], [2, 2, 3]))), "F2": dict(zip(keys, ([1, 2, 2], [1, 1, 1], [2, 2, 3])))}
    table = paper_claims(rows, counts, bands=bands)
    assert ("at G = 8, 16, 32, 2, 6, 14 | our bands over the run (Kb = 0.01, level 0.1): 2, 1, 2; at levels 0.05-0.2: "
            "1-2, 1-1, 2-3 | counts does not hold, order does not hold |") in table
    assert "| F1 2 against F2 2 (Kb = 0.01; at levels 0.05-0.2: 2-3 against 2-3) | does not hold |" in table
    rising = {"F1": dict(zip(keys, ([2, 2, 2], [5, 6, 6], [12, 14, 15]))), "F2": dict(zip(keys, ([2, 2, 2], [3, 3, 3], [4, 5, 5])))}
    table = paper_claims(rows, counts, bands=rising)
    assert "level 0.1): 2, 6, 14; at levels 0.05-0.2: 2-2, 5-6, 12-15 | counts holds, order holds |" in table
    assert "| F1 14 against F2 5 (Kb = 0.01; at levels 0.05-0.2: 12-15 against 4-5) | holds |" in table
    assert "counts outside the model, order outside the model |" in paper_claims(rows, counts, {(0.3, 16, 0.01)}, bands=rising)
    assert "our bands over the run (Kb = 0.01, level 0.1): 2, -, 14" in paper_claims(
        rows, counts, bands={"F1": {k: v for k, v in rising["F1"].items() if k != keys[1]}})
    from tibm.study.claims import interaction_counts

    pair = lambda L, G, Kb, changed: {"L": L, "G": G, "Kb": Kb, "class_pair": "c-shape",  # noqa: E731
                                      "class_alone": "complex" if changed else "c-shape"}
    pairs = [pair(0.2, 32, 1e-4, True), pair(0.2, 32, 0.01, True), pair(0.2, 32, 0.1, False),
             pair(0.1, 8, 0.01, True), pair(0.1, 8, 0.1, False), pair(0.3, 16, 1e-4, True)]
    assert interaction_counts(pairs) == (2, 3, 2, 3)
    assert interaction_counts(pairs, {(0.2, 32, 1e-4), (0.3, 16, 1e-4)}) == (1, 2, 1, 2)  # inside the model only
    only_outside = {k: v for k, v in rows.items() if k == (0.3, 32, 1e-4)}
    assert "| G = 32, L = 0.3 is mostly complex (Figs. 3-4) | - (and 1 outside the model) | outside the model |" \
        in paper_claims(only_outside, counts, outside)
