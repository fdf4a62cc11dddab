"""The bound sweep: no causal controller beats the certified bound of its device, and none shakes the building
after the record, on every record of the sweep.

For each record (its first `seconds`: the strong motion) and each device (as built, and ideal): the device's
certified bound over those seconds (bound.py: no force history on that device does better), and every causal
registered controller on that device. A controller's peak roof displacement u_roof must satisfy

    u_roof >= certified bound of the device        (no tolerance: the certificate covers every force history)

On the device as built a run also goes on for `tail_s` of free vibration after the record (its peak can only be
higher than over the record), and must keep the stroke within s_max with no end-stop impact, agree with the exact
analytic model to 1e-6 relative (crossval.py), and, with a tail: the roof's RMS over the last 10 s at most
max(2 x the passive TMD's, 1 mm), its peak absolute roof acceleration at most 1.1 x the bare building's.

`bound_sweep` runs the cases in worker processes (the longest first) and returns a row per (record, device,
controller) with its numbers and the checks it failed; the benchmark prints them (`bench --sweep`) and CI runs it
on SWEEP (tests/test_bound.py pins the checks on a short record).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .case import run_case
from .device import IDEAL, Device
from .records import Record, load_record
from .sim import SimSettings
from .spec import BuildingSpec, Plant

TAIL_RMS_WINDOW_S = 10.0  # the roof's RMS over the tail's last seconds
TAIL_RMS_FLOOR_M = 1e-3   # ... may be up to 2 x the passive TMD's, or 1 mm
ACC_FACTOR = 1.1          # no controller's peak absolute roof acceleration above 1.1 x the bare building's
CROSSVAL_REL = 1e-6

# the records of the sweep, (name, seconds, tail): the four records' first 20 s (each one's peak ground acceleration,
# 2.0-8.5 s in, and most of its strong motion: Arias intensity 5-95 % El Centro 1.7-25.5 s, Northridge 3.5-8.8, Kobe
# 7.5-15.6, Hachinohe 3.0-30.9) with 30 s of free vibration after them; a far-field and a near-field FEMA P695
# record's first 15 s; and a 2 Hz sine, 0.3 g for 10 s (a controller that is wrong off resonance shows there)
SWEEP = (("elcentro", 20.0, 30.0), ("northridge", 20.0, 30.0), ("kobe", 20.0, 30.0), ("hachinohe", 20.0, 30.0),
         ("fema:farfield:1:a", 15.0, 0.0), ("fema:nearfield:1:a", 15.0, 0.0), ("sine", 10.0, 0.0))


def sine_record(freq: float = 2.0, pga_g: float = 0.3, duration: float = 10.0, dt: float = 0.005) -> Record:
    """A sine ground acceleration: pga_g sin(2 pi freq t), t in [0, duration)."""
    t = np.arange(int(duration / dt)) * dt
    return Record(f"sine{freq:g}hz", pga_g * 9.81 * np.sin(2 * np.pi * freq * t), dt, "test", "sine", "x", "0")


def sweep_record(name: str, seconds: float, records_dir: str | None = None) -> Record:
    """The sweep's record: its first `seconds` (the sine: `seconds` long)."""
    if name == "sine":
        return sine_record(duration=seconds)
    return load_record(name, records_dir).first(seconds)


@dataclass(frozen=True)
class SweepRow:
    """One controller on one record and device: its peak roof against the device's certified bound (`gap`:
    u_roof / bound - 1, never negative; infinite above a zero bound), and, as built, its stroke, end-stop impacts
    and cross-check, and with a tail the roof's RMS over the tail's last seconds and its peak absolute acceleration,
    each beside its limit.
    `failures` names every check it failed (empty: it passed)."""
    record: str
    device: str
    controller: str
    peak_roof_m: float
    bound_m: float
    stroke_m: float | None = None
    impacts: int | None = None
    crossval_rel: float | None = None
    tail_rms_m: float | None = None
    tail_rms_limit_m: float | None = None
    roof_acc_mps2: float | None = None
    roof_acc_limit_mps2: float | None = None
    failures: tuple[str, ...] = ()

    @property
    def gap(self) -> float:
        return self.peak_roof_m / self.bound_m - 1.0 if self.bound_m > 0 else math.inf


def causal_controllers() -> list[str]:
    """The default comparison's controllers, without the references (uncontrolled, passive, the bounds)."""
    from controllers.base import Reference, default_comparison, lookup
    return [c for c in default_comparison() if not isinstance(lookup(c), Reference)]


def _case(spec: BuildingSpec, record: Record, name: str, device: Device, duration_s: float | None) -> dict:
    """A run's numbers the sweep reads (in a worker: the histories stay there); duration None: the record's."""
    res = run_case(spec, record, name, Plant(), SimSettings(duration=duration_s), device=device)
    run, h, n = res.run, res.hist, spec.n_floors
    last = h.disp[h.t > h.t[-1] - TAIL_RMS_WINDOW_S, n - 1]
    return {"roof": run.roof_m, "bound": run.bound.certified_peak_roof_displacement_m if run.bound else None,
            "stroke": run.response.peak_tmd_stroke_m, "impacts": run.end_stops.stroke_impacts if run.end_stops
            else 0, "crossval": run.crosscheck.crossval_max_rel_error, "end_stops": run.device["end_stops"]
            if run.device else None, "tail_rms": float(np.sqrt(np.mean(last**2))),
            "roof_acc": float(np.abs(h.abs_acc[:, n - 1]).max())}


