"""Record-set statistics on a synthetic study with a known answer, the set study's report, and the command's bad
input."""
import json
import math

import numpy as np
import pytest
from scipy import stats

from atmd_mujoco.results import RecordScaling
from atmd_mujoco.run import main as run_main
from atmd_mujoco.stats import median_beta, paired
from atmd_mujoco.suites import claim_verdicts, group_table_rows, paired_rows, write_suite_report
from summaries import run_of


def fake_run(controller, quake, roof, set_name="farfield", plant="nominal"):
    """A run summary with the keys the statistics read (a 2-story building: roof, drift, acceleration scale with
    the roof)."""
    return run_of(controller=controller, quake=quake, plant=plant, variant="ideal",
                  peak_displacement_m=[0.5 * roof, roof], peak_drift_m=[0.5 * roof, 0.5 * roof],
                  peak_drift_ratio=[0.5 * roof / 3.0, 0.5 * roof / 3.0], peak_abs_acceleration_mps2=[10 * roof, 20 * roof],
                  peak_base_shear_N=1e7 * roof, peak_control_force_N=0.0 if controller == "passive" else 1e6,
                  peak_tmd_stroke_m=1.0, stroke_guard_active_s=0.0, scaling={"set": set_name})


def synthetic_study(n=12, seed=3):
    """'better' is 10-30 % below the passive TMD on every record; 'osac' and 'at2nf' for the claim."""
    rng = np.random.default_rng(seed)
    passive = rng.lognormal(np.log(0.2), 0.4, n)
    better = passive * rng.uniform(0.7, 0.9, n)
    runs = []
    for i in range(n):
        q = f"r{i:02d}"
        runs += [fake_run("passive", q, passive[i]), fake_run("better", q, better[i]),
                 fake_run("osac", q, passive[i] * 0.95), fake_run("at2nf", q, passive[i] * 0.95 * (1.02 + 0.01 * i))]
    return runs, passive, better


def test_one_controller_better_on_every_record():
    runs, passive, better = synthetic_study()
    row = next(p for p in paired_rows(runs) if p["controller"] == "better" and p["response"] == "roof")
    r = better / passive
    assert row["n"] == 12 and row["better"] == 12 and row["share_better"] == 1.0
    assert row["median_ratio"] == pytest.approx(np.median(r))
    assert r.min() <= row["ci_low"] < row["median_ratio"] < row["ci_high"] < 1.0
    assert row["p_value"] == stats.wilcoxon(np.log(r)).pvalue  # exactly SciPy's
    assert row["p_value"] == pytest.approx(2 / 2 ** 12)  # the exact two-sided p: every sign the same
    again = next(p for p in paired_rows(runs) if p["controller"] == "better" and p["response"] == "roof")
    assert (again["ci_low"], again["ci_high"]) == (row["ci_low"], row["ci_high"])  # seeded


def test_the_claim_as_a_verdict_sentence():
    runs, _, _ = synthetic_study()
    (v,) = claim_verdicts(runs)
    assert v.startswith("AT2NF is better than OSAC on 0 of 12 records (farfield, plant nominal")
    assert "contradicted" in v


def test_median_and_beta_are_the_lognormal_mle():
    x = np.random.default_rng(1).lognormal(0.3, 0.5, 400)
    d = median_beta(x)
    assert d.median == np.median(x)
    assert d.beta == pytest.approx(np.std(np.log(x)), rel=1e-4)  # the MLE of sigma: n in the denominator
    assert d.beta == pytest.approx(0.5, abs=0.05)
    assert math.isnan(median_beta([0.0, 1.0]).beta)


def test_paired_interval_holds_the_true_median_ratio():
    rng = np.random.default_rng(5)
    b = rng.lognormal(0, 0.3, 40)
    a = b * rng.lognormal(np.log(1.2), 0.05, 40)
    p = paired(a, b)
    assert p.ci_low < 1.2 < p.ci_high and p.better == 0


def test_set_report_files(tmp_path):
    runs, _, _ = synthetic_study(6)
    scaled = RecordScaling(set="farfield", record="r00", rule="p695:0.63", scale_factor=1.2, t1_s=0.956,
                           sa_t1_before_g=0.525, sa_t1_after_g=0.63)
    md = write_suite_report(runs, tmp_path, [scaled])
    assert "| better | farfield | nominal | roof | 6 |" in md and "AT2NF is better than OSAC" in md
    for f in ("tables/suites_medians.csv", "tables/suites_paired.csv", "suites.md", "figures/forest.png",
              "figures/strip_roof.png", "figures/strip_guard.png"):
        assert (tmp_path / f).stat().st_size > 0
    rows = {(r["controller"]): r for r in group_table_rows(runs)}
    assert rows["passive"]["n"] == 6 and rows["passive"]["force_median"] == 0.0


@pytest.mark.parametrize("argv, message", [
    (["--quake", "farfeld"], "unknown record 'farfeld'"),
    (["--quake", "farfield", "--scaling", "sa_t1:-1"], "must be a positive finite number"),
    (["--quake", "elcentro", "--scaling", "sa_t1:0"], "must be a positive finite number"),
    (["--quake", "elcentro", "--scaling", "sa_t1:nan"], "must be a positive finite number"),
    (["--quake", "elcentro", "--scaling", "p695:0.5"], "not a FEMA P695 record"),
    (["--quake", "farfield", "--scale", "2"], "record set"),
])
def test_bad_input_is_one_line_and_writes_nothing(argv, message, tmp_path, capsys):
    out = tmp_path / "out"
    assert run_main(argv + ["--out", str(out), "--no-rerun"]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_factor_outside_the_range_is_warned_and_in_the_summary(tmp_path, capsys):
    out = tmp_path / "out"
    assert run_main(["--quake", "elcentro", "--scaling", "sa_t1:60", "--controller", "passive", "--duration", "0.05",
                     "--no-rerun", "--workers", "1", "--out", str(out)]) == 0
    cap = capsys.readouterr()
    s = json.loads((out / "summary.json").read_text())
    assert s["scaling"]["out_of_range"] and s["scaling"]["scale_factor"] > 10
    assert s["scaling"]["sa_t1_after_g"] == pytest.approx(60.0)
    assert any("record elcentro" in w and "outside [0.1, 10]" in w for w in s["warnings"])
    assert "outside [0.1, 10]" in cap.err and "Sa(T1 = 0.956 s, 5 %)" in cap.out
    assert all(r["scaling"]["record"] == "elcentro" for r in s["runs"])
