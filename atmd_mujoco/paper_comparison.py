"""The reference study side by side: what it claims, what the testbed measures, what physics allows.

The study (Sabetahd et al. 2022) reports per-story peak displacements and reductions for eight columns on four
records (its Tables 3-6) and a few headline totals. Its figures are read from `sabetahd2022_results.json` in the
folder given (`--paper-dir`), else $ATMD_PAPER_DIR, else ./paper, else ../shared/paper (beside the working
directory or the checkout); never copied into the project.

Verdicts, per record x controller, all computed:
- a displacement is "reproduced" when the testbed's is within 5 % of the study's or within half of the printed last
  digit (the column's printed precision: the most decimals printed in that record's column), whichever is larger;
  else "testbed better (x r)" or "testbed worse (x r)", r = testbed / study;
- a floor-average reduction (the mean of the per-story reductions, as the study computes it) is "reproduced"
  within 3 percentage points, else better or worse by the difference;
- the study's peak roof is "below the bound: not reachable under a 5 %-weight force limit" when it lies below the
  certified `bound-ideal`, and "not reachable with the device as built" when below the certified `bound`;
- the data check first: where the study's uncontrolled column differs from the testbed's by more than 5 % on a
  story, that record's verdicts carry "inputs differ" (a bound verdict then says less: the inputs are not the same);
- a printed displacement that disagrees with its own printed reduction by more than 5 % (d against
  d_uncontrolled (1 - r / 100)) is shown as printed and footnoted "misprint?", beside the file's own notes.
Deviations under perturbed plants are signed, per record: 100 (roof_plant / roof_nominal - 1), the testbed's on
the device as built.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import UserError
from .io import atomic_write_text
from .workspace import PAPER_ENV, paper_dirs
from .results import RunSummary

PAPER_FILE = "sabetahd2022_results.json"
COLUMNS = ("uncontrolled", "passive", "lqr", "flc", "fopid", "osmc", "osac", "at2nf")
RECORDS = ("elcentro", "hachinohe", "kobe", "northridge")
DISP_REL, RED_PP, INPUT_REL = 0.05, 3.0, 0.05
EDGE = 1 + 1e-9  # "within" includes the boundary, whatever the last bit of a decimal in binary


def paper_path(paper_dir: str | Path | None = None) -> Path:
    """The study's results file, looked up as the module docstring says; a one-line error when it is not found."""
    for c in [Path(paper_dir)] if paper_dir else paper_dirs():
        if (Path(c) / PAPER_FILE).is_file():
            return Path(c) / PAPER_FILE
    where = str(paper_dir) if paper_dir else f"${PAPER_ENV}, ./paper or ../shared/paper"
    raise UserError(f"the reference study's {PAPER_FILE} is not in {where}; pass its folder with --paper-dir")


def load_reference(paper_dir: str | Path | None = None) -> dict:
    path = paper_path(paper_dir)
    try:
        data = json.loads(path.read_text())
        tables = data["tables_3_to_6"]
        for q in RECORDS:
            for c in COLUMNS:
                values = tables[q]["peak_displacement_m"][c]
                if len(values) != 11 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
                    raise ValueError(f"{q} {c}")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise UserError(f"{path}: not the reference study's results ({type(exc).__name__}: {exc})") from None
    return data


def decimals(x: float) -> int:
    """Decimals of a number as printed (the shortest repr)."""
    text = repr(float(x))
    if "e" in text:
        mant, exp = text.split("e")
        return max(0, len(mant.split(".")[1].rstrip("0")) - int(exp)) if "." in mant else max(0, -int(exp))
    return len(text.split(".")[1].rstrip("0")) if "." in text else 0


def displacement_verdict(study: float, testbed: float, printed_decimals: int) -> str:
    tol = max(DISP_REL * abs(study), 0.5 * 10.0 ** -printed_decimals)
    if abs(testbed - study) <= tol * EDGE:
        return "reproduced"
    ratio = testbed / study if study else math.inf
    return f"testbed {'better' if testbed < study else 'worse'} (x{ratio:.2f})"


