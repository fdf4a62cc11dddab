"""The building written as an OpenSeesPy script, run in OpenSeesPy, against the testbed (needs the bench extra:
pip install openseespy; apt-get install libblas3 liblapack3)."""
import re
import subprocess
import sys

import numpy as np
import pytest

from atmd_mujoco.case import run_case
from atmd_mujoco.opensees import main
from atmd_mujoco.sim import SimSettings
from atmd_mujoco.spec import Plant


def _opensees_missing() -> bool:
    try:
        import openseespy.opensees  # noqa: F401
    except Exception:  # noqa: BLE001  (an ImportError or a missing BLAS library)
        return True
    return False


@pytest.mark.skipif(_opensees_missing(), reason="OpenSeesPy is a benchmark extra (pip install openseespy)")
def test_exported_script_matches_the_testbed_on_el_centro(tmp_path, spec, records, records_dir):
    path = tmp_path / "model.py"
    assert main(["--quake", "elcentro", "--records-dir", str(records_dir), "--out", str(path)]) == 0
    p = subprocess.run([sys.executable, str(path), "--out", str(tmp_path / "roof.csv")], capture_output=True,
                       text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    peak_os = float(re.search(r"peak roof displacement (\S+) m", p.stdout).group(1))
    hist = run_case(spec, records["elcentro"], "passive", Plant(), SimSettings.for_building(spec)).hist
    roof = hist.disp[:, spec.n_floors - 1]
    peak = np.abs(roof).max()
    assert abs(peak_os - peak) <= 1e-4 * peak  # measured 4.7e-6
    t, roof_os = np.loadtxt(tmp_path / "roof.csv", delimiter=",", skiprows=1).T
    np.testing.assert_allclose(t, hist.t, atol=1e-9)
    assert np.abs(roof_os - roof).max() <= 1e-4 * peak  # the whole history, not only its peak (measured 6.0e-5)


def test_a_step_coarser_than_the_record_is_one_line(tmp_path, capsys, records_dir):
    assert main(["--quake", "elcentro", "--records-dir", str(records_dir), "--step", "0.05",
                 "--out", str(tmp_path / "m.py")]) == 2
    assert "coarser than the record's step" in capsys.readouterr().err and not (tmp_path / "m.py").exists()
