"""Every YAML the testbed reads refuses a key it does not know, by the key's name: a misspelt key is an error at
load, never a setting silently left at its default."""
import pytest

from atmd_mujoco import UserError

BUILDING = """name: two
floor_mass_kg: [2.0e+5, 1.5e+5]
story_stiffness_N_per_m: [3.0e+8, 2.0e+8]
story_height_m: 3.5
"""


def refused(call, key: str) -> str:
    with pytest.raises(UserError) as exc:
        call()
    assert f"'{key}'" in str(exc.value), str(exc.value)  # the key by its name, quoted
    assert "\n" not in str(exc.value)
    return str(exc.value)


@pytest.mark.parametrize("extra, key", [("floor_mas_kg: 1", "floor_mas_kg"),
                                        ("damping: {ratio: 0.02, mode: [1, 2]}", "mode"),
                                        ("actuator: {lag: 0.02}", "lag"), ("stroke_guard: {margin: 0.1}", "margin"),
                                        ("dampers: [{name: tmd, floor: 2, active: true, mass_ratio: 0.02, "
                                         "flor: 1}]", "flor")])
def test_a_building_refuses_an_unknown_key(tmp_path, extra, key):
    from atmd_mujoco.spec import load_spec
    (tmp_path / "b.yaml").write_text(BUILDING + extra + "\n")
    refused(lambda: load_spec(tmp_path / "b.yaml"), key)


@pytest.mark.parametrize("extra, key", [
    ("recods: [elcentro]", "recods"),
    ("settings: {physics_dt: 0.001, duraton: 2}", "duraton"),
    ("plants: [nominal, {name: soft, dK: -0.2, dm: 0.1}]", "dm"),
    ("monte_carlo: {n: 2, seed: 0, dk: [-0.1, 0.1]}", "dk"),
    ("event: {story: 1, loss: 0.3, time: 2.0}", "time"),
    ("imperfections: {sensors: {noise: 0.01}}", "noise"),
    ("imperfections: {noisy: {sensors: {noise_fraction: 0.01}}, laggy: {actuator: {lag: 0.03}}}", "lag"),
])
def test_a_study_refuses_an_unknown_key(tmp_path, extra, key):
    from atmd_mujoco.studies import load_study
    (tmp_path / "s.yaml").write_text("records: [elcentro]\ncontrollers: [passive]\n" + extra + "\n")
    refused(lambda: load_study(str(tmp_path / "s.yaml")), key)


def test_an_ida_block_refuses_an_unknown_key(tmp_path):
    from atmd_mujoco.incremental import load_ida
    (tmp_path / "i.yaml").write_text("records: [elcentro]\ncontrollers: [passive]\nplants: [nominal]\n"
                                     "ida: {method: stripes, stripes_g: [0.1], budgt: 4}\n")
    refused(lambda: load_ida(str(tmp_path / "i.yaml")), "budgt")


def test_a_parameter_file_refuses_an_unknown_key(tmp_path, monkeypatch, spec):
    """Its parameters (the controller's schema), and the file's own keys (parameters and the tuner's provenance)."""
    from controllers.params import load_params
    schema = {"gain": lambda v, k, where: float(v)}
    folder = tmp_path / spec.name
    folder.mkdir()
    monkeypatch.setenv("ATMD_PARAMS_DIR", str(tmp_path))
    (folder / "mine.yaml").write_text("parameters: {gain: 2.0}\n")
    assert load_params("mine", schema, spec) == {"gain": 2.0}
    (folder / "mine.yaml").write_text("parameters: {gain: 2.0, gian: 3.0}\n")
    refused(lambda: load_params("mine", schema, spec), "gian")
    (folder / "mine.yaml").write_text("parameters: {gain: 2.0}\nnotes: retuned\n")
    refused(lambda: load_params("mine", schema, spec), "notes")


@pytest.mark.parametrize("yaml_text, key", [
    ("sensor: {noise_fraction: 0.01}", "sensor"),
    ("sensors: {noise_fractoin: 0.01}", "noise_fractoin"),
    ("actuator: {lag_s: 0.03, delay: 0.005}", "delay"),
    ("actuator: {failure: {mode: stuck, t: 1.0}}", "t"),
])
def test_imperfections_refuse_an_unknown_key(yaml_text, key):
    import yaml

    from atmd_mujoco.imperfections import Imperfections
    refused(lambda: Imperfections.from_dict(yaml.safe_load(yaml_text), where="imperfections x.yaml"), key)


def test_the_shipped_files_load():
    """The shipped parameter files pass the file-key check (the tuner's provenance keys are known)."""
    import yaml

    from controllers.params import FILE_KEYS
    from atmd_mujoco.workspace import params_root
    files = sorted(params_root().glob("*.yaml")) + sorted(params_root().glob("*/*.yaml"))
    assert files
    for f in files:
        assert set(yaml.safe_load(f.read_text())) <= FILE_KEYS, f
