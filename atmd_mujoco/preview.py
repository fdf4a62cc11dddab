"""How much knowing the future is worth: peak roof displacement against the preview P of `mpc-preview:<P>`
(`mpc` is P = 0, `mpc-preview:whole` the whole record), with the certified bound as the asymptote.

`python -m atmd_mujoco.study preview` runs models/studies/preview.yaml; the study writes preview.md, preview.csv and
figures/preview.png whenever its controllers include an `mpc-preview` variant (this module): the nominal plant's
table and figure, and when the study has other plants a table for each in preview.md and all of them in
preview_plants.csv (`study preview_perturbed`).
"""
from __future__ import annotations

import math
from pathlib import Path

from .io import atomic_write_text
from .report import csv_table, index, markdown_table, quakes_of
from .results import RunSummary

WHOLE = "whole"


def preview_seconds(controller: str) -> float | None:
    """P of a controller name: 0 for mpc, P for mpc-preview:P, inf for mpc-preview:whole; None otherwise."""
    if controller == "mpc":
        return 0.0
    base, _, arg = controller.partition(":")
    if base != "mpc-preview" or not arg:
        return None
    return math.inf if arg == WHOLE else float(arg)


def preview_controllers(summaries: list[RunSummary]) -> list[str]:
    """The study's mpc and mpc-preview names, by increasing preview."""
    return sorted({s.controller for s in summaries if preview_seconds(s.controller) is not None},
                  key=preview_seconds)


def preview_rows(summaries: list[RunSummary], plant: str = "nominal") -> tuple[list[str], list[list]]:
    """One row per record: the plant's peak roof (cm) per preview, its certified bound and the ratios."""
    by = index(summaries)
    quakes = quakes_of(summaries)
    ctls = preview_controllers(summaries)
    header = ["record"] + [f"P = {_label(preview_seconds(c))} (cm)" for c in ctls] + \
             ["whole-record plan (cm)", "bound (cm)", "mpc / bound", "whole / bound", "guard active (s, max)",
              "impacts"]
    rows = []
    for q in quakes:
        runs = [by.get((q, plant, c)) for c in ctls]
        bound = by.get((q, plant, "bound"))
        b = bound.bound.certified_peak_roof_displacement_m if bound else None
        roofs = [r.roof_m if r else None for r in runs]
        first = roofs[0] if ctls and ctls[0] == "mpc" else None
        last = roofs[-1] if ctls and preview_seconds(ctls[-1]) == math.inf else None
        plan = (runs[-1].solver or {}).get("first_plan_peak_m") if last is not None else None
        rows.append([q] + [None if x is None else 100 * x for x in roofs] + [
                     None if plan is None else 100 * plan, None if b is None else 100 * b,
                     first / b if first is not None and b else None, last / b if last is not None and b else None,
                     max((r.stroke_guard_active_s for r in runs if r), default=None),
                     sum(r.end_stops.stroke_impacts if r.end_stops else 0 for r in runs if r)])
    return header, rows


def _label(p: float) -> str:
    return "whole" if math.isinf(p) else f"{p:g} s"


def write_preview(summaries: list[RunSummary], out: Path) -> str | None:
    """preview.md, preview.csv and figures/preview.png, or None when the study has no mpc-preview run."""
    if not any(s.controller.startswith("mpc-preview") for s in summaries):
        return None
    header, rows = preview_rows(summaries)
    text = ("# Preview: peak roof displacement against the seconds of ground motion known ahead\n\n"
            "Nominal plant, the device as built. P = 0 is `mpc`; `whole` is `mpc-preview:whole` (the bound's LP "
            "re-solved with a shrinking horizon, its plan kept clear of the stroke guard); `whole-record plan` is "
            "that LP's first optimum, from rest (the least peak, on the LP's grid, of a force plan the guard "
            "passes: not a bound); the bound is the certified one (no force history on this device does better; "
            "it knows the force, rate and stroke limits, not the guard).\n\n" + markdown_table(header, rows) + "\n")
    others = [p for p in dict.fromkeys(s.plant for s in summaries) if p != "nominal"]
    plant_rows = [["nominal"] + r for r in rows]
    for plant in others:  # the controllers keep the nominal model; each plant has its own bound
        _, r = preview_rows(summaries, plant)
        text += (f"\n## Plant {plant}\n\nThe same controllers on plant {plant}, which their nominal model does not "
                 f"match; the bound is this plant's own, and `whole-record plan` is the follower's first plan on "
                 f"the nominal model (what it expected).\n\n" + markdown_table(header, r) + "\n")
        plant_rows += [[plant] + x for x in r]
    atomic_write_text(out / "preview.md", text)
    atomic_write_text(out / "preview.csv", csv_table(header, rows))
    if others:
        atomic_write_text(out / "preview_plants.csv", csv_table(["plant"] + header, plant_rows))
    _figure(summaries, out / "figures" / "preview.png")
    return text


def _figure(summaries: list[RunSummary], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from .colours import sequence, style_of
    by = index(summaries)
    quakes = quakes_of(summaries)
    ctls = preview_controllers(summaries)
    finite = [c for c in ctls if math.isfinite(preview_seconds(c))]
    x_whole = 2 * max([preview_seconds(c) for c in finite] + [1.0])  # where the whole record is drawn
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(8, 5))
    for i, q in enumerate(quakes):
        colour = sequence(i)
        xs = [preview_seconds(c) for c in finite if (q, "nominal", c) in by]
        ys = [100 * by[(q, "nominal", c)].roof_m for c in finite if (q, "nominal", c) in by]
        ax.plot([max(x, 0.1) for x in xs], ys, "o-", color=colour, label=q)
        whole = by.get((q, "nominal", f"mpc-preview:{WHOLE}"))
        if whole:
            ax.plot([x_whole], [100 * whole.roof_m], "s", color=colour)
            plan = (whole.solver or {}).get("first_plan_peak_m")
            if plan:  # the whole-record plan from rest (a plan the guard passes): hollow
                ax.plot([x_whole], [100 * plan], "o", mfc="none", ms=11, color=colour)
        bound = by.get((q, "nominal", "bound"))
        if bound:
            ax.axhline(100 * bound.bound.certified_peak_roof_displacement_m, color=colour,
                       ls=style_of("bound").dash, lw=1)
    ax.set_xscale("log")
    ticks = [0.1] + [p for p in (0.25, 0.5, 1, 2, 5) if p < x_whole] + [x_whole]
    ax.set_xticks(ticks)
    ax.set_xticklabels(["0 (mpc)"] + [f"{t:g}" for t in ticks[1:-1]] + ["whole"])
    ax.set_yscale("log")
    ax.set_xlabel("preview P (s of ground acceleration known ahead)")
    ax.set_ylabel("peak roof displacement (cm)")
    ax.set_title("mpc-preview, nominal plant, device as built (dotted: certified bound;\n"
                 "at 'whole', square: the run, ring: its first plan, from rest)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
