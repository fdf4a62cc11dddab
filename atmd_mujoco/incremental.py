"""Incremental dynamic analysis (Vamvatsikos and Cornell 2002) and its fragility curves: the library of
`python -m atmd_mujoco.ida` (its help, ida.py's docstring, says the method, the YAML's keys and the outputs).

It owns an IDA's plan (IdaPlan, parse_plan, the hunt-and-fill `next_intensity`), its runs (the study's tasks at each
record's next intensity, on the study's runners: `run_ida`), what a run gives (`Point`: peak and residual drift
ratio, collapse, the device's saturation and guard), each record's capacity per damage state (`capacity`: the
lowest Sa(T1) that reaches it, right-censored at the highest that did not), the fits (`fragilities`:
fragility.py's lognormal MLE per controller and state, with intervals and paired ratios over the passive TMD), the
16/50/84 % IDA fractiles, and the files of <out> (`write_outputs`).
"""
from __future__ import annotations

import csv
import io
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import UserError
from .io import atomic_write_text, read_yaml
from .results import RecordScaling, RunSummary
from .scaling import first_period, record_sa_g

# the damage states (Issue 42; FEMA P-58's residual-drift repairability limit is 0.5 %)
DAMAGE_STATES = (("drift_0.5", "peak drift ratio 0.5 %", "peak", 0.005),
                 ("drift_1", "peak drift ratio 1 %", "peak", 0.01),
                 ("drift_2", "peak drift ratio 2 %", "peak", 0.02),
                 ("collapse", "collapse", "collapse", None),
                 ("residual_0.5", "residual drift ratio 0.5 %", "residual", 0.005))
FRACTILES = (0.16, 0.50, 0.84)
FRAGILITY_AXIS_Z = 2.576  # a fragility plot's axis ends where its widest curve reaches Phi(2.576) = 99.5 %


@dataclass(frozen=True)
class IdaPlan:
    """The `ida` block of a study."""
    method: str = "hunt-fill"
    stripes_g: tuple[float, ...] = ()
    first_g: float = 0.1
    step_g: float = 0.2
    step_growth_g: float = 0.1
    max_g: float = 5.0
    budget: int = 10
    capacity_tolerance: float = 0.1
    collapse_drift_ratio: float = 0.10
    reference_sa_g: str | float = "mce"


def parse_plan(raw, where: str) -> IdaPlan:
    if not isinstance(raw, dict):
        raise UserError(f"{where}: ida must be a mapping (method, stripes_g or first_g, step_g, budget, ...)")
    keys = {f for f in IdaPlan.__dataclass_fields__}
    unknown = set(raw) - keys
    if unknown:
        raise UserError(f"{where}: ida: unknown key(s) {sorted(unknown)}; its keys are {', '.join(sorted(keys))}")
    method = raw.get("method", "hunt-fill")
    if method not in ("hunt-fill", "stripes"):
        raise UserError(f"{where}: ida method must be hunt-fill or stripes, got {method!r}")

    def positive(key, default, whole=False):
        v = raw.get(key, default)
        ok = isinstance(v, int) if whole else isinstance(v, (int, float))
        if isinstance(v, bool) or not ok or not (math.isfinite(v) and v > 0):
            kind = "a whole number" if whole else "a number"
            raise UserError(f"{where}: ida {key} must be {kind} above 0, got {v!r}")
        return v
    stripes = raw.get("stripes_g", [])
    if method == "stripes":
        if not isinstance(stripes, list) or not stripes or not all(
                isinstance(s, (int, float)) and not isinstance(s, bool) and s > 0 for s in stripes):
            raise UserError(f"{where}: ida stripes_g must be a list of Sa(T1) values in g above 0, got {stripes!r}")
    ref = raw.get("reference_sa_g", "mce")
    if ref != "mce" and (isinstance(ref, bool) or not isinstance(ref, (int, float)) or not ref > 0):
        raise UserError(f"{where}: ida reference_sa_g must be mce or a Sa in g above 0, got {ref!r}")
    limit = positive("collapse_drift_ratio", 0.10)
    if limit >= 1:
        raise UserError(f"{where}: ida collapse_drift_ratio {limit} is a ratio (0.10 for 10 %), not a percentage")
    return IdaPlan(method, tuple(sorted(float(s) for s in stripes)), float(positive("first_g", 0.1)),
                   float(positive("step_g", 0.2)), float(raw.get("step_growth_g", 0.1)),
                   float(positive("max_g", 5.0)), int(positive("budget", 10, whole=True)),
                   float(positive("capacity_tolerance", 0.1)), float(limit),
                   ref if ref == "mce" else float(ref))


