"""TIBM_THREADS: the FFT threads of a process (tibm.threads, default 1), its errors, and what more threads change."""

import subprocess
import sys

import numpy as np
import pytest

from tibm import threads
from tibm.sweep import processes
from tibm.bench.scenes import paper_pair
from tibm.timestep import TwoStageIB


@pytest.fixture
def unread(monkeypatch):
    """tibm.threads as if TIBM_THREADS had not been read yet (restored afterwards)."""
    monkeypatch.setattr(threads, "_fft_threads", None)
    return monkeypatch


def test_one_thread_unless_the_variable_says_otherwise(unread):
    unread.delenv(threads.VARIABLE, raising=False)
    assert threads.fft_threads() == 1
    unread.setattr(threads, "_fft_threads", None)
    unread.setenv(threads.VARIABLE, "3")
    assert threads.fft_threads() == 3


@pytest.mark.parametrize("value", ["two", "0", "-1", "1.5"])
def test_a_bad_thread_count_names_the_variable_and_the_value(unread, value):
    unread.setenv(threads.VARIABLE, value)
    with pytest.raises(ValueError, match=rf"TIBM_THREADS: got '{value}'; a whole number of threads, at least 1"):
        threads.fft_threads()


def test_the_cli_refuses_a_bad_thread_count_without_a_traceback(tmp_path, scenes_dir):
    env = {**processes.child_env(), "TIBM_THREADS": "many"}
    proc = subprocess.run([sys.executable, "-m", "tibm", str(scenes_dir / "demo.yaml"), "--out", str(tmp_path / "run"),
                           "--quiet"], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 2
    assert "TIBM_THREADS: got 'many'" in proc.stderr and "Traceback" not in proc.stderr


def test_two_fft_threads_step_the_same_to_round_off(unread):
    def run(n):
        unread.setattr(threads, "_fft_threads", n)
        s = TwoStageIB(paper_pair(128, 33, dt=4e-4, points=12, t_end=0.004))  # v: 34 columns, u: 33 (odd)
        for _ in range(10):
            s.step(4e-4)
        return s.u.copy(), s.X.copy()

    (u1, X1), (u2, X2) = run(1), run(2)
    assert np.max(np.abs(u1 - u2)) <= 1e-12 * np.max(np.abs(u1))
    assert np.max(np.abs(X1 - X2)) <= 1e-12
