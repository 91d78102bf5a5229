"""What a fixed dt or a grid risks, said before the run: the two-stage step's advective stability
estimate against the step itself, the warnings and the memory refusal."""

import numpy as np
import pytest

from tibm import resources
from tibm.cli import main
from tibm.scene_file import load_scene, validate_scene
from tibm.stability import advection_stability_limit, dt_warnings, stability_estimates, two_stage_amplification
from tibm.timestep import TwoStageIB

CHANNEL = {"domain": {"lx": 2.0, "ly": 0.5, "nx": 64, "ny": 16}, "fluid": {"rho": 1.0, "mu": 0.01},
           "flow": {"shear_rate": 16.0}, "time": {"t_end": 10.0, "dt": 1e-3}, "output": {"interval": 0.01},
           "render": "off"}


def test_the_amplification_has_the_closed_forms_of_its_limits():
    # no viscosity: |g|^2 = 1 + c^4 sin^4 / 4, largest at theta = pi / 2
    assert two_stage_amplification(0.5, 0.0) == pytest.approx(np.sqrt(1 + 0.5**4 / 4), rel=1e-6)
    # no advection: the viscous modes decay
    assert two_stage_amplification(0.0, 100.0) <= 1.0
    # strong viscosity: stable while u^2 dt / nu < 2, whatever the CFL number
    assert advection_stability_limit(4.0, 10.0, 2 / 512) == pytest.approx(2 * 10.0 / 4.0**2, rel=2e-2)


def test_the_estimate_separates_a_stable_from_a_diverging_step():
    scene = validate_scene(CHANNEL)
    limit = stability_estimates(scene)["advection (two-stage step)"]
    exact = 16.0 * 0.5 * (np.arange(16) + 0.5) / 16 - 4.0  # the shear profile, steady
    for factor, diverges in ((0.8, False), (2.0, True)):
        s = TwoStageIB(scene)
        rng = np.random.default_rng(0)
        s.u += 1e-6 * rng.standard_normal(s.u.shape)
        with np.errstate(all="ignore"):
            for _ in range(400):
                s.step(factor * limit)
            deviation = np.max(np.abs(s.u - exact[None, :]))
        assert (not np.isfinite(deviation) or deviation > 1.0) == diverges, (factor, deviation)


def test_a_fixed_dt_above_the_estimate_warns_and_the_paper_scenes_do_not(scenes_dir, tmp_path, capsys):
    for name in ("paper_cshape", "paper_rigid", "paper_springy", "paper_single", "demo"):
        scene = load_scene(scenes_dir / f"{name}.yaml")
        assert dt_warnings(scene, scene.time.dt) == [], name
    code = main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path / "run"), "--quiet", "--set", "fluid.mu=0.01",
                 "--set", "time.dt=5e-3", "--set", "time.t_end=0.005", "--set", "render=off"])
    err = capsys.readouterr().err
    assert code == 0
    assert ("warning: time.dt = 0.005 is above the stability estimate of advection (two-stage step), 0.0037; "
            "expect the run to diverge, or use time.dt <= 0.0037") in err


def test_a_grid_beyond_the_memory_is_refused_and_a_long_run_announced(scenes_dir, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(resources, "available_memory", lambda: 16.0e9)
    code = main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path / "big"), "--quiet",
                 "--set", "domain.nx=4096", "--set", "domain.ny=1024"])
    assert code == 2
    assert capsys.readouterr().err == (
        "error: domain.nx x domain.ny = 4096 x 1024 needs about 190.0 GB of memory (188.6 GB of them the implicit "
        "coupling's grid responses, which grow as nx ny^2), the machine has 16.0 GB available; use a coarser grid\n")
    assert not (tmp_path / "big" / "summary.json").exists()  # refused before anything is written
    # the responses: 3 x 3 kinds of nx x (ny + 1) numbers for each row the filaments can reach
    scene = load_scene(scenes_dir / "demo.yaml", ["domain.nx=4096", "domain.ny=1024"])
    rows = resources.responses_bytes(scene) / (9 * 4096 * 1025 * 8)
    assert rows == int(rows) and 0.5 * 1025 < rows < 0.7 * 1025
    assert resources.responses_bytes(load_scene(scenes_dir / "demo.yaml", ["ib.coupling=explicit"])) == 0
    monkeypatch.setattr(resources, "LONG_RUN_S", 1e-3)
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path / "long"), "--quiet",
                 "--set", "time.t_end=0.001", "--set", "render=off"]) == 0
    assert "warning: domain.nx x domain.ny = 256 x 64 and 10 steps of dt = 0.0001: at least 0 s on a machine" in capsys.readouterr().err