# --- hunt and fill ------------------------------------------------------------------------------------------------

def next_intensity(points: list[tuple[float, bool]], plan: IdaPlan) -> float | None:
    """The next Sa (g) of one record's hunt-and-fill, from its runs so far [(sa, collapsed), ...] in the order
    run; None when the budget is spent (or nothing is left to refine)."""
    if len(points) >= plan.budget:
        return None
    if not points:
        return plan.first_g
    stood = sorted(sa for sa, c in points if not c)
    fell = sorted(sa for sa, c in points if c)
    top = max(sa for sa, _ in points)
    if not fell and top < plan.max_g:  # hunt: a step that grows by step_growth each run (the hunt's runs come first)
        k = len(points)
        return float(min(plan.max_g, top + plan.step_g + (k - 1) * plan.step_growth_g))
    if fell:  # bisect the collapse bracket: the lowest collapse and the highest run that stood below it
        hi = fell[0]
        lo = max([s for s in stood if s < hi], default=0.0)
        if hi - lo > plan.capacity_tolerance * hi:
            return 0.5 * (lo + hi)
        stood = [s for s in stood if s < hi]
    grid = [0.0] + stood  # fill the widest gap between the runs that stood (the IDA curve from the origin)
    gaps = np.round(np.diff(grid), 9)  # equal gaps equal (round-off would pick among them at random): the lowest
    if len(gaps) == 0 or gaps.max() <= 1e-3:
        return None
    i = int(np.argmax(gaps))
    return 0.5 * (grid[i] + grid[i + 1])


# --- one run's outcome ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Point:
    """One IDA run: Sa(T1) (g), peak drift ratio, residual drift ratio (max over the stories), collapsed; the
    device's state (guard acted, force saturated, end stops hit)."""
    record: str
    controller: str
    sa_g: float
    scale: float
    peak_drift_ratio: float
    residual_drift_ratio: float
    collapsed: bool
    guard: bool = False
    saturated: bool = False
    end_stops: bool = False


def point_of(summary: RunSummary, record: str, controller: str, sa_g: float, scale: float, spec,
             limit: float) -> Point:
    peak = float(max(summary.response.peak_drift_ratio))
    h = np.asarray(spec.story_height_m, dtype=float)
    residual = float(np.max(np.abs(np.asarray(summary.damage.residual_drift_m if summary.damage else
                                              [0.0] * len(h)) / h)))
    collapsed = summary.partial_reason is not None or peak >= limit
    force = summary.response.peak_control_force_N or 0.0
    return Point(record, controller, sa_g, scale, peak, residual, bool(collapsed),
                 (summary.stroke_guard_active_s or 0.0) > 0,
                 controller != "uncontrolled" and force >= 0.999 * summary.force_limit_N,
                 (summary.end_stops.stroke_impacts if summary.end_stops else 0) > 0)


def capacity(points: list[Point], kind: str, limit: float | None, collapse_limit: float) -> tuple[float, bool]:
    """(Sa, reached): the Sa (g) at which the record's IDA curve first reaches the state, linear between its runs
    (from the origin); for collapse the middle of the bracket (the highest run that stood below the first
    collapse, and that collapse). Not reached: (highest Sa run, False), a right-censored capacity."""
    pts = sorted(points, key=lambda p: p.sa_g)
    first_fall = next((i for i, p in enumerate(pts) if p.collapsed), None)
    c_cap = None
    if first_fall is not None:
        below = max([p.sa_g for p in pts[:first_fall]], default=0.0)
        c_cap = 0.5 * (below + pts[first_fall].sa_g)
    if kind == "collapse":
        return (c_cap, True) if c_cap is not None else (pts[-1].sa_g, False)
    sa0, v0 = 0.0, 0.0
    for p in pts:
        v = (collapse_limit if kind == "peak" else limit) if p.collapsed else \
            (p.peak_drift_ratio if kind == "peak" else p.residual_drift_ratio)
        if v >= limit:
            sa = sa0 + (limit - v0) / (v - v0) * (p.sa_g - sa0) if v > v0 else p.sa_g
            return (min(sa, c_cap) if c_cap is not None else sa), True
        sa0, v0 = p.sa_g, v
    return pts[-1].sa_g, False


