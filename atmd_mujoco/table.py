"""The comparison table `run` prints: who won, in fixed columns that fit 120 characters.

Rows: the references first (uncontrolled, passive, then the bounds), then the controllers sorted by peak roof
displacement, the least marked `*` (a run that became unstable is sorted last and never marked). A bound's `roof`
is its certified value (no force history on that device does better), its `replay` the peak of the LP force's
MuJoCo replay, which its other columns describe. On a yielding building the bound LP is the elastic building's:
its replay is a reference, not a bound, and its rows are named `elastic-ref` and `elastic-ref-ideal`.

Every cell has a fixed width: a name longer than NAME_WIDTH is shortened in the middle (its full name in a note),
a number too wide for its column loses decimals, then becomes compact scientific notation (-1e4).
"""
from __future__ import annotations

import textwrap

from .results import METRIC, RunSummary, in_unit

WIDTH = 120  # what the printed report fits
NAME_WIDTH = 22  # the controller column: mpc-preview-id:whole and the best mark fit
REFERENCES = ("uncontrolled", "passive", "bound", "bound-ideal")
ELASTIC_NAMES = {"bound": "elastic-ref", "bound-ideal": "elastic-ref-ideal"}
BEST = " *"


def num(value: float, digits: int) -> str:
    """A number to `digits` decimals, never '-0.0'."""
    text = f"{value:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def fit(value: float, digits: int, width: int) -> str:
    """`value` to `digits` decimals in at most `width` characters: fewer decimals first (-214.1 -> -214), then
    compact scientific notation (-12345.6 -> -1e4, 1.2e5); never wider than `width` unless not even '-1e99' fits."""
    for d in range(digits, -1, -1):
        text = num(value, d)
        if len(text) <= width:
            return text
    for d in range(3, -1, -1):
        mantissa, _, exponent = f"{value:.{d}e}".partition("e")
        text = f"{mantissa}e{int(exponent)}"
        if len(text) <= width:
            return text
    return text


def force_unit(newtons: float) -> tuple[str, float]:
    """The unit a force of this size reads best in: MN, kN or N (a laboratory model's forces are newtons)."""
    return ("MN", 1e6) if newtons >= 1e7 else (("kN", 1e3) if newtons >= 1e4 else ("N", 1.0))


def is_bound(r: RunSummary) -> bool:
    """A row whose roof is a certified lower bound (the bound LP on the building it ran on)."""
    return r.bound is not None and not r.bound.elastic_reference


def roof_m(r: RunSummary) -> float:
    """The row's peak roof: the certified value for a bound, the run's own otherwise."""
    return r.bound.certified_peak_roof_displacement_m if is_bound(r) else r.roof_m


def stroke_cell(r: RunSummary) -> str:
    """The peak stroke, marked when beyond s_max: `u` on a device whose stroke is unlimited (no end stops, no
    guard: the ideal device; no violation), `g` for a bound's replay past s_max between the LP's grid points (the
    LP holds the stroke at its grid only), `!` otherwise (a device whose damper would hit its end stops)."""
    s = r.response.peak_tmd_stroke_m
    if s is None:
        return "-"
    col = METRIC["peak_tmd_stroke_m"].column
    text = fit(s, col.digits, col.width - 2)  # room for the mark
    if not r.response.stroke_exceeded:
        return text
    device = r.device or {}
    if r.bound is not None and r.bound.stroke_limited:
        return text + "g"
    if r.bound is not None or not (device.get("end_stops") or device.get("stroke_guard")):
        return text + "u"
    return text + "!"


def metric_column(name: str, spec=None) -> tuple:
    """(header, unit, width, cell of a row) of a metric's declared column (results.METRICS): its largest value
    over the floors or stories for a profile, a force in the unit its building's size reads best in."""
    m = METRIC[name]
    col, unit = m.column, m.column.unit
    if col.size is not None and spec is not None:
        unit = force_unit(10 * spec.weight_N if col.size == "weight" else spec.force_limit_N)[0]  # V_b: up to ~W
    return col.head, unit, col.width, lambda r: fit(in_unit(m.of(r.response), unit), col.digits, col.width - 1)


