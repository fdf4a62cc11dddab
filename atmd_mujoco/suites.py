"""Record sets: `run --quake <set>` over every record of a FEMA P695 set, the scaling of each run's record, and the
statistics of a set's runs (medians, dispersions, paired ratios to the passive TMD) as tables and figures.

A set's runs are grouped by (controller, set, plant, variant); a paired comparison pairs two controllers' runs on
the same record, plant and variant (stats.py has the statistics).
"""
from __future__ import annotations

import copy
import csv
import io
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from . import UserError
from .io import atomic_write_text
from .results import RecordScaling, RunSummary
from .records import FEMA_SETS, fema_set
from .scaling import ScaledRecord, parse_scaling, scale_record
from .stats import RESPONSE, RESPONSES, median_beta, paired, response, verdict

REFERENCE = "passive"


def is_set(quake: str) -> bool:
    return quake in FEMA_SETS


def run_scaling(args, record, spec) -> ScaledRecord:
    """The record of a run scaled by --scaling (the set of a set's run: args.record_set)."""
    scaling = parse_scaling(getattr(args, "scaling", None) or "as-recorded")
    if scaling.rule != "as-recorded" and (args.scale is not None or args.pga is not None):
        raise UserError(f"--scaling {scaling} scales the record itself; drop --scale and --pga (or use "
                        f"--scaling as-recorded)")
    return scale_record(args.quake, record, scaling, spec, getattr(args, "record_set", None))


def record_set_name(summary: RunSummary) -> str:
    """The set a run's record belongs to ('single' for a record outside the sets)."""
    return (summary.scaling.set if summary.scaling else None) or "single"


# --- run --quake <set> ----------------------------------------------------------------------------------------------

def run_set(args, run, default_out_dir) -> dict:
    """Every record of the set through `run` (run.run), one after another, each in out/<record>/; then one summary
    (out/summary.json) and the table of medians. (run.py passes its run and default_out_dir: no import cycle.)"""
    parse_scaling(args.scaling or "as-recorded")  # a bad rule: refused before the first run
    if args.scale is not None or args.pga is not None:
        raise UserError(f"--quake {args.quake} is a record set: scale it with --scaling (as-recorded, p695:G, "
                        f"sa_t1:G), not --scale or --pga")
    names = fema_set(args.quake)
    out = Path(args.out) if args.out else default_out_dir("run", args.quake)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    per_record, warnings, runs = [], [], []
    for i, name in enumerate(names, 1):
        sub = copy.copy(args)
        sub.quake, sub.out, sub.record_set = name, str(out / name.replace(":", "-")), args.quake
        t = time.perf_counter()
        s = run(sub, quiet=True)
        per_record.append(s)
        warnings += [f"{name}: {w}" for w in s["warnings"]]
        these = [RunSummary.from_dict(r) for r in s["runs"]]  # run's summary.json, typed
        runs += these
        roofs = ", ".join(f"{r.controller} {100 * r.roof_m:.2f}" for r in these)
        print(f"[{i}/{len(names)}] {name} x{s['scaling']['scale_factor']:.3g}: peak roof (cm) {roofs} "
              f"({time.perf_counter() - t:.0f} s)", file=sys.stderr, flush=True)
    sc = per_record[0]["scaling"]
    summary = {"record_set": args.quake, "scaling": sc["rule"], "t1_s": sc["t1_s"], "n_records": len(names),
               "records": [s["scaling"] for s in per_record], "medians": group_table_rows(runs),
               "paired": paired_rows(runs), "warnings": warnings, "partial": any(s["partial"] for s in per_record),
               "out_dir": str(out), "runs": [r.to_dict() for r in runs], "wall_s": time.perf_counter() - t0}
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1))
    stream = sys.stderr if args.json else sys.stdout
    print(f"set {args.quake}: {len(names)} records, scaling {sc['rule']}, T1 = {sc['t1_s']:.3f} s; "
          f"Sa(T1, 5 %) after scaling: median {np.median([r['sa_t1_after_g'] for r in summary['records']]):.3f} g",
          file=stream)
    print(medians_table(runs), file=stream)
    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"\nwrote {out}/summary.json and one folder per record in {summary['wall_s']:.0f} s", file=stream)
    if args.json:
        print(json.dumps(summary, indent=1))
    return summary


# --- statistics of a set's runs -------------------------------------------------------------------------------------