def fractile_curves(points: list[Point], grid: np.ndarray, collapse_limit: float) -> dict[float, np.ndarray]:
    """16/50/84 % of the peak drift ratio given Sa over the records: each record's IDA curve interpolated on the
    grid (a collapse and everything above it: infinite drift), then the fractiles record by record."""
    by_record: dict[str, list[Point]] = {}
    for p in points:
        by_record.setdefault(p.record, []).append(p)
    curves = []
    for pts in by_record.values():
        pts = sorted(pts, key=lambda p: p.sa_g)
        first_fall = next((p.sa_g for p in pts if p.collapsed), math.inf)
        ok = [p for p in pts if p.sa_g < first_fall]
        sa = np.array([0.0] + [p.sa_g for p in ok])
        d = np.array([0.0] + [p.peak_drift_ratio for p in ok])
        y = np.interp(grid, sa, d, right=np.nan)
        y[grid >= first_fall] = np.inf
        curves.append(y)
    c = np.array(curves)
    return {q: np.array([fractile(col[~np.isnan(col)], q) if np.any(~np.isnan(col)) else np.nan
                         for col in c.T]) for q in FRACTILES}


def fractile(x: np.ndarray, q: float) -> float:
    """The q fractile of x by np.quantile's linear rule, x[lo] + (h - lo) (x[hi] - x[lo]) with h = (n - 1) q, where
    x may hold +inf (a collapse): inf when h lies past the last finite value, x[lo] when h falls on it (numpy's own
    arithmetic would give inf - inf or inf x 0 there: nan, and a warning)."""
    x = np.sort(x)
    h = (len(x) - 1) * q
    lo = math.floor(h)
    if h == lo:  # on a value (numpy: x[lo] + 0 (x[lo + 1] - x[lo]), that value when both are finite)
        return float(x[lo])
    return math.inf if math.isinf(x[lo + 1]) else float(np.quantile(x, q))


# --- the study -------------------------------------------------------------------------------------------------------

def load_ida(name_or_path: str):
    """(the study, its IdaPlan): studies.load_study's keys and an `ida` block."""
    from .studies import load_study, study_path
    path = study_path(name_or_path)
    raw = read_yaml(path, "study")
    if not isinstance(raw, dict) or "ida" not in raw:
        raise UserError(f"study {path}: an IDA study needs an `ida` block (method, stripes_g or first_g, budget, ...)")
    plan = parse_plan(raw["ida"], f"study {path}")
    study = load_study(str(path), extra_keys=("ida",))
    if len(study.plants) != 1 or study.mc_plants or study.scenarios or study.ideal_device != "none" \
            or study.event is not None:
        raise UserError(f"study {path}: an IDA runs the nominal plant only (plants: [nominal], no monte_carlo, "
                        f"imperfections, ideal_device or event)")
    return study, plan


@dataclass
class IdaResult:
    points: list[Point]
    fragility: dict = field(default_factory=dict)
    usage: dict = field(default_factory=dict)
    computed: int = 0
    reused: int = 0
    wall_s: float = 0.0


def _tasks(study, plan: IdaPlan, wanted: list[tuple[str, str, float]], records_dir, sa_rec: dict):
    """Study tasks of (record, controller, Sa) runs: the record scaled by Sa / its own Sa(T1)."""
    import hashlib
    from .studies import Task, run_key, study_record, study_spec
    spec = study_spec(study.building)
    spec_dict, plant = spec.to_dict(), study.plants[0]
    out = []
    for rname, c, sa in wanted:
        factor = sa / sa_rec[rname]
        rec = study_record(rname, records_dir, study.building).scaled(factor)
        fp = hashlib.sha256(rec.accel.tobytes()).hexdigest() + f"{rec.dt}"
        scaling = RecordScaling(set=study.record_sets.get(rname), record=rname, rule=f"ida sa_t1:{sa:.6g}",
                                scale_factor=factor, t1_s=first_period(spec), sa_t1_before_g=sa_rec[rname],
                                sa_t1_after_g=sa)
        out.append(Task(rname, c, plant, False, run_key(spec_dict, fp, c, plant, study.settings, device=study.device),
                        device=study.device, scale=factor, scaling=json.dumps(scaling.to_dict())))
    return out


