"""The clairvoyant bounds: the smallest peak roof displacement that any force history the device can apply could
reach if the whole earthquake were known in advance, as a certified number.

- `bound`, the device as built: the applied force is held over each control period, within +-u_max, within the
  actuator's rate limit and first-order lag (the force sequences a_k the actuator can produce from any command
  within +-u_max are exactly  |a_k - a_{k-1}| <= r dt,  a_k <= (1 - alpha) a_{k-1} + alpha u_max,
  a_k >= (1 - alpha) a_{k-1} - alpha u_max,  a_{-1} = 0), and the stroke within +-s_max;
- `bound-ideal`: the force limit only.

Step 1, the LP (an achievable design; atmd_mujoco/lp.py, peak_lp, whose docstring writes it out): from rest,
the whole record, on a grid of GRID_S (20 ms), minimise the peak roof displacement at the grid points over, for
`bound-ideal`, a force held over each grid interval, |f_j| <= u_max; for `bound`, a force linear between grid
nodes (f_0 = 0) and held over each control period inside, within the rate and lag constraints above, and
|stroke(t_j)| <= s_max. Its optimum is the peak *on the grid* of a force the device can really apply: the MuJoCo
replay of that force (atmd_mujoco/replay.py; not passed through the guard or the actuator: it already is a device
force) peaks a little above it between grid points.

Step 2, the certificate (weak duality). Let lambda_j^+-, mu_j^+- >= 0 be the LP's multipliers of the roof and
stroke constraints (sum lambda = 1). For any force sequence a over *control periods* (free at every period, far
finer than the LP's grid) that keeps |stroke(t_j)| <= s_max, and whose peak |roof| over the run is p:

    p >= sum_j (lambda_j^+ - lambda_j^-) roof_j(a) + sum_j (mu_j^+ - mu_j^-) stroke_j(a) - s_max sum_j (mu_j^+ + mu_j^-)
      =  c0 + sum_k g_k a_k  >=  c0 - u_max sum_k |g_k|          (|a_k| <= u_max)

roof_j and stroke_j are affine in a; g_k = d(...)/d a_k comes from one backward (adjoint) pass at the control
period. The last number, `certified_peak_roof_displacement_m`, is below the peak of every force history within the
force limit (and, for `bound`, the stroke limit) at the control period, so no controller on that device can beat
it; it is the number every table shows. The box |a_k| <= u_max relaxes the actuator's rate limit and lag (a valid
lower bound, only looser); the gap to the LP optimum is reported. A controller whose damper hits the end stops
gets the bumper's force on top of the actuator's and is outside the certificate (the acceptance asks for none).
Results are cached per record, plant, building, device, stepping and grid (atmd_mujoco/bound_cache.py).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog

from . import UserError
from .bound_cache import CachedBound, bound_cache
from .device import IDEAL, Device, actuator_alpha
from .lp import peak_lp
from .records import Record
from .results import BoundNumbers
from .spec import BuildingSpec, Plant
from .statespace import discretise, simulate, state_space
from .structure import structural_matrices

GRID_S = 0.02


@dataclass
class BoundResult:
    force: np.ndarray        # (K,) the LP's force per control period (held over each)
    grid_s: float
    peak_roof_m: float       # the LP optimum: peak roof displacement on the grid
    certified_m: float       # the weak-duality lower bound: no force history on the device does better
    solve_s: float
    cached: bool
    device: str = "ideal device"
    stroke_limited: bool = False  # the LP held |stroke| <= s_max at its grid points

    def summary(self) -> BoundNumbers:
        return BoundNumbers(self.grid_s, self.device, self.stroke_limited, self.peak_roof_m, self.certified_m,
                            (self.peak_roof_m - self.certified_m) / self.peak_roof_m if self.peak_roof_m > 0 else 0.0,
                            self.solve_s, self.cached)


def clairvoyant_bound(spec: BuildingSpec, plant: Plant, record: Record, h: float, n_steps: int,
                      grid_s: float = GRID_S, device: Device = IDEAL, control_dt: float | None = None,
                      cache_dir: Path | None = None) -> BoundResult:
    """The LP and its certificate (module docstring) for this device: stroke limit when the device has end stops or
    a guard, the actuator's rate limit and lag when it has them."""
    dt = h if control_dt is None else control_dt
    n_c, m_c = int(round(dt / h)), int(round(grid_s / dt))
    if n_c < 1 or abs(n_c * h - dt) > 1e-9 or m_c < 1 or abs(m_c * dt - grid_s) > 1e-9:
        raise UserError(f"the bound's grid {grid_s} s must be a whole number of control periods ({dt} s), and the "
                        f"control period a whole number of physics steps ({h} s)")
    stroke_limit = device.end_stops or device.stroke_guard
    lag, rate = device.lag(spec), device.rate_limit(spec)
    shaped = lag > 0 or np.isfinite(rate)
    u_max = spec.force_limit_N
    r_step = rate * dt / u_max if np.isfinite(rate) else np.inf  # the actuator per control period, in u_max
    alpha = actuator_alpha(dt, lag)
    cache = bound_cache(spec, plant, record, h, n_steps, grid_s, dt, stroke_limit, lag, rate, cache_dir)
    hit = cache.load()
    if hit is not None:
        return BoundResult(hit.force, grid_s, hit.peak_m, hit.certified_m, hit.solve_s, True, device.label,
                           stroke_limit)
    t0 = time.perf_counter()
    sol = solve_bound(spec, plant, record, h, n_steps, dt, m_c, stroke_limit, r_step, alpha, shaped)
    solve_s = time.perf_counter() - t0
    cache.save(CachedBound(sol.force, sol.peak_m, sol.certified_m, solve_s))
    return BoundResult(sol.force, grid_s, sol.peak_m, sol.certified_m, solve_s, False, device.label, stroke_limit)


