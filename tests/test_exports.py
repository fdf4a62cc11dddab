"""`run --export csv,mat,h5` and run's figure: every format read back and compared with the run's own arrays."""
import h5py
import numpy as np
import pytest
import scipy.io

from atmd_mujoco.case import run_case
from atmd_mujoco.exports import columns, export_histories, formats
from atmd_mujoco.run import main
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant


@pytest.fixture(scope="module")
def runs(spec, records):
    st = SimSettings(duration=1.5)
    return [(name, run_case(spec, records["elcentro"], name, Plant(), st).hist) for name in ("uncontrolled", "lqg")]


def test_every_format_reads_back(tmp_path, spec, runs):
    paths = export_histories(tmp_path, spec, runs, ("csv", "mat", "h5"))
    assert sorted(p.name for p in paths) == ["histories-lqg.csv", "histories-uncontrolled.csv", "histories.h5",
                                             "histories.mat"]
    unc, lqg = runs[0][1], runs[1][1]
    assert unc.disp.shape[1] == 11 and lqg.disp.shape[1] == 12  # the TMD is the 12th DOF of lqg only
    # CSV: one file per run, the header names with units, 10 significant digits
    with open(tmp_path / "histories-lqg.csv") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(tmp_path / "histories-lqg.csv", delimiter=",", skiprows=1)
    assert header[:4] == ["t_s", "ground_acc_mps2", "table_pos_m", "table_acc_mps2"]
    assert "disp_floor_11_m" in header and "disp_tmd_m" in header and "abs_acc_floor_1_mps2" in header
    assert header[-3:] == ["control_force_N", "tmd_stroke_m", "bumper_force_N"] and len(header) == 4 + 3 * 12 + 3
    assert data.shape == (len(lqg.t), len(header))
    np.testing.assert_allclose(data[:, header.index("disp_floor_11_m")], lqg.disp[:, 10], rtol=1e-9, atol=1e-18)
    np.testing.assert_allclose(data[:, header.index("control_force_N")], lqg.force, rtol=1e-9)
    np.testing.assert_allclose(data[:, 0], lqg.t, rtol=1e-9)
    assert len(columns(unc, spec)) == 4 + 3 * 11 + 1  # no TMD: no stroke column, 11 DOFs
    # MAT: exact (float64)
    mat = scipy.io.loadmat(tmp_path / "histories.mat", simplify_cells=True)
    np.testing.assert_array_equal(mat["t_s"], lqg.t)
    np.testing.assert_array_equal(mat["ground_acc_mps2"], unc.ground_acc)
    assert list(mat["controllers"]) == ["uncontrolled", "lqg"]
    r = mat["runs"]["lqg"]
    assert r["name"] == "lqg" and list(r["dof_names"])[-1] == "tmd"
    np.testing.assert_array_equal(r["disp_m"], lqg.disp)
    np.testing.assert_array_equal(r["abs_acc_mps2"], lqg.abs_acc)
    np.testing.assert_array_equal(r["tmd_stroke_m"], lqg.stroke)
    np.testing.assert_array_equal(r["signals"]["roof_estimate_m"], lqg.signals["roof_estimate_m"])
    np.testing.assert_array_equal(mat["runs"]["uncontrolled"]["vel_mps"], unc.vel)
    # HDF5: exact, units as attributes
    with h5py.File(tmp_path / "histories.h5") as h5:
        np.testing.assert_array_equal(h5["t_s"][()], lqg.t)
        g = h5["runs/lqg"]
        np.testing.assert_array_equal(g["disp_m"][()], lqg.disp)
        np.testing.assert_array_equal(g["control_force_N"][()], lqg.force)
        assert g["abs_acc_mps2"].attrs["unit"] == "m/s^2" and g["control_force_N"].attrs["unit"] == "N"
        assert [n.decode() for n in g.attrs["dof_names"]][-1] == "tmd"
        np.testing.assert_array_equal(g["signals/signal_t_s"][()], lqg.signal_t)
        np.testing.assert_array_equal(h5["ground/table_acc_mps2"][()], unc.table_acc)
        assert "tmd_stroke_m" not in h5["runs/uncontrolled"]
    assert not list(tmp_path.glob("*.partial"))


def test_formats_are_checked():
    assert formats("h5, CSV,h5") == ("h5", "csv")
    with pytest.raises(Exception, match="one or more of csv, mat, h5"):
        formats("xlsx")


def test_run_writes_its_figure_and_exports(tmp_path, records_dir, capsys):
    out = tmp_path / "run"
    assert main(["--quake", "elcentro", "--records-dir", str(records_dir), "--duration", "0.5", "--controller",
                 "passive", "--no-rerun", "--workers", "1", "--export", "mat", "--out", str(out)]) == 0
    png = (out / "summary.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert set(scipy.io.loadmat(out / "histories.mat", simplify_cells=True)["runs"]) == {"uncontrolled", "passive"}
    assert "summary.png" in capsys.readouterr().out