def run_ida(study, plan: IdaPlan, out: Path, records_dir: str | None, workers: int, scheduler: str | None,
            log=None) -> IdaResult:
    """Every (record, controller) trace to its end: stripes in one round, hunt-and-fill trace by trace (each
    trace's next run submitted when its last one is done)."""
    from .cluster import Runner
    from .faults import stored_run_damage
    from .studies import execute, load_run, study_record, study_spec
    t0 = time.perf_counter()
    spec = study_spec(study.building)
    t1 = first_period(spec)
    sa_rec = {r: record_sa_g(study_record(r, records_dir, study.building), t1) for r in study.records}
    for r, sa in sa_rec.items():
        if not sa > 0:
            raise UserError(f"record {r}: Sa(T1) is 0, it cannot be scaled to an intensity")
    traces = {(r, c): [] for r in study.records for c in study.controllers}
    counts = {"computed": 0, "reused": 0}
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    pending: dict[str, tuple] = {}

    def record(trace, sa, task) -> None:
        s = load_run(runs / f"{task.key}.json")
        traces[trace].append(point_of(s, trace[0], trace[1], sa, task.scale, spec, plan.collapse_drift_ratio))

    def advance(trace) -> list:
        """The trace's next run to compute (stored ones are read on the way), or none: the trace is done."""
        while (sa := next_intensity([(p.sa_g, p.collapsed) for p in traces[trace]], plan)) is not None:
            task = _tasks(study, plan, [(*trace, sa)], records_dir, sa_rec)[0]
            if not (runs / f"{task.key}.json").is_file() or stored_run_damage(runs, task.key, False) is not None:
                pending[task.key] = (trace, sa)
                return [task]
            record(trace, sa, task)
            counts["reused"] += 1
        if log:
            log(f"{trace[1]} on {trace[0]}: {len(traces[trace])} runs")
        return []

    def done(task) -> list:
        trace, sa = pending.pop(task.key)
        record(trace, sa, task)
        counts["computed"] += 1
        return advance(trace)

    from .studies import run_task
    with Runner(workers, scheduler) as runner:
        if plan.method == "stripes":  # every run known in advance: one round, in batches
            wanted = [(r, c, s) for (r, c) in traces for s in plan.stripes_g]
            tasks = _tasks(study, plan, wanted, records_dir, sa_rec)
            counts["computed"], counts["reused"] = execute(tasks, out, study, records_dir, workers, scheduler, runner)
            for (r, c, sa), t in zip(wanted, tasks):
                record((r, c), sa, t)
        else:  # each trace's next run as soon as its last one is done (cluster.Runner.run_traces)
            first = [t for trace in traces for t in advance(trace)]
            runner.run_traces(run_task, first, (str(out), study.building, records_dir, study.settings), done)
    points = [p for pts in traces.values() for p in pts]  # trace by trace, each in its run order
    computed, reused = counts["computed"], counts["reused"]
    res = IdaResult(points, usage=runner.usage.to_dict(), computed=computed, reused=reused)
    res.fragility = fragilities(points, study.controllers, plan, t1)
    res.wall_s = time.perf_counter() - t0
    return res


def fragilities(points: list[Point], controllers: list[str], plan: IdaPlan, t1_s: float) -> dict:
    """Per damage state and controller: the fit (capacities, or the stripes' binomial likelihood), theta over the
    passive TMD's (capacity fits, paired over records) and, for collapse, the collapse margin ratio."""
    from .fragility import fit_capacities, fit_stripes, mce_sa_g, theta_ratio
    ref = mce_sa_g(t1_s) if plan.reference_sa_g == "mce" else float(plan.reference_sa_g)
    records = sorted({p.record for p in points})
    out = {"reference_sa_g": ref, "reference": "FEMA P695 SDC Dmax MCE Sa(T1)" if plan.reference_sa_g == "mce"
           else "given", "t1_s": t1_s, "states": {}}
    for key, label, kind, limit in DAMAGE_STATES:
        caps = {}
        for c in controllers:
            pc = [[p for p in points if p.controller == c and p.record == r] for r in records]
            caps[c] = [capacity(pts, kind, limit, plan.collapse_drift_ratio) for pts in pc]
        rows = {}
        for c in controllers:
            cap = np.array([v for v, _ in caps[c]])
            reached = np.array([ok for _, ok in caps[c]])
            if plan.method == "stripes":
                grid = np.array(plan.stripes_g)
                hit = np.array([[_reaches(p, kind, limit) for p in sorted(
                    (p for p in points if p.controller == c and p.record == r), key=lambda p: p.sa_g)]
                    for r in records])
                f = fit_stripes(grid, hit)
            else:
                f = fit_capacities(cap, reached)
            row = {"label": label, **f.to_dict()}
            if "passive" in caps and c != "passive":
                pas = caps["passive"]
                row["theta_over_passive"] = theta_ratio(cap, [v for v, _ in pas], reached,
                                                        [ok for _, ok in pas]).to_dict()
            if kind == "collapse":
                row["collapse_margin_ratio"] = f.theta / ref
            rows[c] = row
        out["states"][key] = rows
    return out