class Certificate(NamedTuple):
    """Step 2's pieces: for any force sequence a (N per control period, K of them) the multipliers' combination
    of the grid rows, sum_j w_roof_j roof_j(a) + w_stroke_j stroke_j(a) - s_max sum_j mu_j, is affine in a,
    `const + g @ a`, and at most the peak |roof| on the grid of every a that keeps |stroke(t_j)| <= s_max."""
    const: float
    g: np.ndarray
    w_roof: np.ndarray
    w_stroke: np.ndarray

    def lagrangian(self, a: np.ndarray) -> float:
        return self.const + float(self.g @ a)


class BoundSolution(NamedTuple):
    force: np.ndarray        # the LP's force per control period
    peak_m: float            # the LP optimum
    certified_m: float       # const + the least g @ a over the forces the actuator can produce
    certificate: Certificate
    roof_free: np.ndarray    # the free response at the grid points t_j = j m_c control periods
    stroke_free: np.ndarray


def solve_bound(spec: BuildingSpec, plant: Plant, record: Record, h: float, n_steps: int, dt: float, m_c: int,
                stroke_limit: bool, r_step: float, alpha: float, shaped: bool) -> BoundSolution:
    """The LP (step 1) and its certificate (step 2), uncached: clairvoyant_bound's work."""
    mats = structural_matrices(spec, plant, with_tmd=True)
    ss = state_space(mats)
    out = spec.outputs()
    c_roof, c_stroke = out.row("roof_displacement"), out.row("stroke")
    u_max = spec.force_limit_N
    ag = record.ground_acceleration(h, n_steps)
    free = simulate(ss, h, ag)
    m = int(round(dt / h)) * m_c  # physics steps per grid interval
    J = n_steps // m  # grid intervals; the grid points are t_j = j m h, j = 1..J
    z_free = np.hstack([free.x[m::m], free.v[m::m]])[:J]  # the grid points' states only
    roof_free, stroke_free = z_free @ c_roof, z_free @ c_stroke
    s_max = spec.stroke_limit_m
    try:
        lp = peak_lp(ss, dt, m_c, roof_free, stroke_free, u_max, s_max if stroke_limit else None, r_step, alpha,
                     shaped, c_roof=c_roof, c_stroke=c_stroke)
    except ArithmeticError as exc:
        raise UserError(f"the bound's linear program failed on {record.name} ({exc})"
                        + ("; the stroke limit may be infeasible" if stroke_limit else "")) from None
    res, K = lp.res, J * m_c  # K: control periods covered by the grid
    ctl = discretise(ss, dt)  # one control period, force held
    n_roof = 2 * J
    # the certificate: multipliers of the <= rows (HiGHS reports d objective / d b <= 0)
    lam = np.maximum(-res.ineqlin.marginals, 0.0)
    weights_roof = lam[:J] - lam[J:n_roof]
    total = lam[:n_roof].sum()
    if total > 1.0:  # sum lambda <= 1 keeps the bound valid (the LP's dual has it = 1 up to round-off)
        weights_roof /= total
    const = float(weights_roof @ roof_free)
    weights_stroke = np.zeros(J)
    if stroke_limit:
        mu = lam[n_roof:n_roof + 2 * J]
        weights_stroke = mu[:J] - mu[J:]
        const += float(weights_stroke @ stroke_free) - s_max * float(mu.sum())
    g = _adjoint(ctl.Phi, ctl.Gu, c_roof, c_stroke, weights_roof, weights_stroke, m_c, K)
    certified = const + u_max * _least_force_term(g, r_step, alpha)
    return BoundSolution(lp.force, float(res.x[-1]), certified, Certificate(const, g, weights_roof, weights_stroke),
                         roof_free, stroke_free)




