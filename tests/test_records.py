import hashlib
import re

import numpy as np
import pytest

from atmd_mujoco import UserError
from atmd_mujoco.records import G, load_record, packaged_records_dir, read_record_file

EXPECTED = {  # npts, dt, PGA (g), from the records README
    "elcentro": (1560, 0.02, 0.3188),
    "northridge": (2000, 0.02, 0.843),
    "kobe": (6000, 0.005, 0.841),
    "hachinohe": (3601, 0.01, 0.229),
}


@pytest.mark.parametrize("quake", EXPECTED)
def test_named_records(records, quake):
    rec = records[quake]
    npts, dt, pga = EXPECTED[quake]
    assert rec.npts == npts
    assert rec.dt == pytest.approx(dt, rel=1e-12)
    assert rec.pga_g == pytest.approx(pga, abs=1.5e-3)
    prov = rec.provenance()
    assert set(prov) >= {"name", "source", "station", "component", "dt", "npts", "pga_g", "sha256"}
    assert len(prov["sha256"]) == 64


def test_shared_files_sha256(records, records_dir):
    assert records["kobe"].sha256 == "cd2644ea786c6522c04bf54f391a10fcbc81c8d0ab6f9779289666f99a80e8bb"
    assert records["hachinohe"].sha256 == "17796f82c148334f5bdc4597bdf7ddb320dbc849d1c9af8c52f48fec0b9d081f"
    assert records["kobe"].sha256 == hashlib.sha256((records_dir / "kobe_1995_jma.txt").read_bytes()).hexdigest()


def test_shipped_records_need_no_folder(monkeypatch, tmp_path):
    """A clone or a wheel with nothing beside it: no --records-dir, no $ATMD_RECORDS_DIR, an empty working
    directory, and kobe and hachinohe still load from the package data, byte for byte the published files (the
    sha256 listed in the shipped README beside them)."""
    monkeypatch.delenv("ATMD_RECORDS_DIR", raising=False)
    monkeypatch.chdir(tmp_path)
    readme = (packaged_records_dir() / "README.md").read_text()
    for quake, fname in (("kobe", "kobe_1995_jma.txt"), ("hachinohe", "hachinohe_1968_ns.txt")):
        listed = re.search(rf"`{fname}` ([0-9a-f]{{64}})", readme).group(1)
        rec = load_record(quake)
        assert rec.sha256 == listed
        assert rec.npts == EXPECTED[quake][0]


def test_a_given_folder_is_read_instead_of_the_shipped_one(monkeypatch, tmp_path):
    (tmp_path / "hachinohe_1968_ns.txt").write_text("1.0\n-2.0\n3.0\n")
    monkeypatch.setenv("ATMD_RECORDS_DIR", str(tmp_path))
    assert load_record("hachinohe").npts == 3
    monkeypatch.delenv("ATMD_RECORDS_DIR")
    assert load_record("hachinohe", tmp_path).npts == 3
    assert load_record("hachinohe").npts == 3601


def test_units_converted_once(records, records_dir):
    raw = np.loadtxt(records_dir / "kobe_1995_jma.txt", comments="%")[:, 0]
    np.testing.assert_allclose(records["kobe"].accel, raw * 0.01)


def test_missing_folder_record_says_where(tmp_path):
    with pytest.raises(UserError, match="kobe_1995_jma.txt not found.*--records-dir"):
        load_record("kobe", tmp_path)


def test_unknown_name():
    with pytest.raises(UserError, match="unknown record 'lomaprieta'"):
        load_record("lomaprieta")