def _reaches(p: Point, kind: str, limit) -> bool:
    if p.collapsed or kind == "collapse":
        return p.collapsed
    return (p.peak_drift_ratio if kind == "peak" else p.residual_drift_ratio) >= limit


# --- outputs ---------------------------------------------------------------------------------------------------------

def _csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return buf.getvalue()


def _fmt(v, digits=3) -> str:
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}g}"


def fragility_table(frag: dict) -> str:
    """fragility.md: theta, beta, intervals, ratio to passive, collapse margin ratio."""
    lines = [f"Fragility (lognormal MLE; intervals 95 % bootstrap over records). Reference Sa(T1) for the collapse "
             f"margin ratio: {frag['reference_sa_g']:.3f} g ({frag['reference']}, T1 = {frag['t1_s']:.3f} s).", ""]
    for key, rows in frag["states"].items():
        label = next(iter(rows.values()))["label"]
        lines += [f"### {label}", "", "| controller | theta (g) | 95 % | beta | 95 % | theta / passive | 95 % | CMR |",
                  "|---|---|---|---|---|---|---|---|"]
        for c, r in rows.items():
            t = r.get("theta_over_passive") or {}
            cens = f" ({r['censored']} censored)" if r.get("censored") else ""
            lines.append(f"| {c}{cens} | {_fmt(r['theta'])} | {_fmt(r['theta_ci'][0])}-{_fmt(r['theta_ci'][1])} | "
                         f"{_fmt(r['beta'])} | {_fmt(r['beta_ci'][0])}-{_fmt(r['beta_ci'][1])} | "
                         f"{_fmt(t.get('ratio'))} | {_fmt(t.get('ci_low'))}-{_fmt(t.get('ci_high'))} | "
                         f"{_fmt(r.get('collapse_margin_ratio'))} |")
        lines.append("")
    return "\n".join(lines)


def device_bins(points: list[Point], n_bins: int = 8) -> list[dict]:
    """Per controller and Sa bin (equal in ln Sa over the runs): the share of runs where the stroke guard acted,
    the force saturated, the end stops were hit, and the share collapsed."""
    sa = np.array([p.sa_g for p in points])
    edges = np.geomspace(sa.min(), sa.max() * (1 + 1e-9), n_bins + 1) if sa.min() < sa.max() else \
        np.array([sa.min(), sa.min() * (1 + 1e-9)])
    rows = []
    for c in dict.fromkeys(p.controller for p in points):
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = [p for p in points if p.controller == c and lo <= p.sa_g < hi]
            if sel:
                rows.append({"controller": c, "sa_low_g": lo, "sa_high_g": hi, "runs": len(sel),
                             "guard_share": np.mean([p.guard for p in sel]),
                             "saturated_share": np.mean([p.saturated for p in sel]),
                             "end_stops_share": np.mean([p.end_stops for p in sel]),
                             "collapsed_share": np.mean([p.collapsed for p in sel])})
    return rows