def summary_columns(spec=None, uncontrolled_roof_m: float = 0.0) -> list:
    """(header, unit, width, cell of a row) of every column; force units from the building's size (kN and MN full
    scale, N for a lab model), the yielding building's damage after the drift. A width counts the space before.
    `red.` is the reduction of the row's roof against the uncontrolled building's (its own when there is none)."""
    def roof_reduction(r: RunSummary) -> float:
        return (100 * (1 - roof_m(r) / uncontrolled_roof_m) if uncontrolled_roof_m > 0 else
                r.reduction.displacement[-1])
    cols = [
        ("roof", "cm", 8, lambda r: fit(100 * roof_m(r), 2, 7)),
        ("red.", "%", 7, lambda r: fit(roof_reduction(r), 1, 6)),
        ("floors", "mean %", 7, lambda r: fit(r.reduction.displacement_mean, 1, 6)),
        metric_column("peak_drift_m", spec),
        metric_column("peak_base_shear_N", spec),
        metric_column("peak_abs_acceleration_mps2", spec),
        metric_column("peak_control_force_N", spec),
        ("stroke", "m", 7, stroke_cell),
        ("guard", "s", 6, lambda r: fit(r.stroke_guard_active_s or 0.0, 2, 5)),
        ("xval", "rel.", 8, lambda r: f"{r.crosscheck.crossval_max_rel_error:.1e}"),
    ]
    if spec is not None and spec.hysteresis is not None:  # a yielding building: its damage after the drift
        i = next(i for i, c in enumerate(cols) if c[0] == "drift") + 1
        cols[i:i] = [("mu", "max", 6, lambda r: fit(max(r.damage.peak_ductility), 2, 5)),
                     ("yield", "stories", 8, lambda r: str(r.damage.stories_yielded)),
                     ("resid.", "cm", 7, lambda r: fit(100 * max(map(abs, r.damage.residual_drift_m)), 3, 6))]
    return cols


REPLAY_COLUMN = ("replay", "cm", 7, lambda r: fit(100 * r.roof_m, 2, 6) if is_bound(r) else "-")


def ordered(runs: list[RunSummary]) -> tuple[list[RunSummary], RunSummary | None]:
    """The table's rows: the references in REFERENCES order, then the controllers by peak roof (unstable runs
    last); and the best controller (the least peak roof of those that ran to the end), or None."""
    refs = sorted((r for r in runs if r.controller in REFERENCES), key=lambda r: REFERENCES.index(r.controller))
    ctls = sorted((r for r in runs if r.controller not in REFERENCES), key=lambda r: (r.partial, r.roof_m))
    best = ctls[0] if ctls and not ctls[0].partial else None
    return refs + ctls, best


def row_name(r: RunSummary) -> str:
    """The row's name: the controller's, an elastic reference's on a yielding building."""
    return ELASTIC_NAMES.get(r.controller, r.controller) if r.bound and r.bound.elastic_reference else r.controller


def shortened(name: str, width: int) -> str:
    """`name` in at most `width` characters, the middle elided (the end of a policy's path:function is kept)."""
    if len(name) <= width:
        return name
    head = len("policy:") if name.startswith("policy:") else (width - 3) // 3
    return name[:head] + "..." + name[len(name) - (width - 3 - head):]


def wrapped(text: str) -> str:
    return textwrap.fill(text, WIDTH, subsequent_indent="  ", break_on_hyphens=False)


def wrapped_at_commas(text: str) -> str:
    """`text` within WIDTH, broken only after a comma (a device's parts: '11.1 MN/s' stays on one line)."""
    lines, line = [], ""
    for part in text.split(", "):
        candidate = f"{line}, {part}" if line else part
        if line and len(candidate) + 1 > WIDTH:  # (the comma that ends the line)
            lines.append(line + ",")
            line = "  " + part
        else:
            line = candidate
    return "\n".join(lines + [line])