def test_env_var_folder(monkeypatch, records_dir, tmp_path):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("ATMD_RECORDS_DIR", str(records_dir))
    assert load_record("hachinohe").npts == 3601


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_at2(tmp_path):
    p = write(tmp_path, "x.AT2", "PEER NGA STRONG MOTION DATABASE RECORD\nsome quake\n"
              "ACCELERATION TIME SERIES IN UNITS OF G\nNPTS=    5, DT=   .0100 SEC\n"
              "  .1E-01  .2E-01 -.3E-01\n  .4E-01 -.5E-01\n")
    rec = read_record_file(p)
    assert rec.dt == 0.01 and rec.npts == 5
    np.testing.assert_allclose(rec.accel, np.array([0.01, 0.02, -0.03, 0.04, -0.05]) * G)


def test_one_column_needs_dt(tmp_path):
    p = write(tmp_path, "a.txt", "0.1\n0.2\n-0.1\n")
    with pytest.raises(UserError, match="--record-dt"):
        read_record_file(p, units="g")
    rec = read_record_file(p, dt=0.01, units="m/s2")
    np.testing.assert_allclose(rec.accel, [0.1, 0.2, -0.1])


def test_two_columns_time_and_acc(tmp_path):
    p = write(tmp_path, "b.txt", "# units: cm/s2\n0.00 1.0\n0.02 2.0\n0.04 -3.0\n")
    rec = read_record_file(p)
    assert rec.dt == 0.02
    np.testing.assert_allclose(rec.accel, [0.01, 0.02, -0.03])


def test_csv_with_header(tmp_path):
    p = write(tmp_path, "c.csv", "time,acc (g)\n0,0\n0.01,0.5\n0.02,-0.25\n")
    rec = read_record_file(p)
    np.testing.assert_allclose(rec.accel, [0, 0.5 * G, -0.25 * G])


@pytest.mark.parametrize("header", ["t,acc", "time,acc", "time_s,acc_g", "Time (s),Acceleration (g)",
                                    "t [s]\tacc [g]", "seconds;acc", "Time (s)  Acc (g)", "TIME ACC"])
def test_the_time_columns_usual_names(tmp_path, header):
    """The time column found by its name; the acceleration read whether it follows or precedes it."""
    p = write(tmp_path, "h.csv", header + "\n" + "".join(f"{0.01 * k:.2f}{',' if ',' in header else ' '}{a}\n"
                                                         for k, a in enumerate((0.0, 0.5, -0.25))))
    rec = read_record_file(p, units="g")
    assert rec.dt == 0.01 and rec.note == ""
    np.testing.assert_allclose(rec.accel, [0, 0.5 * G, -0.25 * G])


def test_the_time_column_found_by_name_after_the_acceleration(tmp_path):
    p = write(tmp_path, "r.csv", "acc (g),time_s\n0.1,0\n-0.1,0.02\n0.2,0.04\n")
    rec = read_record_file(p)
    assert rec.dt == 0.02
    np.testing.assert_allclose(rec.accel, [0.1 * G, -0.1 * G, 0.2 * G])


def test_the_units_in_the_acceleration_columns_name(tmp_path):
    p = write(tmp_path, "u.csv", "time_s,acc_g\n0,0.1\n0.02,-0.2\n")
    np.testing.assert_allclose(read_record_file(p).accel, [0.1 * G, -0.2 * G])


@pytest.mark.parametrize("header", ["", "x,y\n", "ch1 ch2 ch3\n"])
def test_no_name_says_time_but_the_first_column_increases(tmp_path, header):
    """No header, or one whose names do not say time: an increasing first column is the time, and the record's
    note says so in one line (the commands print it)."""
    ncol = 3 if "ch3" in header else 2
    rows = "".join(" ".join([f"{0.02 * k:.2f}", f"{a}"] + ["9"] * (ncol - 2)) + "\n"
                   for k, a in enumerate((0.0, 0.5, -0.25)))
    p = write(tmp_path, "n.txt", header.replace(",", " ") + rows)
    rec = read_record_file(p, units="g")
    assert rec.dt == 0.02
    np.testing.assert_allclose(rec.accel, [0, 0.5 * G, -0.25 * G])
    assert "no column is named time" in rec.note and "\n" not in rec.note
    assert rec.provenance()["note"] == rec.note