def stored_result(study, plan: IdaPlan, out: Path) -> IdaResult:
    """The finished IDA in `out` as its ida.json keeps it (its points, fits and costs), for writing its report
    again without a run (`ida --report-only`); refused unless it is this study's, with this plan."""
    try:
        d = json.loads((out / "ida.json").read_text(encoding="utf-8"))
        stored = IdaPlan(**d["plan"] | {"stripes_g": tuple(d["plan"]["stripes_g"])})
        res = IdaResult([Point(**p) for p in d["points"]], fragility=d["fragility"], usage=d["execution"],
                        computed=d["computed"], reused=d["reused"], wall_s=d["wall_s"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise UserError(f"{out}: no finished IDA's ida.json ({exc}); run the IDA into it first") from None
    if d["study"] != study.name or stored != plan:
        raise UserError(f"{out}: its ida.json is study {d['study']}'s with another plan than {study.name}'s; give "
                        f"the folder this study's IDA wrote")
    return res


def write_outputs(res: IdaResult, study, plan: IdaPlan, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy import stats
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / "ida_runs.csv", _csv([asdict(p) for p in res.points]))
    top = max(p.sa_g for p in res.points)
    grid = np.linspace(0.0, top, 60)[1:]
    rows = []
    for c in study.controllers:
        pts = [p for p in res.points if p.controller == c]
        fr = fractile_curves(pts, grid, plan.collapse_drift_ratio)
        rows += [{"controller": c, "sa_g": g, **{f"drift_ratio_p{int(100 * q)}": fr[q][i] for q in FRACTILES}}
                 for i, g in enumerate(grid)]
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for r in dict.fromkeys(p.record for p in pts):
            rp = sorted((p for p in pts if p.record == r), key=lambda p: p.sa_g)
            ok = [p for p in rp if not p.collapsed]
            ax.plot([0] + [100 * p.peak_drift_ratio for p in ok], [0] + [p.sa_g for p in ok], color="0.75", lw=0.8)
            fell = [p for p in rp if p.collapsed]
            if fell:
                ax.plot(100 * plan.collapse_drift_ratio, fell[0].sa_g, "x", color="0.5", ms=4)
        for q, style in zip(FRACTILES, ("--", "-", "--")):
            ax.plot(100 * np.where(np.isfinite(fr[q]), fr[q], np.nan), grid, style, color="C3", lw=2,
                    label=f"{int(100 * q)} %")
        ax.set(xlabel="peak inter-story drift ratio (%)", ylabel="Sa(T1, 5 %) (g)", title=f"IDA: {c}",
               xlim=(0, 100 * plan.collapse_drift_ratio * 1.05))
        ax.legend(loc="lower right")
        fig.tight_layout()
        fig.savefig(figs / f"ida_{c}.png", dpi=110)
        plt.close(fig)
    atomic_write_text(out / "ida_fractiles.csv", _csv(rows))
    frag_rows = []
    for key, by_c in res.fragility["states"].items():
        # each state on its own axis: up to where the widest fitted curve reaches 99.5 % (within the runs' range)
        fitted = [r for r in by_c.values() if math.isfinite(r["theta"]) and r["beta"] > 0]
        x_top = min(top * 1.2, max((r["theta"] * math.exp(FRAGILITY_AXIS_Z * r["beta"]) for r in fitted),
                                   default=top * 1.2))
        x = np.linspace(0.0, x_top, 200)[1:]
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for i, (c, r) in enumerate(by_c.items()):
            frag_rows.append({"state": key, "controller": c, "theta_g": r["theta"], "theta_low": r["theta_ci"][0],
                              "theta_high": r["theta_ci"][1], "beta": r["beta"], "beta_low": r["beta_ci"][0],
                              "beta_high": r["beta_ci"][1], "censored": r.get("censored", 0),
                              "theta_over_passive": (r.get("theta_over_passive") or {}).get("ratio"),
                              "ratio_low": (r.get("theta_over_passive") or {}).get("ci_low"),
                              "ratio_high": (r.get("theta_over_passive") or {}).get("ci_high"),
                              "collapse_margin_ratio": r.get("collapse_margin_ratio")})
            if math.isfinite(r["theta"]) and r["beta"] > 0:
                ax.plot(x, stats.norm.cdf(np.log(x / r["theta"]) / r["beta"]), color=f"C{i}", label=c)
        ax.set(xlabel="Sa(T1, 5 %) (g)", ylabel="P(reaching the state)", xlim=(0, x_top), ylim=(0, 1),
               title=f"fragility: {next(iter(by_c.values()))['label']}")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="lower right", fontsize=8)
        else:
            ax.text(0.5, 0.5, "no fit: no record reached the state", ha="center", transform=ax.transAxes)
        fig.tight_layout()
        fig.savefig(figs / f"fragility_{key}.png", dpi=110)
        plt.close(fig)
    atomic_write_text(out / "fragility.csv", _csv(frag_rows))
    atomic_write_text(out / "fragility.md", fragility_table(res.fragility))
    atomic_write_text(out / "device_stripes.csv", _csv(device_bins(res.points)))
    atomic_write_text(out / "ida.json", json.dumps({
        "study": study.name, "plan": asdict(plan), "computed": res.computed, "reused": res.reused,
        "wall_s": res.wall_s, "execution": res.usage, "fragility": res.fragility,
        "points": [asdict(p) for p in res.points]}, indent=1, default=float))
