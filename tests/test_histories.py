"""What a run keeps on disk: envelopes that keep every peak, one layout for run and study, and the size target."""
import json
import subprocess
import sys

import numpy as np
import pytest

from atmd_mujoco.histories import envelope, history_arrays, read_series
from tests.conftest import ROOT


def test_envelope_keeps_every_extreme():
    rng = np.random.default_rng(1)
    x = rng.normal(size=(1003, 3))
    lo, hi = envelope(x, 20)
    assert lo.shape == hi.shape == (51, 3)
    assert np.array_equal(lo.min(axis=0), x.min(axis=0)) and np.array_equal(hi.max(axis=0), x.max(axis=0))
    assert np.all(lo <= hi) and hi[0, 0] == x[:20, 0].max() and lo[-1, 1] == x[1000:, 1].min()


def test_stored_history_reads_back_with_the_runs_peaks(spec, records):
    from atmd_mujoco.case import run_case
    from atmd_mujoco.sim import SimSettings
    from atmd_mujoco.spec import Plant
    res = run_case(spec, records["elcentro"], "lqr", Plant(), SimSettings(duration=5.0))
    h, s = res.hist, res.summary
    back = read_series(history_arrays(h, "lqr/"), "lqr/")
    peaks = np.abs(back["disp"][:, :spec.n_floors]).max(axis=0)
    assert np.allclose(peaks, s["peak_displacement_m"], rtol=1e-6)
    assert np.abs(back["force"]).max() == np.float32(s["peak_control_force_N"])
    assert back["t"][0] == 0.0 and back["t"][-1] < h.t[-1] + 0.02 and len(back["t"]) == len(back["disp"])
    full = read_series(history_arrays(h, "lqr/", full=True), "lqr/")
    assert np.array_equal(full["disp"], h.disp) and np.array_equal(full["t"], h.t)


@pytest.mark.slow
def test_run_folder_size_per_controller_run(tmp_path):
    """Northridge (40 s, the longest record): at most 1.2 MB per controller run, histories and recording."""
    out = tmp_path / "run"
    p = subprocess.run([sys.executable, "-m", "atmd_mujoco.run", "--quake", "northridge", "--controller", "lqr",
                        "--controller", "osac", "--out", str(out), "--json"], capture_output=True, text=True,
                       cwd=ROOT, timeout=600)
    assert p.returncode == 0, p.stderr
    n_runs = len(json.loads(p.stdout)["runs"])
    size = sum(f.stat().st_size for f in out.iterdir())
    assert n_runs == 3 and size <= 1.2e6 * n_runs + 0.1e6, size  # uncontrolled, lqr, osac (+ summary.json)
    with np.load(out / "histories.npz") as f:
        assert {"t", "bin_s", "ground_acc_min", "lqr/disp_max", "osac/force_min"} <= set(f.files)
