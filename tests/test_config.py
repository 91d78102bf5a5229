"""Scene files: defaults, float spellings, --set overrides, and bad scenes that must exit 2."""

import re
import subprocess
import sys

import pytest

from tibm.cli import main
from tibm.config import SceneError
from tibm.scene_file import load_scene, parse_yaml, scene_to_yaml, validate_scene

BARE = """
domain: {lx: 2.0, ly: 0.5, nx: 32, ny: 8}
filaments:
  - {center: [0.8, 0.25], length: 0.2, angle: 5}
time: {t_end: 1e-3, dt: 1e-4}
"""
GOOD = BARE + "ib: {delta: peskin4}\n"  # a grid this coarse resolves no filament width: the 4-point kernel


def write(tmp_path, text, name="scene.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_defaults_and_float_spellings(tmp_path):
    s = load_scene(write(tmp_path, GOOD))
    assert s.name == "scene"
    assert s.time.t_end == 1e-3 and isinstance(s.time.dt, float)
    assert s.fluid.mu == 10.0 and s.solver.pressure == "fft" and s.ib.coupling == "implicit"
    assert load_scene(write(tmp_path, BARE), ["domain.nx=256", "domain.ny=64", "ib.width=0.04"]).ib.delta == "gaussian"
    assert s.filaments[0].points == 100 and s.backend.precision == "f64"
    assert s.wall_speeds == (-0.5 * 16.0 * 0.5, 0.5 * 16.0 * 0.5)
    for text, value in (("5E4", 5e4), (".5", 0.5), ("-2.5e-3", -2.5e-3), ("1.0e-5", 1e-5), ("3", 3)):
        assert parse_yaml(text) == value


def test_resolved_scene_round_trips(tmp_path):
    s = load_scene(write(tmp_path, GOOD))
    again = load_scene(write(tmp_path, scene_to_yaml(s), "resolved.yaml"))
    assert again.model_dump() == {**s.model_dump()}


def test_set_overrides(tmp_path):
    s = load_scene(write(tmp_path, GOOD), ["flow.shear_rate=32", "filaments.0.bending=0.01", "solver.pressure=cg",
                                           "output.interval=2e-3"])
    assert s.flow.shear_rate == 32 and s.filaments[0].bending == 0.01 and s.solver.pressure == "cg"
    assert s.output.interval == 2e-3
    with pytest.raises(SceneError, match="filaments.3"):
        load_scene(write(tmp_path, GOOD), ["filaments.3.bending=1"])
    two = GOOD.replace("angle: 5}", "angle: 5}\n  - {center: [1.2, 0.25], length: 0.2, angle: 5}")
    s = load_scene(write(tmp_path, two), ["filaments.*.bending=0.02", "filaments.1.angle=-3"])
    assert [f.bending for f in s.filaments] == [0.02, 0.02] and [f.angle for f in s.filaments] == [5, -3]
    with pytest.raises(SceneError, match=r"--set flow\.\*\.x: 'flow' is not a non-empty list, so '\*' matches nothing"):
        load_scene(write(tmp_path, GOOD), ["flow.*.x=1"])


BAD = {
    "unknown key": ("domain: {lx: 2.0, ly: 0.5, nx: 32, ny: 8, nz: 4}\ntime: {t_end: 1, dt: 0.1}", "domain.nz", "allowed keys: lx, ly, nx, ny"),
    "wrong type": ("domain: {lx: 2.0, ly: 0.5, nx: 32.5, ny: 8}\ntime: {t_end: 1, dt: 0.1}", "domain.nx", "32.5"),
    "string number": ("domain: {lx: two, ly: 0.5, nx: 32, ny: 8}\ntime: {t_end: 1, dt: 0.1}", "domain.lx", "'two'"),
    "negative length": (GOOD.replace("length: 0.2", "length: -0.2"), "filaments.0.length", "greater than 0"),
    "outside domain": (GOOD.replace("[0.8, 0.25]", "[0.8, 0.7]"), "filaments.0.center", "inside the domain"),
    "near wall": (GOOD.replace("angle: 5", "angle: 80").replace("length: 0.2", "length: 0.3"), "filaments.0", "from the walls"),
    "nx <= 0": (GOOD.replace("nx: 32", "nx: 0"), "domain.nx", "greater than 0"),
    "odd nx": (GOOD.replace("nx: 32", "nx: 33"), "domain.nx", "even"),
    "unknown solver": (GOOD + "solver: {pressure: multigrid}\n", "solver.pressure", "'fft', 'cg' or 'jacobi'"),
    "unknown delta": (BARE + "ib: {delta: gauss}\n", "ib.delta", "'gaussian', 'peskin4' or 'cosine4'"),
    "width of a grid-tied kernel": (BARE + "ib: {delta: peskin4, width: 0.05}\n", "ib.width", "only ib.delta: gaussian"),
    "width the grid cannot resolve": (BARE + "ib: {delta: gaussian, width: 0.05}\n", "ib.width",
                                      "use domain.nx >= 160 and domain.ny >= 40, or a width >= 0.25"),
    "missing section": ("domain: {lx: 2.0, ly: 0.5, nx: 32, ny: 8}\n", "time", "required"),
    "unreadable yaml": ("domain: {lx: 2.0, ly: [0.5\ntime: 3", "scene.yaml", "not valid YAML"),
    "not a mapping": ("- 1\n- 2\n", "scene", "mapping"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_scene_exits_2_naming_the_key(tmp_path, capsys, case):
    text, key, hint = BAD[case]
    code = main([str(write(tmp_path, text)), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert key in err and hint in err, err
    assert "Traceback" not in err


def test_missing_file_exits_2(tmp_path, capsys):
    assert main([str(tmp_path / "nope.yaml")]) == 2
    assert capsys.readouterr().err == f"error: {tmp_path / 'nope.yaml'}: no such scene file\n"


def test_a_bad_override_is_blamed_on_the_override_not_the_file(tmp_path, capsys, scenes_dir):
    demo = scenes_dir / "demo.yaml"
    assert main([str(demo), "--out", str(tmp_path), "--set", "flow.shear_rate=abc"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: --set flow.shear_rate=abc: not valid for scene {demo}:\n")
    assert "flow.shear_rate: got 'abc'" in err and "scene file" not in err
    bad = write(tmp_path, BARE.replace("nx: 32", "nx: -1"))
    assert main([str(bad), "--out", str(tmp_path), "--set", "flow.shear_rate=8"]) == 2
    assert capsys.readouterr().err.startswith(f"error: scene file {bad} is not valid:\n  domain.nx")


def test_several_problems_one_line_each(tmp_path):
    text = BARE.replace("nx: 32", "nx: -1").replace("length: 0.2", "length: 0") + "ib: {delta: x}\n"
    with pytest.raises(SceneError) as exc:
        load_scene(write(tmp_path, text))
    keys = [line.split(":")[0] for line in exc.value.problems]
    assert {"domain.nx", "filaments.0.length", "ib.delta"} <= set(keys)


def test_bad_scene_in_a_real_process_has_no_traceback(tmp_path):
    p = write(tmp_path, GOOD.replace("nx: 32", "nx: -4"))
    proc = subprocess.run([sys.executable, "-m", "tibm", str(p)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "domain.nx: got -4" in proc.stderr and "Traceback" not in proc.stderr


def test_validate_scene_rejects_taylor_green_with_walls():
    data = parse_yaml(GOOD)
    data["flow"] = {"initial": "taylor-green"}
    with pytest.raises(SceneError, match="boundary.y: periodic"):
        validate_scene(data)


def test_arch_cuda_runs_on_a_gpu_or_exits_2_without_one(tmp_path, capsys):
    from tibm.backend import _has_cuda

    args = [str(write(tmp_path, GOOD)), "--arch", "cuda", "--quiet", "--out", str(tmp_path / "run")]
    if _has_cuda():
        proc = subprocess.run([sys.executable, "-m", "tibm", *args], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
    else:
        assert main(args) == 2
        assert "no CUDA device" in capsys.readouterr().err


def test_stretching_auto_resolves_from_the_tension_scale(tmp_path):
    """auto: Ks = max(1e4, mu G L / 0.005); a number given is kept; periodic y has no shear."""
    s = load_scene(write(tmp_path, GOOD))  # default auto, mu G L = 10 * 16 * 0.2 = 32: the floor
    assert s.filaments[0].stretching == 1.0e4
    s = load_scene(write(tmp_path, GOOD), ["flow.shear_rate=32", "filaments.0.length=0.3"])
    assert s.filaments[0].stretching == pytest.approx(10 * 32 * 0.3 / 0.005)  # 19,200
    s = load_scene(write(tmp_path, GOOD), ["flow.shear_rate=-32", "filaments.0.length=0.3", "fluid.mu=20"])
    assert s.filaments[0].stretching == pytest.approx(20 * 32 * 0.3 / 0.005)
    s = load_scene(write(tmp_path, GOOD), ["flow.shear_rate=32", "filaments.0.length=0.3",
                                           "filaments.0.stretching=5000"])
    assert s.filaments[0].stretching == 5000.0
    s = load_scene(write(tmp_path, GOOD), ["flow.shear_rate=64", "filaments.0.length=0.3", "boundary.y=periodic"])
    assert s.filaments[0].stretching == 1.0e4
    assert "stretching: 19200.0" in scene_to_yaml(
        load_scene(write(tmp_path, GOOD), ["flow.shear_rate=32", "filaments.0.length=0.3"]))
    with pytest.raises(SceneError, match="filaments.0.stretching"):
        load_scene(write(tmp_path, GOOD), ["filaments.0.stretching=-1"])


@pytest.mark.parametrize("grid, length", [((256, 64), 0.1), ((512, 128), 0.1), ((512, 128), 0.3)])
def test_points_auto_with_a_width_spaces_the_points_by_one_and_a_half_sigma_on_any_grid(tmp_path, grid, length):
    s = load_scene(write(tmp_path, BARE), [f"domain.nx={grid[0]}", f"domain.ny={grid[1]}", "filaments.0.points=auto",
                                           f"filaments.0.length={length}", "ib.width=0.032"])
    link, n = 1.5 * 0.032 / 4, s.filaments[0].points
    assert length / (n - 1) <= link < length / (n - 2)  # the fewest with links <= 1.5 sigma, whatever the grid
    assert n == {0.1: 10, 0.3: 26}[length]


@pytest.mark.parametrize("grid, length, expected", [((512, 128), 0.1, 53), ((256, 64), 0.1, 27), ((256, 64), 0.3, 78)])
def test_points_auto_makes_links_of_at_most_half_a_cell(tmp_path, grid, length, expected):
    s = load_scene(write(tmp_path, GOOD), [f"domain.nx={grid[0]}", f"domain.ny={grid[1]}", "filaments.0.points=auto",
                                           f"filaments.0.length={length}"])
    h, n = 2.0 / grid[0], s.filaments[0].points
    assert n == expected and length / (n - 1) <= h / 2 < length / (n - 2)  # the fewest with links <= h / 2
    assert f"points: {n}" in scene_to_yaml(s)
    with pytest.raises(SceneError, match="filaments.0.points: got 2; input should be 'auto' or"):
        load_scene(write(tmp_path, GOOD), ["filaments.0.points=2"])


def test_top_level_help_lists_every_command_and_a_misspelt_one_gets_a_suggestion(capsys):
    from tibm.cli import SUBCOMMANDS, SUMMARIES

    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert set(SUMMARIES) == set(SUBCOMMANDS) | {"run"}
    for name in SUMMARIES:
        assert re.search(rf"^  {name} +\S", out, flags=re.M), name
    assert main(["analyse", "renders/demo"]) == 2
    err = capsys.readouterr().err
    assert "unknown command 'analyse'; did you mean 'analyze'?" in err and "Traceback" not in err
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert capsys.readouterr().out.startswith("usage: python -m tibm run ")


def test_quiet_run_prints_nothing_when_all_is_well(tmp_path, scenes_dir):
    done = subprocess.run([sys.executable, "-m", "tibm", str(scenes_dir / "demo.yaml"), "--quiet", "--out",
                           str(tmp_path / "run"), "--set", "time.t_end=0.004", "--set", "render=off",
                           "--set", "domain.nx=32", "--set", "domain.ny=8"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and (tmp_path / "run" / "run.h5").exists()
    assert done.stdout == "" and done.stderr == "", (done.stdout, done.stderr)


@pytest.mark.parametrize("override, key", [("filaments.0.stretching=.inf", "filaments.0.stretching"),
                                           ("fluid.mu=.nan", "fluid.mu"), ("flow.shear_rate=-.inf", "flow.shear_rate"),
                                           ("filaments.0.center=[.inf, 0.25]", "filaments.0.center.0"),
                                           ("time.t_end=.inf", "time.t_end")])
def test_non_finite_numbers_are_bad_input(tmp_path, capsys, override, key):
    assert main([str(write(tmp_path, GOOD)), "--set", override]) == 2
    err = capsys.readouterr().err
    assert f"{key}: got " in err and "finite number" in err and "Traceback" not in err


def test_a_bending_length_below_the_width_is_warned_about_and_the_run_goes_on(tmp_path, scenes_dir):
    """l_b = (Kb / mu G)^(1/3) < width: one warning line per filament, printed with --quiet too;
    at the threshold mu G w^3 and with a grid-tied kernel (no width) none."""
    text = BARE.replace("nx: 32, ny: 8", "nx: 128, ny: 32") + "flow: {shear_rate: 16}\nib: {delta: gaussian, width: 0.0625}\n"
    threshold = 10.0 * 16 * 0.0625 ** 3  # mu G w^3 = 0.0390625
    soft = validate_scene(parse_yaml(text.replace("angle: 5}", f"angle: 5, bending: {0.99 * threshold}}}")))
    (line,) = soft.model_warnings()
    assert line.startswith("filaments.0: bending length") and "below the width 0.0625" in line and "Kb >= 0.0391" in line
    assert validate_scene(parse_yaml(text.replace("angle: 5}", f"angle: 5, bending: {1.01 * threshold}}}"))).model_warnings() == []
    assert validate_scene(parse_yaml(GOOD.replace("angle: 5}", "angle: 5, bending: 1.0e-6}"))).model_warnings() == []
    done = subprocess.run([sys.executable, "-m", "tibm", str(write(tmp_path, text.replace("angle: 5}", "angle: 5, bending: 1.0e-4}"))),
                           "--quiet", "--out", str(tmp_path / "run"), "--set", "render=off"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and (tmp_path / "run" / "run.h5").exists()
    assert done.stderr.count("[tibm] warning: filaments.0: bending length") == 1, done.stderr


def test_a_scene_without_ib_width_takes_the_narrowest_width_its_grid_resolves(tmp_path, capsys, scenes_dir):
    from tibm.scene_file import scene_to_yaml

    scene = load_scene(scenes_dir / "demo.yaml", ["ib.delta=gaussian"])  # 256x64: h = 1/128
    assert scene.ib.width == 4 * 0.5 / 64 and "width: 0.03125" in scene_to_yaml(scene)
    assert scene.choices == ["ib.width: auto -> 0.03125 (4 h, the narrowest width this grid resolves; the filament "
                             "narrows as the grid is refined: set ib.width for a body of its own, e.g. 0.016 as the "
                             "paper scenes)"]
    assert load_scene(scenes_dir / "demo.yaml").ib.width is None and load_scene(scenes_dir / "demo.yaml").choices == []
    paper = load_scene(scenes_dir / "paper_cshape.yaml")
    assert paper.ib.width == 0.016 and paper.choices == []
    # a scene written from scratch, with no ib section, runs on the default kernel and says what it chose
    path = write(tmp_path, "domain: {lx: 2.0, ly: 0.5, nx: 128, ny: 32}\n"
                           "filaments:\n  - {center: [1.0, 0.25], length: 0.2, angle: 5}\n"
                           "time: {t_end: 2.0e-3, dt: 1.0e-3}\nrender: off\n")
    assert main([str(path), "--out", str(tmp_path / "run")]) == 0
    assert "[tibm] ib.width: auto -> 0.0625 (4 h" in capsys.readouterr().err