def reduction_verdict(study_pct: float, testbed_pct: float) -> str:
    diff = testbed_pct - study_pct
    if abs(diff) <= RED_PP * EDGE:
        return "reproduced"
    return f"testbed {'better' if diff > 0 else 'worse'} ({diff:+.1f} pp)"


def deviation_verdict(study_pct: float, testbed_pct: float) -> str:
    """A signed deviation under a perturbed plant: reproduced within 3 percentage points, else how far it differs
    (neither side is better: a deviation is a property of the controller and the plant)."""
    diff = testbed_pct - study_pct
    return "reproduced" if abs(diff) <= RED_PP * EDGE else f"differs ({diff:+.1f} pp)"


def bound_verdict(study_roof: float, bound: float | None, bound_ideal: float | None) -> str:
    if bound_ideal is not None and study_roof < bound_ideal:
        return "below the bound: not reachable under a 5 %-weight force limit"
    if bound is not None and study_roof < bound:
        return "not reachable with the device as built"
    return ""


def inputs_differ(study_unc: list[float], testbed_unc: list[float]) -> list[int]:
    """Stories (1-based) where the study's uncontrolled displacement differs from the testbed's by more than 5 %."""
    return [i + 1 for i, (s, t) in enumerate(zip(study_unc, testbed_unc)) if abs(t - s) > INPUT_REL * abs(s) * EDGE]


def suspect_cells(table: dict) -> list[tuple[str, int, float, float]]:
    """(controller, story, printed, implied) where a printed displacement disagrees with its own printed
    reduction by more than 5 %: implied = d_uncontrolled (1 - r / 100)."""
    unc = table["peak_displacement_m"]["uncontrolled"]
    out = []
    for c, reds in table.get("reduction_pct", {}).items():
        for i, (d, r) in enumerate(zip(table["peak_displacement_m"][c], reds)):
            implied = unc[i] * (1 - r / 100)
            if implied > 0 and abs(d - implied) > 0.05 * implied and abs(d - implied) > 0.5 * 10.0 ** -decimals(d):
                out.append((c, i + 1, d, implied))
    return out


@dataclass
class Cell:
    record: str
    controller: str
    study_roof_m: float
    built_roof_m: float | None
    ideal_roof_m: float | None
    roof_verdict: str
    bound_verdict: str
    study_reduction_pct: float | None
    printed_average_pct: float | None
    built_reduction_pct: float | None
    ideal_reduction_pct: float | None
    reduction_verdict: str
    inputs_differ: bool


def compare(ref: dict, built: dict, ideal: dict, records=RECORDS) -> tuple[list[Cell], dict]:
    """The cells of Tables 3-6 against the testbed. built / ideal: (record, controller) -> summary on the nominal
    plant, device as built / ideal device (bounds under "bound" and "bound-ideal" in `built`)."""
    cells, checks = [], {}
    for q in records:
        table = ref["tables_3_to_6"][q]
        disp, reds = table["peak_displacement_m"], table.get("reduction_pct", {})
        printed_avg = table.get("average_row_as_printed", {}).get("reduction_pct", {})
        unc = built.get((q, "uncontrolled"))
        differ = inputs_differ(disp["uncontrolled"], unc.response.peak_displacement_m[:11]) if unc else []
        checks[q] = {"stories_differing": differ, "suspect_cells": suspect_cells(table)}
        b = built.get((q, "bound"))
        bi = built.get((q, "bound-ideal"))
        bound = b.bound.certified_peak_roof_displacement_m if b else None
        bound_ideal = bi.bound.certified_peak_roof_displacement_m if bi else None
        for c in COLUMNS:
            s_roof = disp[c][-1]
            prec = max(decimals(v) for v in disp[c])
            a, i = built.get((q, c)), ideal.get((q, c)) or (built.get((q, c)) if c in ("uncontrolled", "passive") else None)
            t_roof = a.response.peak_displacement_m[10] if a else None
            s_red = float(np.mean(reds[c])) if c in reds else None
            t_red = a.reduction.displacement_mean if a and c != "uncontrolled" else None
            i_red = i.reduction.displacement_mean if i and c != "uncontrolled" else None
            bv = bound_verdict(s_roof, bound, bound_ideal) if c != "uncontrolled" else ""
            cells.append(Cell(q, c, s_roof, t_roof, i.response.peak_displacement_m[10] if i else None,
                              displacement_verdict(s_roof, t_roof, prec) if t_roof is not None else "",
                              bv, s_red, printed_avg.get(c), t_red, i_red,
                              reduction_verdict(s_red, t_red) if s_red is not None and t_red is not None else "",
                              bool(differ)))
        checks[q]["bound_m"], checks[q]["bound_ideal_m"] = bound, bound_ideal
    return cells, checks