def bound_sweep(spec: BuildingSpec, sweep=SWEEP, *, controllers: list[str] | None = None, workers: int = 1,
                records_dir: str | None = None) -> list[SweepRow]:
    """Every controller (default: the causal ones of the default comparison) on every record of `sweep` ((name,
    seconds, tail_s) triples), on both devices, checked as the module docstring says; the rows in the sweep's
    order, record by record, as built then ideal."""
    from .faults import worker_pool
    names = controllers if controllers is not None else causal_controllers()
    built = Device()
    jobs = {}  # (record, what, device label) -> (record, name, device, duration); each record's bounds first
    for rname, seconds, tail_s in sweep:
        rec = sweep_record(rname, seconds, records_dir)
        longer = rec.npts * rec.dt + tail_s if tail_s else None
        for device, bound in ((built, "bound"), (IDEAL, "bound-ideal")):
            jobs[rname, bound, device.label] = (rec, bound, device, None)
        for name in names:
            jobs[rname, name, built.label] = (rec, name, built, longer)
            jobs[rname, name, IDEAL.label] = (rec, name, IDEAL, None)
        if tail_s:
            for ref in ("passive", "uncontrolled"):
                jobs[rname, ref, built.label] = (rec, ref, built, longer)
    keys = list(jobs)
    if workers <= 1:
        got = dict(zip(keys, (_case(spec, *jobs[k]) for k in keys)))
    else:
        with worker_pool(min(workers, len(keys))) as pool:
            futures = {k: pool.submit(_case, spec, *jobs[k]) for k in keys}
            got = {k: f.result() for k, f in futures.items()}
    rows = []
    for rname, seconds, tail_s in sweep:
        for device, bound in ((built, "bound"), (IDEAL, "bound-ideal")):
            b = got[rname, bound, device.label]["bound"]
            for name in names:
                r = got[rname, name, device.label]
                row = SweepRow(rname, device.label, name, r["roof"], b)
                fails = [f"peak roof {100 * r['roof']:.3f} cm below the certified bound {100 * b:.3f} cm"] \
                    if r["roof"] < b else []
                if device == built:
                    row = replace(row, stroke_m=r["stroke"], impacts=r["impacts"], crossval_rel=r["crossval"])
                    fails += [f"stroke {r['stroke']:.3f} m beyond s_max {spec.stroke_limit_m:g} m"] \
                        if r["stroke"] > spec.stroke_limit_m else []
                    fails += [f"{r['impacts']} end-stop impacts"] if r["impacts"] else []
                    fails += ["the run's device has no end stops"] if not r["end_stops"] else []
                    fails += [f"cross-check {r['crossval']:.1e} relative, above {CROSSVAL_REL:g}"] \
                        if not r["crossval"] <= CROSSVAL_REL else []
                    if tail_s:
                        rms_limit = max(2 * got[rname, "passive", built.label]["tail_rms"], TAIL_RMS_FLOOR_M)
                        acc_limit = ACC_FACTOR * got[rname, "uncontrolled", built.label]["roof_acc"]
                        row = replace(row, tail_rms_m=r["tail_rms"], tail_rms_limit_m=rms_limit,
                                      roof_acc_mps2=r["roof_acc"], roof_acc_limit_mps2=acc_limit)
                        fails += [f"the roof still moves {100 * r['tail_rms']:.2f} cm RMS {tail_s:g} s after the "
                                  f"record (limit {100 * rms_limit:.2f})"] if r["tail_rms"] > rms_limit else []
                        fails += [f"peak roof acceleration {r['roof_acc']:.2f} m/s2 above {acc_limit:.2f}"] \
                            if r["roof_acc"] > acc_limit else []
                rows.append(replace(row, failures=tuple(fails)))
    return rows


def sweep_table(rows: list[SweepRow]) -> str:
    """The sweep as printed by the benchmark: per record and device, each controller's gap to the bound."""
    lines = [f"{'record':<20}{'device':<14}{'controller':<12}{'roof cm':>9}{'bound cm':>10}{'gap %':>8}"
             f"{'tail RMS/limit':>16}{'acc/limit':>11}  checks"]
    for r in rows:
        tail = "" if r.tail_rms_m is None else f"{r.tail_rms_m / r.tail_rms_limit_m:.2f}"
        acc = "" if r.roof_acc_mps2 is None else f"{r.roof_acc_mps2 / r.roof_acc_limit_mps2:.2f}"
        lines.append(f"{r.record:<20}{r.device:<14}{r.controller:<12}{100 * r.peak_roof_m:>9.3f}"
                     f"{100 * r.bound_m:>10.3f}{100 * r.gap:>8.1f}{tail:>16}{acc:>11}  "
                     f"{'; '.join(r.failures) if r.failures else 'ok'}")
    failed = sum(bool(r.failures) for r in rows)
    lines.append(f"bound sweep: {len(rows)} runs on {len({r.record for r in rows})} records, "
                 + (f"{failed} FAILED" if failed else "every check passed")
                 + (f"; the smallest gap {100 * min(r.gap for r in rows):.2f} %" if rows else ""))
    return "\n".join(lines)