def test_no_time_column_at_all_is_refused(tmp_path):
    p = write(tmp_path, "x.csv", "a,b\n1,2\n0.5,3\n")
    with pytest.raises(UserError, match="2 columns and none is time"):
        read_record_file(p, units="g")


def test_the_note_is_said_on_stderr(tmp_path, capsys):
    from atmd_mujoco.run import main
    p = write(tmp_path, "n.txt", "".join(f"{0.02 * k:.2f} {0.01 * (-1) ** k}\n" for k in range(150)))
    assert main(["--quake", str(p), "--units", "g", "--controller", "passive", "--duration", "1",
                 "--out", str(tmp_path / "o"), "--no-rerun"]) == 0
    err = capsys.readouterr().err
    assert err.count("note: record file n.txt: no column is named time") == 1


@pytest.mark.parametrize("text, message", [
    ("", "no numeric data"),
    ("# only a comment\n", "no numeric data"),
    ("0.1\n0.2\nabc\n", "line 3: 'abc' is not a number"),
    ("0.1\nnan\n", "line 2: 'nan' is not a finite number"),
    ("0.0 1\n0.01 2\n0.03 3\n0.04 4\n", "line 3: uneven time step"),
    ("0.0 1\n0.01 2 3\n", "line 2: 3 columns"),
    ("0.1\n341.7\n-20\n", "its PGA reads 342 g in g, beyond any recorded earthquake"),  # gal read as g
])
def test_malformed_records(tmp_path, text, message):
    p = write(tmp_path, "bad.txt", text)
    with pytest.raises(UserError, match=message):
        read_record_file(p, dt=0.01, units="g")


def test_units_required_and_checked(tmp_path):
    p = write(tmp_path, "u.txt", "0 1\n0.01 2\n")
    with pytest.raises(UserError, match="units not stated"):
        read_record_file(p)
    with pytest.raises(UserError, match="unknown units"):
        read_record_file(p, units="furlongs")


def test_scale_and_pga(records):
    rec = records["elcentro"]
    assert rec.scaled(2.0).pga_g == pytest.approx(2 * rec.pga_g)
    s = rec.scaled(pga_g=0.5)
    assert s.pga_g == pytest.approx(0.5) and s.provenance()["scale"] == pytest.approx(0.5 / rec.pga_g)
    with pytest.raises(UserError):
        rec.scaled(-1.0)
    with pytest.raises(UserError, match="not both"):
        rec.scaled(2.0, 0.5)


def test_interpolation_and_ramp_to_zero(records):
    rec = records["elcentro"]
    ag = rec.ground_acceleration(0.01, 2 * rec.npts + 10)
    np.testing.assert_allclose(ag[0:2 * rec.npts:2], rec.accel)
    np.testing.assert_allclose(ag[1:7:2], (rec.accel[:3] + rec.accel[1:4]) / 2)
    assert np.all(ag[2 * rec.npts:] == 0)


def test_a_record_beyond_the_engine_is_refused_before_it_runs(records):
    from atmd_mujoco.physics import table_drive_controls
    rec = records["elcentro"].scaled(1e8)
    ag = rec.ground_acceleration(1e-3, int(rec.duration / 1e-3))
    with pytest.raises(UserError, match="beyond what MuJoCo accepts as the table's control"):
        table_drive_controls(ag, 1e-3)  # MuJoCo would zero it (mjWARN_BADCTRL): a still table, a shaking model
    assert np.isfinite(table_drive_controls(ag / 1e4, 1e-3)).all()


def test_first_seconds_of_a_record(records):
    rec = records["elcentro"]  # dt 0.02 s
    head = rec.first(4.0)
    assert head.npts == int(round(4.0 / rec.dt)) + 1 and np.array_equal(head.accel, rec.accel[:head.npts])
    assert head.dt == rec.dt and head.name == rec.name
    assert rec.first(1e6).npts == rec.npts  # longer than the record: all of it
