"""Property-based tests: malformed, truncated, huge and non-finite inputs to the loaders get a clear error
(UserError), never another exception or a hang."""
import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings, strategies as st

from atmd_mujoco import UserError
from atmd_mujoco.imperfections import Imperfections
from atmd_mujoco.records import read_record_file
from atmd_mujoco.spec import BuildingSpec, load_spec

FAST = settings(max_examples=60, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30))
tokens = st.one_of(numbers.map(repr), st.sampled_from(["nan", "inf", "-inf", "1e999", "abc", "", "1,2", "--1"]))


def check_record(tmp_path, text: str | bytes, **kw):
    p = tmp_path / "rec.txt"
    p.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8", "surrogatepass"))
    try:
        rec = read_record_file(p, **kw)
    except UserError as exc:
        assert str(exc).startswith("record file") or str(exc).startswith("--"), str(exc)
        assert "\n" not in str(exc)
        return
    assert np.all(np.isfinite(rec.accel)) and rec.dt > 0 and rec.npts >= 2


@FAST
@given(st.lists(st.lists(tokens, min_size=1, max_size=3), max_size=40))
def test_record_columns(tmp_path, rows):
    check_record(tmp_path, "\n".join(" ".join(r) for r in rows), dt=0.01, units="g")


@FAST
@given(st.binary(max_size=400))
def test_record_bytes(tmp_path, data):
    check_record(tmp_path, data, dt=0.01, units="g")


@FAST
@given(st.text(max_size=300))
def test_record_text_without_hints(tmp_path, text):
    check_record(tmp_path, text)


@FAST
@given(st.integers(0, 12), st.lists(st.floats(-5, 5), min_size=0, max_size=30), st.integers(1, 5))
def test_record_at2_truncated(tmp_path, npts_extra, values, cut):
    body = "\n".join(" ".join(f"{v:.4E}" for v in values[i:i + 5]) for i in range(0, len(values), 5))
    text = f"PEER\nquake\nUNITS G\nNPTS=  {len(values) + npts_extra}, DT=  .0100 SEC\n{body}"
    p = tmp_path / "x.AT2"
    p.write_text(text[: max(0, len(text) - cut)])
    try:
        rec = read_record_file(p)
    except UserError:
        return
    assert rec.npts == len(values) + npts_extra


def test_huge_record_is_refused(tmp_path):
    p = tmp_path / "huge.txt"
    with open(p, "wb") as f:
        f.seek(600 * 2**20)
        f.write(b"1\n")
    try:
        read_record_file(p, dt=0.01, units="g")
    except UserError as exc:
        assert "too large" in str(exc)
    else:
        raise AssertionError("a 600 MiB record was accepted")


yaml_values = st.recursive(st.one_of(st.none(), st.booleans(), numbers, st.text(max_size=8)),
                           lambda c: st.one_of(st.lists(c, max_size=4), st.dictionaries(st.text(max_size=8), c, max_size=4)),
                           max_leaves=12)
spec_keys = st.sampled_from(["name", "floor_mass_kg", "story_stiffness_N_per_m", "story_height_m", "damping", "tmd",
                             "actuator", "gravity_mps2"])


@FAST
@given(st.dictionaries(spec_keys, yaml_values, max_size=8))
def test_spec_mappings(raw):
    try:
        s = BuildingSpec.from_dict(raw)
    except UserError as exc:
        assert "\n" not in str(exc)
        return
    assert all(math.isfinite(m) and m > 0 for m in s.floor_mass_kg)


@FAST
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), min_size=1, max_size=4),
       st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), min_size=1, max_size=4))
def test_spec_numbers(masses, stiffness):
    raw = {"floor_mass_kg": masses, "story_stiffness_N_per_m": stiffness}
    try:
        s = BuildingSpec.from_dict(raw)
    except UserError:
        return
    assert s.force_limit_N > 0 and math.isfinite(s.rayleigh_a0)


def assert_clear_or_accepted(load, path):
    """The loader accepts the file or refuses it with a one-line UserError; nothing else."""
    try:
        load(path)
    except UserError as exc:
        assert "\n" not in str(exc)


@FAST
@given(st.text(max_size=200))
def test_spec_yaml_text(tmp_path, text):
    (tmp_path / "b.yaml").write_text(text)
    assert_clear_or_accepted(load_spec, tmp_path / "b.yaml")


@FAST
@given(yaml_values)
def test_imperfection_mappings(raw):
    """Any mapping: refused in one line, or accepted as imperfections that read back as themselves."""
    try:
        imp = Imperfections.from_dict(raw)
    except UserError as exc:
        assert "\n" not in str(exc)
        return
    assert Imperfections.from_dict(imp.to_dict()) == imp


@FAST
@given(st.text(max_size=200))
def test_study_yaml_text(tmp_path, text):
    from atmd_mujoco.studies import load_study
    (tmp_path / "s.yaml").write_text(text)
    assert_clear_or_accepted(lambda p: load_study(str(p)), tmp_path / "s.yaml")


study_keys = st.sampled_from(["records", "controllers", "plants", "settings", "monte_carlo", "histories",
                              "imperfections"])


@FAST
@given(st.dictionaries(study_keys, yaml_values, max_size=5))
def test_study_mappings(tmp_path, raw):
    from atmd_mujoco.studies import load_study
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(raw))
    assert_clear_or_accepted(lambda p: load_study(str(p)), tmp_path / "s.yaml")


def test_study_with_a_null_controller(tmp_path):
    """Found by hypothesis in CI: a null entry in the controller list."""
    from atmd_mujoco.studies import load_study
    p = tmp_path / "s.yaml"
    p.write_text("controllers: [null]\n")
    with pytest.raises(UserError, match="controllers must be 'all' or a list of names"):
        load_study(str(p))
