"""Real-time pacing: the physics stepped against the wall clock, one control period per period of the clock.

Period i (i = 0, 1, ...) is released at r_i = t_0 + i T (T the control period, t_0 the wall time at which the
first period began) and must be done by its deadline r_i + T: its control update (a remote controller's round
trip included) and its physics steps. Per period the pacer records

    lateness_i = s_i - r_i        (s_i: the wall time the period actually began; its jitter),
    work_i     = e_i - s_i        (e_i: the wall time its physics was done),
    missed_i   = e_i > r_i + T    (a deadline miss, by e_i - r_i - T),
    overrun_i  = work_i > T       (the period's own work took longer than a period).

The schedule never slips: after a miss the next periods start at once, until the clock is caught up (a
real-time hybrid test keeps the table's clock; it does not stretch time). Pacing only waits: the physics and the
controller see the same numbers as an unpaced run, so with no miss (and the same inputs) a paced run is that run.

Waiting sleeps until SPIN_S before the release and spins the rest (a sleep alone wakes up to ~0.1 ms late on a
loaded Linux machine): a paced run holds one core busy for about SPIN_S / T of its time.
"""
from __future__ import annotations

import time

import numpy as np

from .results import PacingReport

SPIN_S = 2e-4  # the last part of each wait is a spin on the clock: a sleep's wake-up is late by up to ~0.1 ms


class Pacer:
    """Call `tick()` at the start of every control period (it closes the previous one and waits for this one's
    release), `finish()` after the last one; `report()` then summarises and `lateness`, `work`, `missed`,
    `overrun` hold the per-period records."""

    def __init__(self, period_s: float, n_periods: int, clock=time.perf_counter, spin_s: float = SPIN_S):
        self.T, self.clock, self.spin = period_s, clock, spin_s
        self.lateness = np.zeros(n_periods)
        self.work = np.zeros(n_periods)
        self.i = -1          # the period in progress
        self.t0 = 0.0
        self.start = 0.0

    def _close(self, now: float) -> None:
        self.work[self.i] = now - self.start

    def tick(self) -> None:
        clock = self.clock
        now = clock()
        if self.i >= 0:
            self._close(now)
        else:
            self.t0 = now
        self.i += 1
        release = self.t0 + self.i * self.T
        wait = release - now
        if wait > self.spin:
            time.sleep(wait - self.spin)
        while clock() < release:
            pass
        self.start = clock()
        self.lateness[self.i] = self.start - release

    def finish(self) -> None:
        if self.i >= 0:
            self._close(self.clock())
        n = self.i + 1
        self.lateness, self.work = self.lateness[:n], self.work[:n]

    @property
    def overshoot(self) -> np.ndarray:
        """e_i - (r_i + T): how late each period's work was done against its deadline (> 0: a miss)."""
        return self.lateness + self.work - self.T

    @property
    def missed(self) -> np.ndarray:
        return self.overshoot > 0.0

    @property
    def overrun(self) -> np.ndarray:
        return self.work > self.T

    def report(self) -> PacingReport:
        n = len(self.lateness)
        missed = self.missed
        over = self.overshoot
        idx = np.flatnonzero(missed)
        streak = longest_run(missed)
        if n == 0:
            return PacingReport(1.0 / self.T, 0, 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, None, None, 0)
        worst = int(np.argmax(over)) if len(idx) else None
        p50, p99 = np.percentile(self.lateness, [50, 99])
        return PacingReport(
            rate_hz=1.0 / self.T, periods=n, misses=len(idx), overruns=int(np.count_nonzero(self.overrun)),
            jitter_p50_s=float(p50), jitter_p99_s=float(p99), jitter_max_s=float(self.lateness.max()),
            work_p50_s=float(np.median(self.work)), work_max_s=float(self.work.max()),
            longest_miss_s=float(over[worst]) if worst is not None else 0.0,
            longest_miss_at_s=worst * self.T if worst is not None else None,
            first_miss_at_s=float(idx[0]) * self.T if len(idx) else None, longest_miss_streak=streak)

    def arrays(self) -> dict[str, np.ndarray]:
        """The per-period records as stored in histories.npz (float32 would lose microseconds of a long run)."""
        return {"realtime_lateness_s": self.lateness, "realtime_work_s": self.work,
                "realtime_missed": self.missed, "realtime_overrun": self.overrun}


def longest_run(flags: np.ndarray) -> int:
    """The longest run of consecutive True values."""
    best = cur = 0
    for f in np.asarray(flags, dtype=bool).tolist():
        cur = cur + 1 if f else 0
        best = max(best, cur)
    return best


def paced_settings(settings, spec, rate, control_dt: float | None, physics_dt: float | None):
    """The settings of `run --realtime [HZ]`: paced at the control rate (rate True), or at HZ: the control period
    1/HZ (a --control-dt given must agree), the physics step the one given, else the building's when it divides the
    period, else the period itself (1024 Hz: 1/1024 s does not hold a whole number of 1 ms steps)."""
    from dataclasses import replace

    from . import UserError
    if rate is True:
        return replace(settings, realtime=True)
    period = 1.0 / rate
    if control_dt is not None and abs(control_dt - period) > 1e-12 * period:
        raise UserError(f"--realtime {rate:g} paces a control period of {period:.9g} s, but --control-dt is "
                        f"{control_dt:g} s: give one of them")
    if physics_dt is None:
        ratio = period / spec.physics_dt_s
        physics_dt = spec.physics_dt_s if abs(ratio - round(ratio)) <= 1e-9 * ratio and round(ratio) >= 1 \
            else period
    return replace(settings, control_dt=period, physics_dt=physics_dt, realtime=True)
