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
