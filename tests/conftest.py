"""Shared fixtures: the default and CI configurations, and a calm-water variant for exact tests."""

from pathlib import Path

import pytest

from auvpaper.config import load_config

ROOT = Path(__file__).resolve().parents[1]
CI_CONFIG = ROOT / "tests" / "config-ci.yaml"

CALM = {"current": {"speed_min": 0.0, "speed_max": 0.0, "initial_speed": [0.0, 0.0]}}


@pytest.fixture(scope="session")
def config():
    return load_config()


@pytest.fixture(scope="session")
def calm_config():
    """No current: the episode is deterministic in the actions alone."""
    return load_config(overrides=CALM)
