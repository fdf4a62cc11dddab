"""A study's outputs: Markdown and CSV tables, PNG figures (matplotlib), one Rerun recording per record.

Everything here reads the run summaries (and, for time histories, the stored .npz of the nominal plant's runs, one
record at a time, so memory does not grow with the number of runs).
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from .histories import read_series, stored_histories
from .io import atomic_write_text
from .results import METRIC, EndStops, RunSummary, in_unit

CRITERIA = ("J1", "J2", "J3", "J4", "J5", "J6", "J11", "J12", "J13", "J14")
CRITERIA_LEGEND = {  # each criterion in words (atmd_mujoco/metrics.benchmark_criteria has the formulas)
    "J1": "peak story drift ratio (max over stories), over the uncontrolled building's",
    "J2": "peak absolute floor acceleration (max over floors), over the uncontrolled building's",
    "J3": "peak base shear, over the uncontrolled building's",
    "J4": "RMS story drift ratio (max over stories), over the uncontrolled building's",
    "J5": "RMS absolute floor acceleration (max over floors), over the uncontrolled building's",
    "J6": "RMS base shear, over the uncontrolled building's",
    "J11": "peak control force, over the building's weight",
    "J12": "peak damper stroke, over the uncontrolled building's peak roof displacement",
    "J13": "peak control power |f v|, over (the uncontrolled peak roof velocity x the weight)",
    "J14": "mean control power |f v|, over (the uncontrolled peak roof velocity x the weight)",
}


def markdown_table(header: list[str], rows: list[list]) -> str:
    """A Markdown table: None as '-', floats to 3 significant digits below 0.01 and from 1e4, else 2 decimals."""
    def cell(v):
        if v is None:
            return "-"
        if isinstance(v, float):
            return "0" if v == 0 else f"{v:.3g}" if abs(v) < 1e-2 or abs(v) >= 1e4 else f"{v:.2f}"
        return str(v)
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(cell(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def csv_table(header: list[str], rows: list[list]) -> str:
    """CSV text of a table (the study's tables and the paper comparison)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


class Tables:
    """Collects tables, writes each as CSV and all of them into one Markdown document."""

    def __init__(self, out: Path):
        self.dir = out / "tables"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.md: list[str] = []

    def add(self, name: str, title: str, header: list[str], rows: list[list]) -> None:
        atomic_write_text(self.dir / f"{name}.csv", csv_table(header, rows))
        self.md.append(f"### {title}\n\n{markdown_table(header, rows)}\n")


Index = dict  # (quake, plant, controller) -> RunSummary


def index(summaries: list[RunSummary], variant: str = "ideal") -> Index:
    return {(s.quake, s.plant, s.controller): s for s in summaries if s.scenario == variant}


def quakes_of(summaries: list[RunSummary]) -> list[str]:
    """The records, in the order of the runs."""
    return list(dict.fromkeys(s.quake for s in summaries))


def against_the_best(peaks: dict, c: str) -> list:
    """From peaks {(plant, controller): peak roof} of the controlled runs: on how many plants c's peak is the least
    (ties count for each), and c's peak over the least of the other controllers' on the same plant, median and
    worst over the plants (blank where c has no run or no other controller ran)."""
    best_in, ratios = 0, []
    for p in sorted({p for p, _ in peaks}):
        if (p, c) not in peaks:
            continue
        others = [v for (q, o), v in peaks.items() if q == p and o != c]
        if not others:
            continue
        best_in += peaks[(p, c)] <= min(others)
        ratios.append(peaks[(p, c)] / min(others))
    if not ratios:
        return ["", "", ""]
    return [best_in, float(np.median(ratios)), max(ratios)]


def label_of(metric: str) -> str:
    """A metric's column header in a study's tables: its label and unit (results.METRICS)."""
    col = METRIC[metric].column
    return f"{col.label} ({col.unit})"


def shown(metric: str, r: RunSummary):
    """A metric's cell in a study's tables: in its column's unit, a profile's largest value."""
    m = METRIC[metric]
    v = m.of(r.response)
    return None if v is None else in_unit(v, m.column.unit)


def displacement_table(t: Tables, q: str, runs: list[RunSummary], n_floors: int) -> None:
    """Per floor: each controller's peak displacement and its reduction, with the mean reduction."""
    header = ["story"] + [x for r in runs for x in (f"{r.controller} (cm)", "red. %")]
    rows = [[i + 1] + [x for r in runs for x in (in_unit(r.response.peak_displacement_m[i], "cm"),
                                                 r.reduction.displacement[i])] for i in range(n_floors)]
    rows.append(["average"] + [x for r in runs for x in ("", r.reduction.displacement_mean)])
    t.add(f"{q}_displacement", f"{q}, nominal plant: peak floor displacement and reduction against the "
                              f"uncontrolled building", header, rows)


def response_table(t: Tables, q: str, runs: list[RunSummary], uncontrolled: RunSummary) -> None:
    """Per controller: acceleration, base shear, RMS roof (each with its reduction), drift, force, stroke."""
    header = ["controller", label_of("peak_abs_acceleration_mps2"), "red. %", label_of("peak_base_shear_N"),
              "red. %", label_of("rms_roof_displacement_m"), "red. %", label_of("peak_drift_m"),
              label_of("peak_control_force_N"), label_of("peak_tmd_stroke_m"), "stroke > s_max", "fallback"]
    unc_acc = shown("peak_abs_acceleration_mps2", uncontrolled)
    rows = [[r.controller, shown("peak_abs_acceleration_mps2", r),
             100 * (1 - shown("peak_abs_acceleration_mps2", r) / unc_acc),
             shown("peak_base_shear_N", r), r.reduction.base_shear, shown("rms_roof_displacement_m", r),
             r.reduction.rms_roof_displacement, shown("peak_drift_m", r), shown("peak_control_force_N", r),
             shown("peak_tmd_stroke_m", r), r.response.stroke_exceeded, "yes" if r.fallback else ""] for r in runs]
    t.add(f"{q}_response", f"{q}, nominal plant: acceleration, base shear, RMS, force, stroke", header, rows)


def criteria_table(t: Tables, q: str, runs: list[RunSummary]) -> None:
    """The benchmark criteria J1-J14 of each controlled run."""
    rows = [[r.controller] + [getattr(r.criteria, j) for j in CRITERIA] for r in runs
            if r.controller != "uncontrolled"]
    t.add(f"{q}_criteria", f"{q}, nominal plant: benchmark evaluation criteria (Ohtori et al. 2004; legend "
                           f"below)", ["controller", *CRITERIA], rows)


def deviation_table(t: Tables, q: str, by: Index, ctls: list[str], others: list[str]) -> None:
    """Each controller's peak roof and peak drift on the other plants, against its own nominal result (%)."""
    header = ["controller"] + [x for p in others for x in (f"{p} roof %", f"{p} drift %")]
    rows = []
    for c in ctls:
        nom = by.get((q, "nominal", c))
        if nom is None:
            continue
        row = [c]
        for p in others:
            r = by.get((q, p, c))
            row += ["", ""] if r is None else [
                100 * (r.roof_m / nom.roof_m - 1),
                100 * (max(r.response.peak_drift_m) / max(nom.response.peak_drift_m) - 1)]
        rows.append(row)
    t.add(f"{q}_deviation", f"{q}: deviation (%) of each controller's peak roof displacement and peak drift "
                            f"from its own nominal result", header, rows)


def monte_carlo_table(t: Tables, summaries: list[RunSummary], by: Index, study, ctls: list[str],
                      quakes: list[str]) -> None:
    """Over the random plants: each controller's peak roof (mean, percentiles, worst), its average reduction and
    how it fares against the best of the others."""
    names = {p.name for p in study.mc_plants}
    header = ["record", "controller", "runs", "mean roof (cm)", "p5", "p50", "p95", "worst roof (cm)",
              "mean red. %", "worst red. %", "best in", "vs best other p50", "vs best other worst"]
    rows = []
    for q in quakes:
        peaks = {(p, c): by[(q, p, c)].roof_m for p in names for c in ctls
                 if c != "uncontrolled" and (q, p, c) in by}
        for c in ctls:
            rs = [s for s in summaries if s.quake == q and s.controller == c and s.plant in names]
            if not rs:
                continue
            roof = np.array([in_unit(s.roof_m, "cm") for s in rs])
            red = np.array([s.reduction.displacement_mean for s in rs])
            rows.append([q, c, len(rs), roof.mean(), *np.percentile(roof, [5, 50, 95]), roof.max(), red.mean(),
                         red.min(), *against_the_best(peaks, c)])
    drawn = ", ".join(f"{k} in [{lo:g}, {hi:g}]" for k, (lo, hi) in study.mc_ranges.items())
    t.add("monte_carlo", f"Monte Carlo: {len(study.mc_plants)} random plants ({drawn}; seed "
                         f"{study.monte_carlo.get('seed', 0)}), peak roof displacement and average reduction per "
                         f"controller; best in: on how many plants its peak roof is the least of the controlled "
                         f"runs; vs best other: its peak over the least of the others', median and worst over "
                         f"the plants", header, rows)


def degradation_table(t: Tables, summaries: list[RunSummary], by: Index, scenario: str, ctls: list[str],
                      quakes: list[str]) -> None:
    """Each controller under a scenario (nominal plant) against its own ideal run."""
    imp = index(summaries, scenario)
    header = ["record", "controller", "ideal roof (cm)", f"{scenario} roof (cm)", "change %", "ideal avg red. %",
              f"{scenario} avg red. %", "peak force (kN)", "peak stroke (m)", "impacts", "bumper (MN)",
              "fallback", "partial"]
    rows = []
    for q in quakes:
        for c in ctls:
            a, b = by.get((q, "nominal", c)), imp.get((q, "nominal", c))
            if a is None or b is None:
                continue
            stops = b.end_stops or EndStops(0, 0.0)
            rows.append([q, c, in_unit(a.roof_m, "cm"), in_unit(b.roof_m, "cm"), 100 * (b.roof_m / a.roof_m - 1),
                         a.reduction.displacement_mean, b.reduction.displacement_mean,
                         in_unit(b.response.peak_control_force_N, "kN"), b.response.peak_tmd_stroke_m,
                         stops.stroke_impacts, in_unit(stops.peak_bumper_force_N, "MN"),
                         b.fallback.reason if b.fallback else "", "yes" if b.partial else ""])
    t.add(f"degradation_{scenario}", f"Degradation under the scenario '{scenario}' (nominal plant): each "
                                     f"controller against its own ideal run", header, rows)


def write_tables(summaries: list[RunSummary], study, spec, out: Path) -> str:
    """tables.md and tables/*.csv: per record the displacement, response and criteria tables, then the plants'
    deviations, the Monte Carlo plants, each scenario's degradation, a yielding building's damage and the price of
    the device."""
    by = index(summaries)
    quakes = quakes_of(summaries)
    ctls = list(study.controllers)
    t = Tables(out)
    for q in quakes:
        runs = [by[(q, "nominal", c)] for c in ctls if (q, "nominal", c) in by]
        displacement_table(t, q, runs, spec.n_floors)
        response_table(t, q, runs, by[(q, "nominal", "uncontrolled")])
        criteria_table(t, q, runs)
    others = [p.name for p in study.plants if p.name != "nominal"]
    if others:
        for q in quakes:
            deviation_table(t, q, by, ctls, others)
    if study.mc_plants:
        monte_carlo_table(t, summaries, by, study, ctls, quakes)
    for scenario in study.scenarios:
        degradation_table(t, summaries, by, scenario, ctls, quakes)
    if spec.hysteresis is not None:
        for name, title, header, rows in damage_tables(summaries, ctls, quakes):
            t.add(name, title, header, rows)
    header, rows = device_price_rows(summaries, ctls)
    if rows:
        t.add("device_price", "The device as built against the ideal device (nominal plant): peak roof displacement "
                              "(cm), the price of the device (built / ideal - 1, %), peak stroke and impacts on the "
                              "device as built; the bounds are certified values", header, rows)
    legend = "### The criteria J1-J14 (Ohtori et al. 2004; J1-J6 below 1: better than the uncontrolled building)\n\n" + \
        "\n".join(f"- {j}: {words}" for j, words in CRITERIA_LEGEND.items()) + "\n"
    text = f"# Study {study.name}\n\n" + "\n".join(t.md) + "\n" + legend
    atomic_write_text(out / "tables.md", text)
    return text


def controller_label(r: RunSummary) -> str:
    """A run's row name; the bound replayed on a yielding building says it is no bound there."""
    elastic = r.bound is not None and r.bound.elastic_reference
    return f"{r.controller} (elastic reference, not a bound)" if elastic else r.controller


def damage_tables(summaries: list[RunSummary], ctls: list[str], quakes: list[str]) -> list[tuple]:
    """A yielding building's damage: per controller and record (nominal plant) the peak roof, the worst story's
    ductility demand, the stories that yielded and the largest residual drift; and over every record and plant,
    in how many cases each controller kept the building elastic (no story past its yield drift)."""
    by = index(summaries)
    header = ["controller"] + [x for q in quakes for x in (f"{q} roof (cm)", f"{q} mu", f"{q} yielded",
                                                           f"{q} resid. (cm)")]
    rows = []
    for c in ctls:
        runs = [by.get((q, "nominal", c)) for q in quakes]
        if not any(runs):
            continue
        label = controller_label(next(r for r in runs if r))
        rows.append([label] + [x for r in runs for x in (("", "", "", "") if r is None else (
            in_unit(r.roof_m, "cm"), max(r.damage.peak_ductility), r.damage.stories_yielded,
            in_unit(max(map(abs, r.damage.residual_drift_m)), "cm")))])
    out = [("damage", "Yielding building, nominal plant: peak roof displacement, peak ductility demand (the worst "
                      "story's drift over its yield drift), stories yielded (ductility > 1) and the largest residual "
                      "story drift", header, rows)]
    rows = []
    for c in ctls:
        rs = [s for s in summaries if s.controller == c and s.scenario == "ideal" and s.damage is not None]
        if rs:
            rows.append([controller_label(rs[0]), len(rs), sum(s.damage.stories_yielded == 0 for s in rs),
                         max(max(s.damage.peak_ductility) for s in rs),
                         sum(sum(s.damage.hysteretic_energy_J) for s in rs) / len(rs) / 1e3])
    out.append(("elastic", "Which controllers keep the yielding building elastic: over every record and plant, the "
                           "runs, those with no story yielded, the worst ductility demand and the mean total "
                           "hysteretic energy", ["controller", "runs", "elastic runs", "worst mu", "mean E_h (kJ)"],
                rows))
    return out


def device_price_rows(summaries: list[RunSummary], ctls: list[str]) -> tuple[list[str], list[list]]:
    """Per record and controller: peak roof on the device as built and on the ideal device, the price of the
    device, the built device's peak stroke and impacts, the guard's intervention time; the bound rows show the
    certified values (`bound` on the built device, `bound-ideal` on the ideal one)."""
    built, ideal = index(summaries), index(summaries, "ideal-device")
    header = ["record", "controller", "built roof (cm)", "ideal roof (cm)", "price %", "built stroke (m)",
              "impacts", "guard active (s)"]
    rows = []
    for q in quakes_of(summaries):
        for c in ctls:
            if c in ("bound", "bound-ideal", "uncontrolled"):
                continue
            a = built.get((q, "nominal", c))
            if a is None:
                continue
            b = ideal.get((q, "nominal", c), a if c == "passive" else None)
            ra = in_unit(a.roof_m, "cm")
            rb = None if b is None else in_unit(b.roof_m, "cm")
            rows.append([q, c, ra, "" if rb is None else rb, "" if rb is None else 100 * (ra / rb - 1),
                         a.response.peak_tmd_stroke_m, a.end_stops.stroke_impacts if a.end_stops else "",
                         a.stroke_guard_active_s])
        cb, ci = built.get((q, "nominal", "bound")), built.get((q, "nominal", "bound-ideal"))
        if cb or ci:
            vb = None if cb is None else in_unit(cb.bound.certified_peak_roof_displacement_m, "cm")
            vi = None if ci is None else in_unit(ci.bound.certified_peak_roof_displacement_m, "cm")
            label = "bound (elastic reference, not a bound)" if (cb or ci).bound.elastic_reference else \
                "bound (certified)"
            rows.append([q, label, "" if vb is None else vb, "" if vi is None else vi,
                         "" if vb is None or vi is None else 100 * (vb / vi - 1), "", "", ""])
    return header, rows


def _nominal_tasks(tasks, summaries: list[RunSummary], quake: str):
    """The nominal plant's runs on one record that kept their histories, in the study's controller order."""
    quake_of = {s.key: s.quake for s in summaries}
    return [t for t in tasks if t.plant.name == "nominal" and t.keep_histories and quake_of.get(t.key) == quake]


def _load_hist(out: Path, key: str) -> dict | None:
    path = out / "runs" / f"{key}.npz"
    if not path.is_file():
        return None
    with np.load(path) as f:
        h = read_series(f)
        h.update({k: f[k] for k in f.files if k.startswith("signal")})
        return h


def write_figures(summaries: list[RunSummary], tasks, study, spec, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    by = index(summaries)
    quakes = quakes_of(summaries)
    ctls = study.controllers
    from .colours import HATCHES, hatch_legend, style_of
    stories = np.arange(1, spec.n_floors + 1)
    for q in quakes:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 6), sharey=True)
        for c in ctls:
            r = by.get((q, "nominal", c))
            if r is None:
                continue
            st = style_of(c, ctls).mpl
            ax1.plot(100 * np.array(r.response.peak_displacement_m), stories, marker="o", ms=3, label=c, **st)
            ax2.plot(100 * np.array(r.response.peak_drift_m), stories, marker="o", ms=3, label=c, **st)
        ax1.set(xlabel="peak displacement (cm)", ylabel="floor / story", title=f"{q}: peak displacement")
        ax2.set(xlabel="peak inter-story drift (cm)", title=f"{q}: peak drift")
        for ax in (ax1, ax2):
            ax.grid(alpha=0.3)
        ax2.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)  # off the data
        fig.tight_layout()
        fig.savefig(figs / f"{q}_profiles.png", dpi=110)
        plt.close(fig)

        kept = [(t, h) for t in _nominal_tasks(tasks, summaries, q) if (h := _load_hist(out, t.key)) is not None]
        if not kept:  # no time histories were kept for this record: no history figure
            continue
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
        for t, h in kept:
            st = style_of(t.controller, ctls).mpl
            st["lw"] *= 0.6
            ax1.plot(h["t"], 100 * h["disp"][:, spec.n_floors - 1], label=t.controller, **st)
            ax2.plot(h["t"], h["abs_acc"][:, spec.n_floors - 1], label=t.controller, **st)
        ax1.set(ylabel="roof displacement (cm)", title=f"{q}, nominal plant")
        ax2.set(ylabel="roof absolute acceleration (m/s²)", xlabel="time (s)")
        ax1.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        for ax in (ax1, ax2):
            ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(figs / f"{q}_histories.png", dpi=110)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(11, 5))
    bars = [c for c in ctls if c != "uncontrolled"]
    width = 0.8 / max(1, len(quakes))
    for j, q in enumerate(quakes):
        vals = [by[(q, "nominal", c)].reduction.displacement_mean if (q, "nominal", c) in by else 0 for c in bars]
        ax.bar(np.arange(len(bars)) + j * width, vals, width, label=q, hatch=HATCHES[j % len(HATCHES)],
               color=[style_of(c, ctls).hex for c in bars], edgecolor="k", lw=0.4)
    ax.set_xticks(np.arange(len(bars)) + width * (len(quakes) - 1) / 2, bars, rotation=30)
    ax.set(ylabel="reduction of peak displacement, average over floors (%)", title="nominal plant")
    ax.axhline(0, color="k", lw=0.5)
    hatch_legend(ax, quakes, fontsize=8, title="record", loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(figs / "reductions.png", dpi=110)
    plt.close(fig)

    others = [p.name for p in study.plants if p.name != "nominal"]
    if others:
        fig, axes = plt.subplots(1, len(quakes), figsize=(4 * len(quakes), 5), sharey=True, squeeze=False)
        for ax, q in zip(axes[0], quakes):
            width = 0.8 / len(others)
            with_unc = ["uncontrolled"] + bars  # the table's first row: how the bare building itself deviates
            for j, p in enumerate(others):
                vals = []
                for c in with_unc:
                    nom, r = by.get((q, "nominal", c)), by.get((q, p, c))
                    vals.append(0 if nom is None or r is None else
                                100 * (r.roof_m / nom.roof_m - 1))
                ax.bar(np.arange(len(with_unc)) + j * width, vals, width, label=p, hatch=HATCHES[j % len(HATCHES)],
                       color=[style_of(c, ctls).hex for c in with_unc], edgecolor="k", lw=0.4)
            ax.set_xticks(np.arange(len(with_unc)) + width * (len(others) - 1) / 2, with_unc, rotation=60, fontsize=7)
            ax.set_title(q)
            ax.axhline(0, color="k", lw=0.5)
            ax.grid(alpha=0.3, axis="y")
        axes[0][0].set_ylabel("peak roof displacement vs own nominal (%)")
        hatch_legend(axes[0][-1], others, fontsize=7, title="plant", loc="upper left", bbox_to_anchor=(1.01, 1.0),
                     frameon=False)
        fig.tight_layout()
        fig.savefig(figs / "deviation.png", dpi=110)
        plt.close(fig)


def write_recordings(summaries: list[RunSummary], tasks, spec, out: Path) -> None:
    from .recording import write_recording
    rec_dir = out / "recordings"
    rec_dir.mkdir(parents=True, exist_ok=True)
    for q in quakes_of(summaries):
        runs = []
        for t in _nominal_tasks(tasks, summaries, q):
            path = out / "runs" / f"{t.key}.npz"
            if not path.is_file():
                continue
            with np.load(path) as f:
                runs.append((t.controller, stored_histories(f)))
        if runs:
            write_recording(rec_dir / f"{q}.rrd", spec, runs, title=f"study-{q}")