def _adjoint(Phi, Gam, c_roof, c_stroke, w_roof, w_stroke, m_c, K) -> np.ndarray:
    """g_k = d/d a_k of sum_j w_roof_j roof(t_j) + w_stroke_j stroke(t_j), for a force a_k held over control
    period k, t_j = j m_c periods: psi_K = 0; psi_k = Phi' psi_{k+1} (+ the weights at a grid point);
    g_k = Gam' psi_{k+1}."""
    g = np.zeros(K)
    psi = np.zeros(len(Gam))
    PhiT = Phi.T.copy()
    for k in range(K - 1, -1, -1):
        if (k + 1) % m_c == 0:
            j = (k + 1) // m_c - 1
            psi = psi + w_roof[j] * c_roof + w_stroke[j] * c_stroke
        g[k] = Gam @ psi
        psi = PhiT @ psi
    return g


LP_MARGIN = 1e-6  # of sum |g|: covers HiGHS's feasibility tolerance (1e-7) in the inner minimum


def _least_force_term(g: np.ndarray, r_step: float, alpha: float) -> float:
    """min sum_k g_k a_k over the force sequences the actuator can produce (units of u_max): |a_k| <= 1 and, when
    shaped, |a_k - a_{k-1}| <= r_step, a_k <= (1 - alpha) a_{k-1} + alpha, a_k >= (1 - alpha) a_{k-1} - alpha,
    a_{-1} = 0. Without shaping it is -sum |g_k| exactly; with it an LP (HiGHS), less LP_MARGIN sum |g| so that
    the solver's tolerance cannot lift the certificate."""
    total = float(np.abs(g).sum())
    if not np.isfinite(r_step) and alpha >= 1.0:
        return -total
    K = len(g)
    scale = total / K if total > 0 else 1.0
    Dm = sp.identity(K, format="csr") - sp.eye(K, k=-1, format="csr")   # a_k - a_{k-1}
    Lm = sp.identity(K, format="csr") - (1 - alpha) * sp.eye(K, k=-1, format="csr")
    blocks, rhs = [], []
    if np.isfinite(r_step):
        blocks += [Dm, -Dm]
        rhs += [np.full(K, r_step)] * 2
    if alpha < 1.0:
        blocks += [Lm, -Lm]
        rhs += [np.full(K, alpha)] * 2
    res = linprog(g / scale, A_ub=sp.vstack(blocks, format="csr"), b_ub=np.concatenate(rhs),
                  bounds=[(-1.0, 1.0)] * K, method="highs-ds")
    if res.status != 0:
        return -total  # the box alone: valid, only looser
    return max(-total, float(res.fun) * scale - LP_MARGIN * total)