def headline_rows(ref: dict, built: dict, ideal: dict, plants: dict) -> list[list]:
    """The study's totals against the testbed's: Figure 10, Table 7's acceleration reductions, base shear, the
    model-2 and stiffness -20 % deviations. plants: plant name -> {(record, controller): summary}."""
    rows = []
    fig10 = ref.get("figure_10_total_average_displacement_reduction_pct", {})
    for c, v in fig10.items():
        t = [built[(q, c)].reduction.displacement_mean for q in RECORDS if (q, c) in built]
        i = [(ideal.get((q, c)) or built[(q, c)]).reduction.displacement_mean for q in RECORDS if (q, c) in built]
        if len(t) == len(RECORDS):
            rows.append(["Figure 10 total average displacement reduction %", c, v, np.mean(t), np.mean(i),
                         reduction_verdict(v, float(np.mean(t)))])
    acc = ref.get("table_7_peak_abs_acceleration_mps2", {})
    for c in ("osac", "at2nf"):
        for q in RECORDS:
            if q in acc and c in acc[q] and (q, c) in built:
                s = 100 * (1 - acc[q][c] / acc[q]["uncontrolled"])
                t = _acc_reduction(built, q, c)
                rows.append([f"Table 7 peak abs. acceleration reduction %, {q}", c, s, t, "",
                             reduction_verdict(s, t)])
    for c, v in ref.get("base_shear_total_average_reduction_pct", {}).items():
        t = [built[(q, c)].reduction.base_shear for q in RECORDS if (q, c) in built]
        if len(t) == len(RECORDS):
            rows.append(["base shear total average reduction %", c, v, np.mean(t), "", reduction_verdict(v, np.mean(t))])
    m2 = ref.get("model2_deviation_from_nominal_total_average_pct", {}).get("max_disp", {})
    for c, v in m2.items():
        t = [_deviation(plants, "model2", q, c) for q in RECORDS]
        if all(x is not None for x in t):
            rows.append(["model 2 deviation of the peak roof, average over records %", c, v, np.mean(t), "",
                         deviation_verdict(v, float(np.mean(t)))])
    for c, per in ref.get("stiffness_minus20_roof_deviation_from_nominal_pct", {}).items():
        for q, v in per.items():
            t = _deviation(plants, "stiffness-20", q, c)
            if t is not None:
                rows.append([f"stiffness -20 % roof deviation %, {q}", c, v, t, "", deviation_verdict(v, t)])
    return rows


def _acc_reduction(built, q, c) -> float:
    a = max(built[(q, c)].response.peak_abs_acceleration_mps2[:11])
    u = max(built[(q, "uncontrolled")].response.peak_abs_acceleration_mps2[:11])
    return 100 * (1 - a / u)


def _deviation(plants: dict, plant: str, q: str, c: str) -> float | None:
    nom, per = plants.get("nominal", {}).get((q, c)), plants.get(plant, {}).get((q, c))
    if nom is None or per is None:
        return None
    return 100 * (per.response.peak_displacement_m[10] / nom.response.peak_displacement_m[10] - 1)


def _cm(x) -> str:
    return "" if x is None else f"{100 * x:.2f}"


def _pct(x) -> str:
    return "" if x is None or x == "" else f"{x:.1f}"