def comparison_table(runs: list[RunSummary], spec=None) -> str:
    """One row per run (module docstring): peak roof displacement and its reduction against the uncontrolled
    building, the mean reduction over the floors, peak drift (and, yielding, ductility, stories yielded, residual
    drift), base shear, absolute acceleration, force, stroke, the stroke guard's intervention time and the
    cross-check; then the notes. Every line within WIDTH."""
    rows, best = ordered(runs)
    unc = next((r for r in runs if r.controller == "uncontrolled"), None)
    columns = summary_columns(spec, unc.roof_m if unc else 0.0)
    if any(is_bound(r) for r in rows):
        columns.insert(1, REPLAY_COLUMN)
    cell = lambda text, w: f" {text:>{w - 1}}"  # noqa: E731  (a space before each: an overlong value stays apart)
    head = f"{'controller':<{NAME_WIDTH}}" + "".join(cell(h, w) for h, _, w, _ in columns)
    units = f"{'':<{NAME_WIDTH}}" + "".join(cell(u, w) for _, u, w, _ in columns)
    lines = [head, units, "-" * len(head)]
    long_names = []
    for r in rows:
        mark = BEST if r is best else ""
        name = row_name(r)
        shown = shortened(name, NAME_WIDTH - len(BEST))
        if shown != name:
            long_names.append(f"{shown} = {name}")
        lines.append(f"{shown + mark:<{NAME_WIDTH}}" + "".join(cell(fn(r), w) for _, _, w, fn in columns))
    notes = ["roof: peak roof displacement; red.: its reduction against the uncontrolled building; floors: the mean "
             "over the floors of each floor's reduction; stroke: ! beyond s_max, u beyond s_max on a device of "
             "unlimited stroke (no violation); guard: time the stroke guard changed the force; xval: MuJoCo "
             "against the analytic model (max rel. error)"]
    if best is not None:
        notes.append(f"*: the least peak roof of the controllers ({best.controller}); the references come first, "
                     f"the controllers by peak roof")
    if spec is not None and spec.hysteresis is not None:
        notes.append("mu: peak ductility demand (drift / yield drift) of the worst story; yield: stories with mu > 1; "
                     "resid.: the largest residual story drift")
    notes += [f"{n}" for n in long_names]
    notes += bound_notes(rows)
    return "\n".join(lines + [wrapped(n) for n in notes])


def bound_notes(rows: list[RunSummary]) -> list[str]:
    out = []
    for r in rows:
        b = r.bound
        if b is None:
            continue
        if b.elastic_reference:
            out.append(f"{row_name(r)} ({b.device}): elastic reference, not a bound: the force of the elastic "
                       f"building's bound LP (--controller {r.controller}) replayed on this yielding building, "
                       f"which no bound covers; the elastic building's certified peak roof is "
                       f"{100 * b.certified_peak_roof_displacement_m:.2f} cm")
            continue
        grid = (f"; its replay's stroke passes s_max between the LP's {1e3 * b.grid_s:g} ms grid points, where the "
                f"LP holds it (g)" if b.stroke_limited and r.response.stroke_exceeded else "")
        free = "; the ideal device's stroke is unlimited (u)" if not b.stroke_limited else ""
        out.append(f"{r.controller} ({b.device}): roof is the certified peak roof, no force history on this "
                   f"device does better (LP optimum {100 * b.lp_peak_roof_displacement_m:.2f} cm, gap "
                   f"{100 * b.gap:.1f}%); replay and the other columns: the LP force replayed in MuJoCo{grid}{free}")
    return out


def floors_table(runs: list[RunSummary]) -> str:
    """Per-floor peak displacement (cm) and reduction (%), in the comparison table's order, controllers in blocks
    that fit WIDTH."""
    rows, _ = ordered(runs)
    n = len(rows[0].response.peak_displacement_m)
    col = 13  # a name of up to 12 characters (uncontrolled); a longer one shortened, its full name under the block
    per_block = (WIDTH - 5) // (col + 6)
    blocks = []
    for start in range(0, len(rows), per_block):
        chunk = rows[start:start + per_block]
        names = [shortened(row_name(r), col - 1) for r in chunk]
        head = f"{'floor':>5}" + "".join(f"{s:>{col}}{'red.%':>6}" for s in names)
        lines = [head, "-" * len(head)]
        for i in range(n):
            lines.append(f"{i + 1:>5}" + "".join(f" {fit(100 * r.response.peak_displacement_m[i], 2, col - 1):>{col - 1}}"
                                                  f" {fit(r.reduction.displacement[i], 1, 5):>5}" for r in chunk))
        lines.append(f"{'mean':>5}" + "".join(f"{'':>{col}} {fit(r.reduction.displacement_mean, 1, 5):>5}"
                                               for r in chunk))
        lines += [wrapped(f"{s} = {row_name(r)}") for s, r in zip(names, chunk) if s != row_name(r)]
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)
