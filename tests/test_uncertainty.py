"""The study's grid uncertainty (tibm.study.uncertainty): the acceptance of the study tier
against a finer grid, and the GCI carried to each class, on measures made up to be known."""

import itertools
import math

import pytest

from tibm.study.uncertainty import acceptance, case_gci, class_uncertainty

CASES = list(itertools.product((0.1, 0.2, 0.3), (16.0, 32.0), (1e-4, 1e-3, 0.01, 0.1)))  # check_sweep.yaml's 24
WIDTH = 0.016  # (Kb / mu G)^(1/3) below it: Kb = 1e-4 at G = 16 and 32, Kb = 1e-3 at G = 32


def measures(k, scale=1.0, peak=None):
    L, G, Kb = k
    cls = "rigid" if Kb >= 0.01 else "complex"
    return {"class": cls, "tumbles": 2, "mu": 10.0, "first_tumble": 0.7 * scale, "half_period": 0.5 * scale,
            "aspect_ratio": 3.0 * scale if cls == "rigid" else math.nan, "peak_turning": peak if peak is not None else 10.0 * scale}


def test_the_study_tier_is_accepted_against_the_finer_grid_by_the_criteria():
    coarse = {k: measures(k) for k in CASES}
    fine = {k: measures(k, 1.02) for k in CASES}  # everything 2 % off: within 3 %
    fine[CASES[0]]["class"] = "springy"  # one class and two tumble counts differ: 23 and 22 of 24
    fine[CASES[1]]["tumbles"] = fine[CASES[2]]["tumbles"] = 3
    small = (0.1, 16.0, 0.1)
    coarse[small]["peak_turning"], fine[small]["peak_turning"] = 1.50, 1.62  # below 2 deg: 0.12 deg off, > 0.1
    far = (0.1, 32.0, 1e-4)  # outside the beam model: its 50 % difference is not counted
    fine[far]["first_tumble"] = 1.5 * coarse[far]["first_tumble"]
    a = acceptance(coarse, fine, WIDTH)
    assert a["cases"] == 24 and len(a["outside"]) == 9 and far in a["outside"]
    assert (a["class_agree"], a["tumbles_agree"], a["counts_pass"]) == (23, 22, True)
    first = a["first_tumble"]["relative"]
    assert first["compared"] == 15 and first["within"] == 15 and first["worst"] == pytest.approx(0.02 / 1.02)
    peak = a["peak_turning"]
    assert peak["small"] == {"compared": 1, "within": 0, "worst": pytest.approx(0.12),
                             "failing": [{"case": list(small), "study": 1.50, "fine": 1.62}]}
    assert peak["relative"]["compared"] == 14 and peak["relative"]["within"] == 14
    assert a["aspect_ratio"]["relative"]["compared"] == 12  # rigid cases inside the model only
    fine[CASES[3]]["class"] = "springy"  # a second class differs: 22 of 24 fails
    assert not acceptance(coarse, fine, WIDTH)["counts_pass"]
    fine = {k: measures(k, 1.04) for k in CASES}  # 4 % off: outside 3 % everywhere it is compared
    assert acceptance(coarse, fine, WIDTH)["half_period"]["relative"]["within"] == 0


def test_the_gci_of_each_class_is_the_largest_of_its_check_cases_inside_the_model():
    """Measures converging at second order on 512, 768, 1024 (v = v0 (1 + c n^-2)): each case's
    GCI of the study-tier value is 1.25 |v_512 - v0| / v_512; a class takes its largest, and the
    cases outside the beam model are left out."""
    c = {k: 2e4 * (1 + CASES.index(k)) / 24 for k in CASES}  # a different error per case

    def grid(n):
        return {k: {**measures(k), **{m: v * (1 + c[k] * n ** -2.0) for m, v in measures(k).items()
                                     if m in ("first_tumble", "half_period", "aspect_ratio", "peak_turning")}}
                for k in CASES}

    grids = [(512, grid(512)), (768, grid(768)), (1024, grid(1024))]
    gcis = case_gci(grids)
    k = (0.2, 16.0, 0.01)
    g = gcis[k]["first_tumble"]
    assert g["order"] == pytest.approx(2.0, rel=1e-6) and g["limit"] == pytest.approx(0.7, rel=1e-9)
    v512 = grids[0][1][k]["first_tumble"]
    assert g["gci"][0] == pytest.approx(1.25 * (v512 - 0.7) / v512, rel=1e-6)
    assert "aspect_ratio" not in gcis[(0.1, 16.0, 1e-4)]  # complex: no Jeffery fit
    per_class = class_uncertainty(gcis, grids[0][1], WIDTH)
    rigid = [k for k in CASES if k[2] >= 0.01]
    inside_complex = [k for k in CASES if k[2] == 1e-3 and k[1] == 16.0]
    assert per_class["rigid"]["first_tumble"]["cases"] == len(rigid) == 12
    assert per_class["rigid"]["first_tumble"]["gci"] == pytest.approx(max(gcis[k]["first_tumble"]["gci"][0] for k in rigid))
    assert per_class["complex"]["first_tumble"]["cases"] == len(inside_complex) == 3  # the other 9 are outside
    assert per_class["complex"]["first_tumble"]["gci"] == pytest.approx(
        max(gcis[k]["first_tumble"]["gci"][0] for k in inside_complex))


def test_bench_reads_the_acceptance_and_the_gci_from_sweep_folders(tmp_path):
    """bench --only agreement on three sweep folders of the same check cases (the same runs on
    each: every measure agrees and its GCI is 0), their sweep.json recording the width."""
    from test_study import symmetric_sweep

    from tibm.bench.acceptance import bench_acceptance, markdown_acceptance

    cases = [(L, G, kb) for L in (0.1, 0.2, 0.3) for G in (16, 32) for kb in (1e-3, 0.1)]
    folders = []
    for name, ny in (("study", 128), ("mid", 192), ("fine", 256)):
        folder = tmp_path / name
        folder.mkdir()
        symmetric_sweep(folder, cases=cases, t_end=1.0)
        (folder / "sweep.json").write_text(
            f'{{"name": "check", "tier": "t", "grid_and_step": {{"domain.ny": [{ny}]}}, "filament_model": '
            '{"ib.delta": ["gaussian"], "ib.width": [0.016], "ib.cross_section": ["rotlet"]}}')
        folders.append(folder)
    acc = bench_acceptance(folders)
    a = acc["acceptance"]
    assert (a["cases"], a["class_agree"], a["tumbles_agree"]) == (12, 12, 12) and len(a["outside"]) == 3
    assert all(g["gci"] == 0.0 for per in acc["uncertainty"]["by_class"].values() for g in per.values())
    assert acc["uncertainty"]["grids"][1] == f"{folders[1].as_posix()} (192 across)"
    md = "\n".join(markdown_acceptance(acc))
    assert "| classes | 12 of 12 | >= 23 of 24 |" in md and "(0.1, 32, 0.001), (0.2, 32, 0.001), (0.3, 32, 0.001)" in md
    assert "## Grid uncertainty of the study tier by class" in md and "| rigid | " in md
    assert bench_acceptance([tmp_path / "none", folders[1], folders[2]]) is None  # before the sweeps have run
    only_two = bench_acceptance([folders[0], tmp_path / "none", folders[2]])  # the middle grid not yet run
    assert only_two["acceptance"]["class_agree"] == 12 and "uncertainty" not in only_two
