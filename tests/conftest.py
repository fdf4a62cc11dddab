"""Shared fixtures: the shipped building, default settings, the shipped records folder and the four records."""
from __future__ import annotations

import os
from pathlib import Path

import pytest
from threadpoolctl import threadpool_limits

from atmd_mujoco.records import load_record, packaged_records_dir
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]

# BLAS on one thread in every process of the suite, as each case is (case.run_case), for the tests that call the
# engine or a controller below run_case: the two xdist workers fill the two cores, and a second BLAS thread per
# worker only spins against the other worker (the MPC tests took 21.7 s of CPU on two threads, 13.3 s on one, and
# less wall time). The environment variable carries it to the commands a test starts in a process of their own.
threadpool_limits(1)
os.environ["OPENBLAS_NUM_THREADS"] = "1"
QUAKES = ("elcentro", "northridge", "kobe", "hachinohe")


@pytest.fixture(scope="session")
def spec():
    return load_spec()


@pytest.fixture(scope="session")
def settings():
    return SimSettings()  # the command line's defaults


@pytest.fixture(scope="session")
def records_dir():
    folder = packaged_records_dir()  # the package data: a clone needs nothing beside it
    assert folder.is_dir(), f"the package's records folder {folder} is missing"
    return folder


@pytest.fixture(scope="session")
def records(records_dir):
    return {q: load_record(q, records_dir) for q in QUAKES}


SMALL_BUILDING = """name: small3
floor_mass_kg: [1.0e+5, 1.0e+5, 8.0e+4]
story_stiffness_N_per_m: [2.4e+7, 2.1e+7, 1.8e+7]
story_height_m: 3.0
"""


@pytest.fixture(scope="session")
def small_spec(tmp_path_factory):
    path = tmp_path_factory.mktemp("small") / "small3.yaml"
    path.write_text(SMALL_BUILDING)
    return load_spec(path)


# module fixtures that run many simulations (or start a Dask cluster): under `-n 2` every test that uses one goes to
# the same worker process (xdist's loadgroup, pyproject's addopts), so each is built once, not once per worker
SHARED_FIXTURES = ("nominal_runs", "ideal_device_runs", "tiny", "cluster")


def pytest_collection_modifyitems(items):
    for item in items:
        shared = [name for name in SHARED_FIXTURES if name in item.fixturenames]
        if shared:
            item.add_marker(pytest.mark.xdist_group(shared[0]))
