"""The benchmark runs and writes its report (timings are not asserted: machines are noisy)."""

import json
from pathlib import Path

from tibm.bench import main as bench_main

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
    assert all(r["status"] == "finished" and r["steps"] == 10 and r["wall_s"] > 0 for r in case["runs"])
    assert {r["solver"] for r in report["pressure"]["rows"]} == {"fft", "cg", "jacobi"}
    assert all(r["relative_divergence"] < 1e-9 for r in report["pressure"]["rows"] if r["converged"])
    assert len(report["stability"]["rows"]) == 12 and (tmp_path / "stability_map.png").exists()
    text = (tmp_path / "bench.md").read_text()
    assert "Time per step" in text and "One case, whole" in text
