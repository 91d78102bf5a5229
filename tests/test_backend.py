"""backend.prepared: launches that reuse Taichi's launch context give what Taichi's own gives."""

import numpy as np
import pytest
import taichi as ti
from tibm import backend


@ti.kernel
def _axpy(x: ti.types.ndarray(ndim=1), y: ti.types.ndarray(ndim=1), a: ti.f64, n: ti.i32, twice: ti.template()):
    for i in range(n):
        y[i] += a * x[i]
        if ti.static(twice):
            y[i] += a * x[i]


@ti.kernel
def _row_sums(m: ti.types.ndarray(ndim=1), out: ti.types.ndarray(ndim=1), cols: ti.i32):
    for i in range(out.shape[0]):
        out[i] = 0.0
        for j in range(cols):
            out[i] += m[i * cols + j]


def test_prepared_launches_take_new_scalars_templates_and_arrays():
    axpy = backend.prepared(_axpy)
    x, y = np.arange(5.0), np.zeros(5)
    for step in range(3):  # the first call goes through Taichi, the next reuse the context
        axpy(x, y, 2.0 + step, 5, False)
    assert np.array_equal(y, (2.0 + 3.0 + 4.0) * x)
    axpy(x, y, 1.0, 3, True)  # another template value: another kernel
    assert np.array_equal(y[:3], 11.0 * x[:3]) and np.array_equal(y[3:], 9.0 * x[3:])
    z = np.ones(5)  # other arrays: their own context, the first entry untouched
    axpy(x, z, 1.0, 5, False)
    axpy(x, z, 1.0, 5, False)
    assert np.array_equal(z, 1.0 + 2.0 * x)
    axpy(x, y, -9.0, 5, False)
    assert np.array_equal(y[3:], np.zeros(2)) and np.array_equal(y[:3], 2.0 * x[:3])


def test_prepared_entries_are_bounded_and_hold_their_arrays():
    axpy = backend.prepared(_axpy)
    x = np.ones(4)
    outs = []
    for k in range(3 * backend.prepared.ENTRIES):
        y = np.zeros(4)
        axpy(x, y, float(k), 4, False)
        axpy(x, y, float(k), 4, False)
        outs.append(y)
        assert len(axpy._entries) <= backend.prepared.ENTRIES
    assert all(np.array_equal(y, 2.0 * k * x) for k, y in enumerate(outs))
    # each kept entry holds the arrays it points at: a key cannot outlive its array
    for arrays, *_ in axpy._entries.values():
        assert any(a is x for a in arrays)


def test_flat_arrays_flatten_and_refuse_non_contiguous():
    row_sums = backend.flat_arrays(_row_sums)
    m = np.arange(12.0).reshape(3, 4)
    out = np.zeros(3)
    row_sums(m, out, 4)
    m *= 2.0  # the kept context points at m's memory: the second launch sees the new values
    row_sums(m, out, 4)
    assert np.array_equal(out, m.sum(axis=1))
    with pytest.raises(ValueError, match="C-contiguous"):
        row_sums(np.asfortranarray(np.ones((3, 4))), out, 4)


def test_without_the_internals_prepared_falls_back_to_taichis_launch_with_one_warning(monkeypatch, scenes_dir):
    """Forced fallback (as on a Taichi whose internals differ): a warning once, the same steps."""
    from tibm.scene_file import load_scene
    from tibm.timestep import TwoStageIB

    scene = load_scene(scenes_dir / "demo.yaml", ["domain.nx=32", "domain.ny=8", "render=off"])
    backend.init("cpu", "f64")

    def run():
        s = TwoStageIB(scene, arch="cpu")
        for _ in range(5):
            s.step(1e-4)
        return s.X.copy(), s.u.copy()

    X_fast, u_fast = run()
    backend.init("cpu", "f32")  # a reset: every kernel is built again, without prepared entries
    backend.init("cpu", "f64")

    def missing(self, *args):
        raise AttributeError("no such internal")

    monkeypatch.setattr(backend.prepared, "_prepare", missing)
    monkeypatch.setattr(backend, "_fell_back", False)
    with pytest.warns(RuntimeWarning, match="using Taichi's own launch") as caught:
        X_slow, u_slow = run()
    assert sum(issubclass(w.category, RuntimeWarning) and "own launch" in str(w.message) for w in caught) == 1
    assert np.array_equal(X_fast, X_slow) and np.array_equal(u_fast, u_slow)


def test_arch_auto_prints_no_driver_warning(tmp_path):
    # --arch auto on a machine without CUDA falls back to the CPU without Taichi's
    # "libcuda.so lib not found" warning (with CUDA there is none to print either)
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    proc = subprocess.run([sys.executable, "-m", "tibm", "scenes/demo.yaml", "--arch", "auto", "--quiet",
                           "--out", str(tmp_path), "--set", "render=off", "--set", "time.t_end=2e-4",
                           "--set", "domain.nx=64", "--set", "domain.ny=16"],
                          cwd=root, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "libcuda" not in proc.stderr and proc.stdout == "" and proc.stderr == ""
