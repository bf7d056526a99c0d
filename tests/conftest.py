"""Shared fixtures: the reference maps shipped in data/maps/."""

from pathlib import Path

import pytest

from planning.maps import load_map

ROOT = Path(__file__).resolve().parents[1]
MAPS = ROOT / "data" / "maps"


@pytest.fixture
def textbook_map():
    return load_map(MAPS / "textbook-map.yaml")


@pytest.fixture
def experiment_map():
    return load_map(MAPS / "paper-experiment-map.yaml")
