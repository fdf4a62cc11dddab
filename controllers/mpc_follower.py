"""`mpc-preview:whole`'s plan and its follower: with the whole record known, the bound's own LP (atmd_mujoco/lp.py,
peak_lp: the least peak roof displacement over the rest of the record) solved from the estimated state and the
actuator's force every replan_s, and its force followed through the actuator (the command that makes the lagged
actuator produce it: u = f + (target - f) / alpha, from f_k = f_(k-1) + alpha (u - f_(k-1))).

On a device with a stroke guard the plan is one the guard passes (GuardCuts: the guard's cap as cutting planes,
kept over the re-solves), so the guard does not cut it and throw the plan off; when the applied force (the load
cell) still leaves the plan by more than replan_off_plan_N, the LP is solved again at once, but not again within
replan_min_s. The run's peak is max(peak so far, peak ahead), least when the peak ahead is least: the LP needs no
floor at the peak so far, and with one it would be degenerate (any plan below the floor is optimal) and let the
peak creep up by a grid's worth at every re-solve (El Centro measured 1.57 cm with the floor, against the bound's
1.47).
"""
from __future__ import annotations

import math
import time

import numpy as np

from atmd_mujoco.device import StrokeGuard
from atmd_mujoco.lp import GuardCuts, GuardPoints, LPIterations, peak_lp
from atmd_mujoco.statespace import simulate

from .mpc_qp import stroke_scale


class WholeRecordFollower:
    """`command(k, z_hat, f)` every control period k: the command to the actuator, from the estimated state z_hat
    and the actuator's measured force f (N), re-solving the plan when due (`replan`). `plan` is the force planned
    per control period from `plan_start` on. `redesign(ss, spec)` puts a new model under the plan (mpc-id's
    updates); the plan, the guard's cuts and the counters carry on."""

    def __init__(self, ss, spec, p: dict, accel: np.ndarray, *, dt: float, u_max: float, alpha: float, step: float,
                 stroke_guard: StrokeGuard | None = None):
        self.p, self.accel, self.dt, self.u_max, self.alpha, self.step = p, accel, dt, u_max, alpha, step
        self.redesign(ss, spec)
        # the plan keeps the device's stroke guard from acting (it knows the guard it commands through)
        self.guard_cuts = None if stroke_guard is None else GuardCuts(stroke_guard, self.c_stroke, self.c_rate)
        self.plan = np.zeros(0)
        self.plan_start = 0
        self.first_plan_peak = None  # from rest, the whole record ahead: the least grid peak of a plan it passes
        self.last_forced = -10**9
        self.solves = self.solve_failures = 0
        self.solve_s = self.max_solve_s = 0.0

    def redesign(self, ss, spec) -> None:
        out = spec.outputs()
        self.ss = ss
        self.c_roof, self.c_stroke, self.c_rate = (out.row(n) for n in ("roof_displacement", "stroke",
                                                                         "stroke_rate"))
        self.s_lim = self.p["lp_stroke_limit_m"] * stroke_scale(spec)

    def command(self, k: int, z_hat: np.ndarray, f: float) -> float:
        """The LP re-solved every replan_s, at the end of its plan, or when the force left it; the command whose
        lagged response is the plan's force."""
        p = self.p
        i = k - self.plan_start
        off_plan = 0 < i <= len(self.plan) and abs(f - self.plan[i - 1]) > p["replan_off_plan_N"] \
            and k - self.last_forced >= round(p["replan_min_s"] / self.dt)
        if k == 0 or i >= round(p["replan_s"] / self.dt) or i >= len(self.plan) or off_plan:
            if off_plan:  # the guard changed the force: the plan's state is not the building's any more
                self.last_forced = k
            self.replan(k, z_hat, f)
            i = 0
        target = self.plan[i] if i < len(self.plan) else 0.0
        # the command whose lagged response is the target force: f_k = f_(k-1) + alpha (u - f_(k-1))
        u = f + (target - f) / self.alpha
        return min(max(u, -self.u_max), self.u_max)

    def replan(self, k: int, z_hat: np.ndarray, f: float) -> None:
        """The LP over the rest of the record from period k, the state z_hat and the actuator's force f; when HiGHS
        fails (or runs out of iterations) the last plan is kept (else the force held), and counted."""
        t0 = time.perf_counter()
        p, dt = self.p, self.dt
        m_c = max(1, int(round(p["lp_grid_s"] / dt)))
        ag = self.accel[k:]
        J = (len(ag) - 1) // m_c
        rest = self.plan[k - self.plan_start:]  # what the last plan still has ahead
        self.plan_start = k
        if J < 1:
            self.plan = np.zeros(0)
            return
        free = simulate(self.ss, dt, ag[:J * m_c + 1], z0=z_hat)
        z_free = np.hstack([free.x[m_c::m_c], free.v[m_c::m_c]])[:J]  # the grid points' states only
        roof_free, stroke_free = z_free @ self.c_roof, z_free @ self.c_stroke
        r_step = self.step / self.u_max
        try:
            lp = peak_lp(self.ss, dt, m_c, roof_free, stroke_free, self.u_max, self.s_lim, r_step, self.alpha,
                         self.alpha < 1.0 or math.isfinite(r_step), a0=f, c_roof=self.c_roof,
                         c_stroke=self.c_stroke, guard=self.guard_cuts,
                         guard_at=GuardPoints(z_free, ag[m_c::m_c][:J], k),
                         presolve=False, iterations=LPIterations(*p["lp_iterations"]))
            self.plan = lp.force
            if k == 0:
                self.first_plan_peak = lp.peak_m
        except ArithmeticError:
            self.solve_failures += 1
            self.plan = rest if len(rest) else np.full(J * m_c, f)
        self.solves += 1
        took = time.perf_counter() - t0
        self.solve_s += took
        self.max_solve_s = max(self.max_solve_s, took)

    def stats(self) -> dict:
        return {"solves": self.solves, "solve_failures": self.solve_failures, "solve_s": self.solve_s,
                "max_solve_s": self.max_solve_s, "mean_iterations": 0.0, "first_plan_peak_m": self.first_plan_peak,
                **({"guard_lp_rounds": self.guard_cuts.rounds, "guard_cuts": self.guard_cuts.cuts}
                   if self.guard_cuts is not None else {})}
