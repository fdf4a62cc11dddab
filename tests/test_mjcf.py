"""The MJCF reproduces M, C and K of the analytic model exactly, and the shipped XML is current."""
import mujoco
import numpy as np
import pytest
import scipy.linalg

from atmd_mujoco.mjcf import mjcf_xml
from atmd_mujoco.spec import Plant, make_plant, models_dir
from atmd_mujoco.structure import structural_matrices


def linearise(xml: str):
    """M (floor block of mj_fullM), K = -d qfrc_passive / d qpos, C = -d qfrc_passive / d qvel, in the relative
    coordinates of the floors and TMD (the table's DOF 0 excluded). Passive forces are linear: unit steps are exact."""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    n = m.nv - 1
    K, C = np.zeros((n, n)), np.zeros((n, n))
    for j in range(n):
        for arr, out in ((d.qpos, K), (d.qvel, C)):
            arr[:] = 0
            arr[1 + j] = 1.0
            mujoco.mj_forward(m, d)
            out[:, j] = -d.qfrc_passive[1:]
            arr[:] = 0
    return full[1:, 1:], C, K


@pytest.mark.parametrize("with_tmd", [False, True])
@pytest.mark.parametrize("plant", ["nominal", "model2", "stories"])
def test_mujoco_matrices_equal_analytic(spec, with_tmd, plant):
    p = Plant("stories", 0.1, -0.1, story_dK=(-0.3,) + (0.05,) * 10) if plant == "stories" else make_plant(plant)
    M, C, K = linearise(mjcf_xml(spec, p, with_tmd))
    mats = structural_matrices(spec, p, with_tmd)
    np.testing.assert_allclose(M, mats.M, rtol=1e-12)
    np.testing.assert_allclose(K, mats.K, rtol=1e-12, atol=1e-12 * np.abs(mats.K).max())
    np.testing.assert_allclose(C, mats.C, rtol=1e-12, atol=1e-12 * np.abs(mats.C).max())
    w_mj = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))
    w_an = np.sqrt(scipy.linalg.eigh(mats.K, mats.M, eigvals_only=True))
    np.testing.assert_allclose(w_mj, w_an, rtol=1e-9)


def test_shipped_xml_is_current():
    from atmd_mujoco.spec import load_spec
    yamls = sorted(models_dir().glob("*.yaml"))
    assert len(yamls) >= 3
    for path in yamls:
        shipped = path.with_suffix(".xml").read_text(encoding="utf-8")
        assert shipped == mjcf_xml(load_spec(path)), f"{path.stem}: regenerate with: python -m atmd_mujoco.mjcf"


def test_model_has_sensors_actuator_and_no_contacts(spec):
    m = mujoco.MjModel.from_xml_string(mjcf_xml(spec))
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    names = {m.sensor(i).name for i in range(m.nsensor)}
    for i in range(1, 12):
        assert {f"disp_{i}", f"vel_{i}", f"acc_{i}"} <= names
    assert {"disp_tmd", "vel_tmd", "acc_tmd", "stroke", "stroke_rate", "table_acc", "damper_force"} <= names
    damper = m.actuator("damper")
    np.testing.assert_allclose(damper.ctrlrange, [-spec.force_limit_N, spec.force_limit_N])