def _groups(runs: list[RunSummary]) -> dict[tuple, list[RunSummary]]:
    out: dict[tuple, list[RunSummary]] = {}
    for r in runs:
        out.setdefault((r.controller, record_set_name(r), r.plant, r.scenario), []).append(r)
    return out


def group_table_rows(runs: list[RunSummary]) -> list[dict]:
    """Per controller, set, plant and variant: the median and beta of every response."""
    rows = []
    for (ctl, set_name, plant, variant), group in _groups(runs).items():
        row = {"controller": ctl, "set": set_name, "plant": plant, "variant": variant, "n": len(group)}
        for key, *_ in RESPONSES:
            values = [v for v in (response(r, key) for r in group) if v is not None]
            d = median_beta(values)
            row[f"{key}_median"], row[f"{key}_beta"] = d.median, d.beta
        rows.append(row)
    return rows


def _pairs(runs: list[RunSummary], a: str, b: str, set_name: str, plant: str, variant: str, key: str):
    """Values of a and b on the records both ran (same set, plant, variant), in record order."""
    by = {}
    for r in runs:
        if record_set_name(r) == set_name and r.plant == plant and r.scenario == variant:
            by.setdefault(r.controller, {})[r.quake] = r
    common = sorted(set(by.get(a, {})) & set(by.get(b, {})))
    va = [response(by[a][q], key) for q in common]
    vb = [response(by[b][q], key) for q in common]
    keep = [i for i in range(len(common)) if va[i] is not None and vb[i] is not None]
    return [va[i] for i in keep], [vb[i] for i in keep]


PAIRED_RESPONSES = ("roof", "drift_ratio", "floor_acc", "base_shear")  # the structure's: a passive TMD has them too


def paired_rows(runs: list[RunSummary], reference: str = REFERENCE) -> list[dict]:
    """Every controller against the reference on the same records: the paired statistics of each response."""
    rows = []
    for (ctl, set_name, plant, variant) in _groups(runs):
        if ctl in (reference, "uncontrolled") and variant == "ideal":
            continue
        for key in PAIRED_RESPONSES:
            a, b = _pairs(runs, ctl, reference, set_name, plant, "ideal" if ctl == reference else variant, key)
            if not a:
                continue
            rows.append({"controller": ctl, "reference": reference, "set": set_name, "plant": plant,
                         "variant": variant, "response": key, **paired(a, b).to_dict()})
    return rows


def medians_table(runs: list[RunSummary]) -> str:
    """Per set and plant, one row per controller: the median (beta) of each response over the records and the median
    peak roof over the passive TMD's with its 95 % paired bootstrap interval (fits 120 columns)."""
    rows = sorted(group_table_rows(runs), key=lambda r: (r["set"], r["plant"] != "nominal", r["plant"], r["variant"]))
    ratio = {(p["controller"], p["set"], p["plant"], p["variant"]): p for p in paired_rows(runs)
             if p["response"] == "roof"}
    # 12 columns per response, "median (beta)" with the median in 3 digits and no exponent (1110, not 1.11e+03);
    # the guard time, zero on most records (no beta), its median alone: 12 + 6 x 13 + 9 + 21 = 120 columns
    width = {key: 9 if key == "guard" else 13 for key, *_ in RESPONSES}
    head = f"{'controller':<12}" + "".join(f"{key[:width[key] - 1]:>{width[key]}}" for key, *_ in RESPONSES) \
        + f"{'roof/passive':>21}"
    units = f"{'':<12}" + "".join(f"{unit if key == 'guard' else unit + ' (beta)':>{width[key]}}"
                                  for key, _, unit, _, _ in RESPONSES) + f"{'[95% CI]':>21}"
    lines = ["Medians over the records, and beta (log-std), of each peak response:", head, units]
    group = None
    for row in rows:
        if (row["set"], row["plant"], row["variant"]) != group:
            group = (row["set"], row["plant"], row["variant"])
            variant = "" if row["variant"] == "ideal" else f", {row['variant']}"
            lines += ["-" * len(head), f"set {row['set']}, plant {row['plant']}{variant}: {row['n']} records"]
        line = f"{row['controller']:<12}"
        for key, *_ in RESPONSES:
            m, b, scale = row[f"{key}_median"], row[f"{key}_beta"], RESPONSE[key][3]
            beta = "" if key == "guard" else f" ({'-' if not math.isfinite(b) else f'{b:.2f}'})"
            cell = "-" if not math.isfinite(m) else _three_digits(m * scale) + beta
            line += f" {cell:>{width[key] - 1}}"  # (a space before each: an overlong value stays apart)
        p = ratio.get((row["controller"], row["set"], row["plant"], row["variant"]))
        interval = "" if p is None else f"{p['median_ratio']:.3f} [{p['ci_low']:.3f}, {p['ci_high']:.3f}]"
        lines.append(line + f"{interval:>21}")
    return "\n".join(lines)


