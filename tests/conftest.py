"""Tests run on Taichi's CPU backend in f64 (TIBM_TEST_ARCH=cuda runs them on a GPU)."""

import os
from pathlib import Path

import pytest

from tibm import backend

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"


def pytest_configure(config):
    backend.init(os.environ.get("TIBM_TEST_ARCH", "cpu"), "f64")


@pytest.fixture
def scenes_dir() -> Path:
    return SCENES


@pytest.fixture
def interrupt_after(monkeypatch):
    """interrupt_after(sim, n): the simulation's n-th step raises KeyboardInterrupt (a Ctrl-C)."""

    def arm(sim, n: int):
        real_step, calls = sim.stepper.step, []

        def step(dt):
            calls.append(1)
            if len(calls) == n:
                raise KeyboardInterrupt
            real_step(dt)

        monkeypatch.setattr(sim.stepper, "step", step)

    return arm
