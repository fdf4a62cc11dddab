"""The Rerun recording holds the run's own arrays: read the .rrd back and compare one series numerically."""
import numpy as np
import pyarrow as pa
import rerun.chunk

from atmd_mujoco.case import run_case
from atmd_mujoco.recording import write_recording
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant


def read_series(path, entity):
    times, values = [], []
    for chunk in rerun.chunk.RrdReader(str(path)).stream():
        if str(chunk.entity_path) != entity or chunk.is_static:
            continue
        rb = chunk.to_record_batch()
        times.append(rb.column("time").cast(pa.int64()).to_numpy() * 1e-9)
        values.append(np.array([v[0] for v in rb.column("Scalars:scalars").to_pylist()]))
    t, v = np.concatenate(times), np.concatenate(values)
    order = np.argsort(t, kind="stable")
    return t[order], v[order]


def test_rrd_roundtrip(tmp_path, spec, records):
    st = SimSettings(duration=4.0)
    runs = [(name, run_case(spec, records["elcentro"], name, Plant(), st).hist)
            for name in ("uncontrolled", "passive")]
    path = write_recording(tmp_path / "recording.rrd", spec, runs, title="test")
    assert path.is_file() and not (tmp_path / "recording.rrd.partial").exists()
    t, v = read_series(path, "/series/roof_displacement/passive")
    hist = runs[1][1]
    np.testing.assert_allclose(t, hist.t, atol=1e-9)
    np.testing.assert_array_equal(v, hist.disp[:, 10])
    t, v = read_series(path, "/series/tmd_stroke/passive")
    np.testing.assert_array_equal(v, hist.stroke)