def _three_digits(v: float) -> str:
    """Three significant digits, never an exponent: 1110, 10.4, 0.485, 0.00545."""
    return f"{v:.0f}" if abs(v) >= 100 else f"{v:.3g}"


# --- the study's report -------------------------------------------------------------------------------------------

CLAIM = ("at2nf", "osac")  # the reference study: AT2NF beats OSAC far- and near-field, nominal and perturbed
CLAIM_PLANTS = ("nominal", "stiffness-20")


def claim_verdicts(runs: list[RunSummary], key: str = "roof") -> list[str]:
    """The reference study's claim, per set and plant, as sentences from the paired numbers."""
    a, b = CLAIM
    out = []
    sets = sorted({record_set_name(r) for r in runs})
    plants = sorted({r.plant for r in runs}, key=lambda p: (p not in CLAIM_PLANTS, p))
    for set_name in sets:
        for plant in plants:
            va, vb = _pairs(runs, a, b, set_name, plant, "ideal", key)
            if va:
                out.append(verdict(paired(va, vb), "AT2NF", "OSAC", f"{set_name}, plant {plant}, "
                                                                    f"{RESPONSE[key][0]}"))
    return out


def _csv(rows: list[RunSummary]) -> str:
    if not rows:
        return ""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def suite_tables_md(runs: list[RunSummary], scalings: list[RecordScaling] | None = None) -> str:
    """The markdown of a set study: scaling, the medians and betas, the paired ratios, the verdict."""
    lines = []
    if scalings:
        f = [s.scale_factor for s in scalings]
        t1 = scalings[0].t1_s
        lines += [f"Scaling {scalings[0].rule}, T1 = {t1:.3f} s; {len(scalings)} records, scale factors "
                  f"{min(f):.3g} to {max(f):.3g} (median {np.median(f):.3g}); Sa(T1, 5 %) after scaling median "
                  f"{np.median([s.sa_t1_after_g for s in scalings]):.3f} g.", ""]
        out_of = [s.record for s in scalings if s.out_of_range]
        if out_of:
            lines += [f"Scaled by more than 10x or less than 0.1x: {', '.join(out_of)}.", ""]
    lines += ["### Medians and dispersions", "",
              "Median over the records and beta (the lognormal MLE log-standard deviation) of each peak response.",
              ""]
    head = ["controller", "set", "plant", "n"] + [f"{k} ({u})" for k, _, u, _, _ in RESPONSES]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in group_table_rows(runs):
        if row["variant"] != "ideal":
            continue
        cells = [row["controller"], row["set"], row["plant"], str(row["n"])]
        for key, *_ in RESPONSES:
            m, b = row[f"{key}_median"], row[f"{key}_beta"]
            cells.append("-" if not math.isfinite(m) else
                         f"{m * RESPONSE[key][3]:.3g} ({'-' if not math.isfinite(b) else f'{b:.2f}'})")
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "### Paired ratios to the passive TMD", "",
              "Record by record, each controller's peak over the passive TMD's on the same record: the median, its "
              "95 % paired bootstrap interval (scipy.stats.bootstrap, percentile, 9999 resamples, seed 0), the share "
              "of records where the controller is better, and the two-sided Wilcoxon signed-rank p of the log "
              "ratios (scipy.stats.wilcoxon).", "",
              "| controller | set | plant | response | n | median ratio [95 % CI] | better | Wilcoxon p |",
              "|---|---|---|---|---|---|---|---|"]
    for p in paired_rows(runs):
        if p["variant"] != "ideal":
            continue
        lines.append(f"| {p['controller']} | {p['set']} | {p['plant']} | {p['response']} | {p['n']} | "
                     f"{p['median_ratio']:.3f} [{p['ci_low']:.3f}, {p['ci_high']:.3f}] | {p['better']}/{p['n']} | "
                     f"{p['p_value']:.2g} |")
    fired = [r for r in runs if r.plant_event]
    if fired:
        ev = fired[0].plant_event
        when = f"at t = {ev.time_s:g} s" if ev.time_s is not None else \
            f"when its drift ratio first passed {100 * ev.drift_ratio:g} %"
        lines += ["", "### The plant event", "", f"{ev.where} lost {100 * ev.loss:g} % of its stiffness {when}.", "",
                  "| controller | set | plant | fired on | median time fired (s) |", "|---|---|---|---|---|"]
        for (ctl, set_name, plant, variant), group in _groups(fired).items():
            times = [r.plant_event.time_s_fired for r in group if r.plant_event.fired]
            lines.append(f"| {ctl} | {set_name} | {plant} | {len(times)}/{len(group)} | "
                         f"{np.median(times) if times else math.nan:.2f} |")
    verdicts = claim_verdicts(runs)
    if verdicts:
        lines += ["", "### The reference study's claim: AT2NF better than OSAC", ""] + [f"- {v}" for v in verdicts]
    return "\n".join(lines) + "\n"