def roof_table_md(cells: list[Cell], checks: dict) -> str:
    """The roof table with its verdicts (the README's section is this table)."""
    lines = ["| record | controller | study roof (cm) | testbed, as built | testbed, ideal device | verdict | "
             "bound (built / ideal, cm) |", "|---|---|---|---|---|---|---|"]
    for c in cells:
        ch = checks[c.record]
        verdict = c.roof_verdict + ("; inputs differ" if c.inputs_differ and c.controller != "uncontrolled" else "")
        if c.bound_verdict:
            verdict += f"; **{c.bound_verdict}**"
        lines.append(f"| {c.record} | {c.controller} | {_cm(c.study_roof_m)} | {_cm(c.built_roof_m)} | "
                     f"{_cm(c.ideal_roof_m)} | {verdict} | {_cm(ch['bound_m'])} / {_cm(ch['bound_ideal_m'])} |")
    return "\n".join(lines)


CAUSAL_REFERENCES = ("uncontrolled", "passive", "bound", "bound-ideal", "mpc")


def mpc_rows(built: dict) -> list[list]:
    """Per record (nominal plant, as built): mpc's peak roof (cm), the best other causal controller of the
    comparison and its peak roof, the certified bound (cm) and mpc / bound. Records without mpc or bound are left
    out."""
    rows = []
    for q in RECORDS:
        if (q, "mpc") not in built or (q, "bound") not in built:
            continue
        others = [(s.roof_m, c) for (r, c), s in built.items()
                  if r == q and c not in CAUSAL_REFERENCES and not c.startswith(("mpc-preview", "policy:"))]
        best, name = min(others) if others else (math.nan, "-")
        mpc = built[(q, "mpc")].roof_m
        bound = built[(q, "bound")].bound.certified_peak_roof_displacement_m
        rows.append([q, 100 * mpc, name, 100 * best, 100 * bound, mpc / bound])
    return rows


def write_comparison(ref: dict, summaries: list[RunSummary], out: Path) -> str:
    """paper_comparison.md, paper_comparison.csv and figures/paper_<record>.png from a study's summaries."""
    def by(variant, plant="nominal"):
        return {(s.quake, s.controller): s for s in summaries if s.scenario == variant and s.plant == plant}
    built, ideal = by("ideal"), by("ideal-device")
    plants = {p: by("ideal", p) for p in ("nominal", "model2", "stiffness-20")}
    cells, checks = compare(ref, built, ideal)
    md = [f"# The reference study side by side\n\nSource: {ref.get('source', '')}\n",
          "Testbed: nominal plant; `as built` is the default device (stroke guard, end stops, the real actuator), "
          "`ideal device` the earlier one (force limit only). The bounds are certified "
          "(atmd_mujoco/bound.py): no controller on that device does better. Verdicts: atmd_mujoco/paper_comparison.py.\n",
          "## Data check\n"]
    for q in RECORDS:
        d = checks[q]["stories_differing"]
        md.append(f"- {q}: uncontrolled building " + (f"differs by more than 5 % on stories {d}: its verdicts "
                                                       f"carry 'inputs differ'" if d else "reproduced within 5 % on every story"))
    md += ["", "## Peak roof displacement\n", roof_table_md(cells, checks), "",
           "## Floor-average reduction of the peak displacement (%)\n",
           "| record | controller | study (mean of its stories) | study 'Average' row as printed | testbed, as built "
           "| testbed, ideal device | verdict |", "|---|---|---|---|---|---|---|"]
    for c in cells:
        if c.controller == "uncontrolled":
            continue
        printed = "" if c.printed_average_pct is None or (c.study_reduction_pct is not None and abs(
            c.printed_average_pct - c.study_reduction_pct) < 0.05) else _pct(c.printed_average_pct)
        md.append(f"| {c.record} | {c.controller} | {_pct(c.study_reduction_pct)} | {printed} | "
                  f"{_pct(c.built_reduction_pct)} | {_pct(c.ideal_reduction_pct)} | {c.reduction_verdict}"
                  f"{'; inputs differ' if c.inputs_differ else ''} |")
    md += ["", "## The strongest causal baseline against the bound (testbed only, as built)\n",
           "| record | mpc roof (cm) | best other causal (cm) | certified bound (cm) | mpc / bound |",
           "|---|---|---|---|---|"]
    for row in mpc_rows(built):
        md.append("| {} | {:.2f} | {} {:.2f} | {:.2f} | {:.2f} |".format(*row))
    md += ["", "## Headline claims\n", "| claim | controller | study | testbed, as built | testbed, ideal device "
           "| verdict |", "|---|---|---|---|---|---|"]
    heads = headline_rows(ref, built, ideal, plants)
    for r in heads:
        md.append(f"| {r[0]} | {r[1]} | {_pct(r[2])} | {_pct(r[3])} | {_pct(r[4])} | {r[5]} |")
    md += ["", "Deviations are signed, per record: 100 (roof on the plant / roof on the nominal plant - 1), the "
               "testbed's on the device as built.", "", "## Printed values that disagree with their own reduction\n"]
    for q in RECORDS:
        for c, story, d, implied in checks[q]["suspect_cells"]:
            md.append(f"- {q} {c} story {story}: printed {d} m, its printed reduction implies {implied:.4f} m "
                      f"(shown as printed above; misprint?)")
    md += ["", "## The file's notes\n"] + [f"- {n}" for n in ref.get("notes", [])]
    text = "\n".join(md) + "\n"
    atomic_write_text(out / "paper_comparison.md", text)
    header = ["record", "controller", "study_roof_m", "built_roof_m", "ideal_roof_m", "roof_verdict",
              "bound_verdict", "study_reduction_pct", "printed_average_pct", "built_reduction_pct",
              "ideal_reduction_pct", "reduction_verdict", "inputs_differ", "bound_m", "bound_ideal_m"]
    rows = [[c.record, c.controller, c.study_roof_m, c.built_roof_m, c.ideal_roof_m, c.roof_verdict,
             c.bound_verdict, c.study_reduction_pct, c.printed_average_pct, c.built_reduction_pct,
             c.ideal_reduction_pct, c.reduction_verdict, c.inputs_differ, checks[c.record]["bound_m"],
             checks[c.record]["bound_ideal_m"]] for c in cells]
    from .report import csv_table
    atomic_write_text(out / "paper_comparison.csv", csv_table(header, rows))
    _figures(cells, checks, out / "figures")
    return text


