"""Controller parameter files are user input: every shipped file passes its controller's schema, and a missing,
unknown or malformed parameter is refused in one line that names the file and the key."""
import math

import pytest

import controllers.params as params
from atmd_mujoco import UserError
from controllers import at2nf, flc, fopid, osac
from controllers.params import check_params, flag, fraction, integer, load_params, number, numbers

SCHEMA = {"gain": number(positive=True), "delays": integer(3), "on": flag, "box": numbers(2, numbers(3)),
          "forgetting": fraction}
GOOD = {"gain": 0.5, "delays": 3, "on": True, "box": [[1, 2, 3], [4, 5, 6]], "forgetting": 1.0}


@pytest.mark.parametrize("name, schema", [("at2nf", at2nf.PARAMS), ("osac", osac.PARAMS), ("flc", flc.PARAMS),
                                          ("fopid", fopid.PARAMS)])
def test_shipped_parameter_files_pass_their_schema(name, schema):
    p = load_params(name, schema)
    assert set(p) == set(schema)


def test_good_parameters_come_back_converted():
    p = check_params({**GOOD, "gain": "1.0e6"}, SCHEMA, "here")  # YAML 1.1 reads 1.0e6 as a string
    assert p["gain"] == 1.0e6 and p["box"] == [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]


@pytest.mark.parametrize("change, message", [
    ({"gain": None}, "gain' is missing"),
    ({"gian": 0.5}, "unknown parameter 'gian'"),
    ({"gain": "fast"}, "gain must be a number, got 'fast'"),
    ({"gain": math.inf}, "gain must be a finite number > 0"),
    ({"gain": -1.0}, "gain must be a finite number > 0"),
    ({"delays": 2}, "delays must be an integer >= 3, got 2"),
    ({"delays": 3.5}, "delays must be an integer >= 3"),
    ({"on": "yes"}, "on must be true or false"),
    ({"box": [[1, 2, 3]]}, "box must be a list of 2 values"),
    ({"box": [[1, 2, 3], [4, 5, "x"]]}, "box[1][2] must be a number"),
    ({"forgetting": 2}, "forgetting must be a number in (0, 1], got 2"),
    ({"forgetting": 0.0}, "forgetting must be a finite number > 0"),
])
def test_bad_parameters_are_refused_in_one_line(change, message):
    raw = {k: v for k, v in {**GOOD, **change}.items() if v is not None}
    with pytest.raises(UserError) as err:
        check_params(raw, SCHEMA, "controller 'x': x.yaml")
    text = str(err.value)
    assert message in text and text.startswith("controller 'x': x.yaml") and "\n" not in text


def test_a_broken_file_is_named_in_the_error(tmp_path, monkeypatch):
    bad = tmp_path / "at2nf.yaml"
    bad.write_text((params.params_path("at2nf")).read_text().replace("ekf_R:", "ekf_r:"))
    monkeypatch.setattr(params, "params_path", lambda name: bad)
    with pytest.raises(UserError, match=f"{bad}: unknown parameter 'ekf_r'"):
        at2nf.AT2NF()


def test_osac_sensors_refs_and_blend_must_match(tmp_path, monkeypatch):
    bad = tmp_path / "osac.yaml"
    bad.write_text(params.params_path("osac").read_text().replace("blend: [1.0, 0.1]", "blend: [1.0]"))
    monkeypatch.setattr(params, "params_path", lambda name: bad)
    monkeypatch.setattr(osac, "params_path", lambda name: bad)
    with pytest.raises(UserError, match="sensors, refs and blend must have the same length, got 2, 2, 1"):
        osac.OSAC()


def test_tuning_logs_are_research_not_package_data():
    """The search and convergence logs live in docs/research/tuning/ (every one the docs and mpc.yaml name), and
    the package's parameter folder holds parameter files only."""
    import re
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    assert not list(Path(params.__file__).parent.glob("*.csv"))
    logs = root / "docs" / "research" / "tuning"
    named = set()
    for doc in ("docs/mpc.md", "docs/mpc_tuning.md", "controllers/params/mpc.yaml"):
        named |= set(re.findall(r"\b(mpc_(?:search|grid)[a-z_]*\.csv)", (root / doc).read_text()))
    assert len(named) >= 10
    missing = sorted(n for n in named if not (logs / n).is_file())
    assert not missing, missing
    assert (logs / "flc_convergence.csv").is_file() and (logs / "fopid_convergence.csv").is_file()
