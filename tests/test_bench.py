"""The benchmark runs and writes its report (timings are not asserted: machines are noisy)."""

import json
from pathlib import Path

from tibm.bench.cli import main as bench_main
from tibm.sweep import load_sweep

SWEEP = Path(__file__).resolve().parents[1] / "scenes" / "paper_sweep.yaml"


def test_bench_smoke(tmp_path):
    code = bench_main(["--grids", "32x8", "--steps", "3", "--only", "step,case,pressure,stability",
                       "--case", f"{SWEEP}:quick:116", "--case-t-end", "0.004", "--case-repeats", "2", "--stability-cases", "corners",
                       "--stability-grid", "32x8", "--stability-steps", "5", "--out", str(tmp_path)])
    assert code == 0
    report = json.loads((tmp_path / "bench.json").read_text())
    step = report["step"]["rows"][0]
    assert step["grid"] == "32x8" and step["ms_per_step"] > 0 and step["ratio_to_laplacian"] > 0
    assert set(step["parts_ms"]) >= {"advection", "FFTs (4 a stage)", "viscous + pressure solve (Fourier space)",
                                     "IB spread + interpolation", "filament forces", "preconditioner: solves, factorisations, mobility (amortised)", "output (amortised)"}
    case = report["case"]
    assert case["grid"] == "256x64" and case["params"]["filaments.*.length"] == 0.3 and len(case["runs"]) == 2
    steps = round(0.004 / load_sweep(SWEEP, "quick").cases[116].scene.time.dt)  # to --case-t-end
    assert all(r["status"] == "finished" and r["steps"] == steps and r["wall_s"] > 0 for r in case["runs"])
    assert {r["solver"] for r in report["pressure"]["rows"]} == {"fft", "cg", "jacobi"}
    assert all(r["relative_divergence"] < 1e-9 for r in report["pressure"]["rows"] if r["converged"])
    assert len(report["stability"]["rows"]) == 12 and (tmp_path / "stability_map.png").exists()
    text = (tmp_path / "bench.md").read_text()
    assert "Time per step" in text and "One case, whole" in text


def test_agreement_and_change_tables_from_datasets(tmp_path):
    """Cases matched by (L, G, Kb) across two datasets; differences listed, classes counted."""
    import csv

    from tibm.bench.comparisons import bench_agreement, bench_changes
    from tibm.bench.sections import render_markdown

    def dataset(name, rows):
        path = tmp_path / f"{name}.csv"
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["case_id", "status", "filament", "L", "Kb", "G", "orbit_class", "tumbles"])
            for i, (L, cls, n) in enumerate(rows):
                for f in ("F1", "F2"):
                    w.writerow([f"{name}{i}", "finished", f, L, 0.01, 16, cls, n])
        return str(path)

    before = dataset("before", [(0.1, "rigid", 1), (0.2, "springy", 1), (0.3, "complex", 2)])
    after = dataset("after", [(0.1, "rigid", 1), (0.2, "c-shape", 1), (0.3, "complex", 1)])
    agree = bench_agreement((("after against before", (after,), (before,)),))[0]
    assert (agree["cases"], agree["class_agree"], agree["tumbles_agree"]) == (3, 2, 2)
    change = bench_changes((("tier", before, after),))[0]
    assert (change["class_changed"], change["tumbles_changed"]) == (1, 1)
    assert [(d["L"], d["before"], d["after"]) for d in change["changed"]] == [
        (0.2, ("springy", 1), ("c-shape", 1)), (0.3, ("complex", 2), ("complex", 1))]
    assert change["before"]["springy"] == 1 and change["after"]["springy"] == 0 and change["after"]["c-shape"] == 1
    neighbour = bench_changes((("a model", before, after),))[0]  # "before" as the filament alone
    md = render_markdown({"machine": "m", "arch": "cpu", "precision": "f64",
                          "agreement": {"date": "d", "rows": [agree], "changes": [change], "neighbour": [neighbour]}})
    assert "| tier | 3 | 1 | 1 | 1 -> 1 | 1 -> 0 | 0 -> 1 | 0 -> 0 | 1 -> 1 |" in md
    assert "| a model | 3 | 1 | 1 | 1 -> 1 | 1 -> 0 | 0 -> 1 | 0 -> 0 | 1 -> 1 |" in md.split("The neighbour's effect")[1]


def test_agreement_of_an_arrangement_sweep_matches_both_filaments_by_case(tmp_path):
    """F2's row (D and offset negated, its own L) is matched to the other dataset's F2 of the same
    arrangement, and whether F1 and F2 differ is compared case by case."""
    import csv

    from tibm.bench.comparisons import bench_agreement
    from tibm.bench.sections import render_markdown

    def dataset(name, cases):
        path = tmp_path / f"{name}.csv"
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["case_id", "status", "filament", "L", "Kb", "G", "orbit_class", "tumbles",
                        "D", "offset", "angle", "L_other", "Kb_other", "angle_other"])
            for i, (offset, f1, f2) in enumerate(cases):
                w.writerow([f"{name}{i}", "finished", "F1", 0.2, 0.01, 16, *f1, 0.3, offset, -5, 0.2, 0.01, -5])
                w.writerow([f"{name}{i}", "finished", "F2", 0.2, 0.01, 16, *f2, -0.3, -offset, -5, 0.2, 0.01, -5])
        return str(path)

    quick = dataset("quick", [(0.0, ("c-shape", 1), ("c-shape", 1)), (0.02, ("c-shape", 1), ("springy", 1)),
                              (0.05, ("complex", 3), ("complex", 2))])
    full = dataset("full", [(0.0, ("c-shape", 1), ("c-shape", 1)), (0.02, ("c-shape", 1), ("c-shape", 1)),
                            (0.05, ("complex", 3), ("complex", 1))])
    row = bench_agreement((("quick against full", (quick,), (full,), ("F1", "F2")),))[0]
    assert (row["cases"], row["class_agree"], row["tumbles_agree"]) == (6, 5, 5)
    assert (row["pairs"], row["split_fast"], row["split_fine"], row["split_agree"]) == (3, 2, 1, 2)
    assert [(d["arrangement"], d["filament"]) for d in row["differ"]] == [({"offset": 0.02}, "F2"), ({"offset": 0.05}, "F2")]
    md = render_markdown({"machine": "m", "arch": "cpu", "precision": "f64", "agreement": {"date": "d", "rows": [row]}})
    assert "| quick against full | 3 | 2 | 1 | 2 |" in md and "0.2, 16, 0.01, offset 0.02, F2: springy 1 / c-shape 1" in md
