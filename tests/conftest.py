"""Shared fixtures: the shipped building, default settings, the shared records folder and the four records."""
from __future__ import annotations

from pathlib import Path

import pytest

from atmd_mujoco.records import load_record
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
SHARED_RECORDS = ROOT.parent / "shared" / "records"
QUAKES = ("elcentro", "northridge", "kobe", "hachinohe")


@pytest.fixture(scope="session")
def spec():
    return load_spec()


@pytest.fixture(scope="session")
def settings():
    return SimSettings()  # the command line's defaults


@pytest.fixture(scope="session")
def records_dir():
    assert SHARED_RECORDS.is_dir(), f"tests read the shared records from {SHARED_RECORDS}"
    return SHARED_RECORDS


@pytest.fixture(scope="session")
def records(records_dir):
    return {q: load_record(q, records_dir) for q in QUAKES}