def _figures(cells: list[Cell], checks: dict, figs: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from .colours import HATCHES, hatch_legend, style_of
    figs.mkdir(parents=True, exist_ok=True)
    for q in RECORDS:
        cs = [c for c in cells if c.record == q]
        x = np.arange(len(cs))
        fig, ax = plt.subplots(figsize=(10, 5))
        for k, (label, vals) in enumerate((("study (as printed)", [c.study_roof_m for c in cs]),
                                           ("testbed, as built", [c.built_roof_m for c in cs]),
                                           ("testbed, ideal device", [c.ideal_roof_m for c in cs]))):
            ax.bar(x + (k - 1) * 0.27, [100 * v if v is not None else 0 for v in vals], 0.27, label=label,
                   color=[style_of(c.controller).hex for c in cs], hatch=HATCHES[k], edgecolor="k", lw=0.4)
        for key, ref, label in (("bound_m", "bound", "bound (as built, certified)"),
                                ("bound_ideal_m", "bound-ideal", "bound-ideal (certified)")):
            if checks[q][key] is not None:
                ax.axhline(100 * checks[q][key], label=label, **style_of(ref).mpl)
        ax.set_xticks(x, [c.controller for c in cs])
        ax.set(ylabel="peak roof displacement (cm)", title=f"{q}: the study's claims, the testbed, the bounds")
        bars = ["study (as printed)", "testbed, as built", "testbed, ideal device"]  # hatched; colour: controller
        lines = [h for h in ax.get_legend_handles_labels()[0] if not hasattr(h, "patches")]
        hatch_legend(ax, bars, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        ax.add_artist(ax.get_legend())  # both legends beside the axes, off the bars
        ax.legend(handles=lines, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 0.75), frameon=False)
        ax.grid(axis="y", alpha=0.3)
        fig.tight_layout()
        fig.savefig(figs / f"paper_{q}.png", dpi=110)
        plt.close(fig)