def write_suite_report(runs: list[RunSummary], out: Path, scalings: list[RecordScaling] | None = None) -> str:
    """tables/suites_medians.csv, tables/suites_paired.csv, suites.md, figures/forest.png, figures/strip_<r>.png."""
    (out / "tables").mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "tables" / "suites_medians.csv", _csv(group_table_rows(runs)))
    atomic_write_text(out / "tables" / "suites_paired.csv", _csv(paired_rows(runs)))
    md = suite_tables_md(runs, scalings)
    atomic_write_text(out / "suites.md", md)
    write_suite_figures(runs, out / "figures")
    return md


def write_suite_figures(runs: list[RunSummary], folder: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from .io import atomic_savefig
    folder.mkdir(parents=True, exist_ok=True)
    rows = [p for p in paired_rows(runs) if p["response"] == "roof" and p["variant"] == "ideal"]
    sets = sorted({p["set"] for p in rows})
    if rows:
        ctls = sorted({p["controller"] for p in rows})
        plants = sorted({p["plant"] for p in rows}, key=lambda p: (p != "nominal", p))
        fig, axes = plt.subplots(1, len(sets), figsize=(4.5 * len(sets), 0.5 * len(ctls) * len(plants) + 1.5),
                                 sharex=True, sharey=True, squeeze=False)
        for ax, set_name in zip(axes[0], sets):
            for j, plant in enumerate(plants):
                for i, c in enumerate(ctls):
                    p = next((p for p in rows if p["set"] == set_name and p["plant"] == plant
                              and p["controller"] == c), None)
                    if p is None:
                        continue
                    y = i + 0.25 * (j - (len(plants) - 1) / 2)
                    ax.errorbar(p["median_ratio"], y, xerr=[[p["median_ratio"] - p["ci_low"]],
                                                            [p["ci_high"] - p["median_ratio"]]],
                                fmt="os"[j % 2], color=f"C{j}", label=plant if i == 0 else None, capsize=3)
            ax.axvline(1.0, color="k", lw=0.8)
            ax.set_title(set_name)
            ax.set_xlabel("peak roof / passive TMD's (median, 95 % CI)")
            ax.set_yticks(range(len(ctls)), ctls)
            ax.legend(fontsize=8)
        fig.tight_layout()
        atomic_savefig(fig, folder / "forest.png")
        plt.close(fig)
    for key, label, unit, _, scale in RESPONSES:
        groups = _groups([r for r in runs if r.scenario == "ideal"])
        ctls = sorted({c for c, *_ in groups})
        fig, ax = plt.subplots(figsize=(max(5.0, 0.9 * len(ctls) + 2), 4))
        keys = sorted({(s, p) for _, s, p, _ in groups})
        for k, (set_name, plant) in enumerate(keys):
            for i, c in enumerate(ctls):
                vals = [v for v in (response(r, key) for r in groups.get((c, set_name, plant, "ideal"), []))
                        if v is not None]
                if not vals:
                    continue
                x = i + 0.8 * (k + 0.5) / len(keys) - 0.4 + np.random.default_rng(i).uniform(-0.03, 0.03, len(vals))
                ax.plot(x, np.asarray(vals) * scale, ".", color=f"C{k}", alpha=0.6,
                        label=f"{set_name}, {plant}" if i == 0 else None)
        ax.set_xticks(range(len(ctls)), ctls, rotation=30)
        ax.set_ylabel(f"{label} ({unit})")
        ax.legend(fontsize=7)
        fig.tight_layout()
        atomic_savefig(fig, folder / f"strip_{key}.png")
        plt.close(fig)
