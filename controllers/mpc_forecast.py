"""mpc's causal forecast of the ground acceleration over its plan, H blocks of N control periods dt, from the
table's accelerometer alone (`disturbance` in controllers/params/mpc.yaml):

- `zero`: none;
- `kanai-tajimi`: the Kanai-Tajimi filter (omega_g, zeta_g) whose two states a second Kalman filter estimates from
  the accelerometer, predicted by the filter's free response;
- `persistent`: a first-order (Ornstein-Uhlenbeck) noise model: the present ground acceleration, fading as
  exp(-tau / persistence_s) (what a near-fault pulse does for a few tenths of a second);
- `autoregressive` (measured best, docs/mpc_tuning.md): an AR(p) model of the ground acceleration (one sample per
  block, its mean; a solve between block boundaries uses the forecast from the last one), fitted online by
  recursive least squares with forgetting, iterated over the horizon and faded like the persistent model
  (exp(-tau / persistence_s): its forecast is trusted for about that long).

Each forecast is a weighted sum of fixed columns (`basis`, H N samples each: the Kanai-Tajimi filter's two free
responses, the fading, or the AR forecast's H block values each held over its block and fading), so that the QP
computes its share of them once (controllers/mpc_qp.py, BlockQP.forecast_terms) and each solve only weighs them.
"""
from __future__ import annotations

import collections

import numpy as np
import scipy.linalg

from .lqg import kalman_gain

DISTURBANCES = ("zero", "kanai-tajimi", "persistent", "autoregressive")


class AutoRegressive:
    """a_j = theta' [a_(j-1) .. a_(j-p)] + e_j, theta by recursive least squares with forgetting lambda:
    k = P phi / (lambda + phi' P phi), theta += k (a - theta' phi), P = (P - k phi' P) / lambda.
    `forecast(n)` iterates the model n samples ahead from the last p (zeros before any data), each clipped at
    twice the largest |a| of the last `window` samples: an unstable fit is not trusted beyond the recent amplitude
    (over the last p samples alone that would clip a slow wave's forecast near its zero crossings)."""

    def __init__(self, order: int, forgetting: float, window: int):
        self.theta = np.zeros(order)
        self.P = np.eye(order) * 1e2
        self.lam = forgetting
        self.hist = np.zeros(order)   # the last p samples, newest first
        self.recent = collections.deque([0.0], maxlen=max(window, order))   # the last |a|

    def add(self, a: float) -> None:
        phi = self.hist
        Pphi = self.P @ phi
        k = Pphi / (self.lam + phi @ Pphi)
        self.theta = self.theta + k * (a - self.theta @ phi)
        self.P = (self.P - np.outer(k, Pphi)) / self.lam
        self.hist = np.concatenate([[a], self.hist[:-1]])
        self.recent.append(abs(a))

    def forecast(self, n: int) -> np.ndarray:
        th, h = self.theta.tolist(), self.hist.tolist()   # plain floats: n short dot products, every solve
        bound = 2.0 * max(self.recent)
        out = []
        for _ in range(n):
            a = sum(t * x for t, x in zip(th, h))
            a = bound if a > bound else (-bound if a < -bound else a)
            out.append(a)
            h = [a, *h[:-1]]
        return np.array(out)


def kanai_tajimi(omega: float, zeta: float, dt: float):
    """The filter x'' + 2 zeta omega x' + omega^2 x = -w, a_g = -(2 zeta omega x' + omega^2 x): its discrete
    transition at dt, its output row and its noise input (zero-order hold)."""
    A = np.array([[0.0, 1.0], [-omega**2, -2 * zeta * omega]])
    E = scipy.linalg.expm(np.block([[A, np.array([[0.0], [-1.0]])], [np.zeros((1, 3))]]) * dt)
    return E[:2, :2], np.array([-omega**2, -2 * zeta * omega]), E[:2, 2]


class Forecast:
    """`observe(a_g, k)` at every control period k (the table's reading); `weights()` the forecast now, as its
    weights on `basis`' columns (None for `zero`); `series()` the forecast itself, basis @ weights (H N samples)."""

    def __init__(self, kind: str, H: int, N: int, dt: float, persistence_s: float, kanai_tajimi_filter=(15.6, 0.6),
                 ar_order: int = 7, ar_forgetting: float = 0.99, ar_window: int = 1):
        if kind not in DISTURBANCES:
            raise ValueError(f"unknown forecast {kind!r}: one of {', '.join(DISTURBANCES)}")
        self.kind, self.H, self.N = kind, H, N
        self.a_g = 0.0
        self.decay = np.exp(-np.arange(H * N) * dt / persistence_s)
        columns = []
        if kind == "kanai-tajimi":
            self.kt = kanai_tajimi(*kanai_tajimi_filter, dt)
            Af, cf, gf = self.kt
            # the ground filter's own Kalman gain from the accelerometer (noise 1 % of 1 m/s^2: nearly exact)
            self.kt_L = kalman_gain(Af, cf[None, :], np.outer(gf, gf), np.array([[1e-4]]))
            self.kt_pred = np.zeros(2)
            self.kt_hat = np.zeros(2)
            rows, x = [], cf
            for _ in range(H * N):  # cf Af^i: the free response's samples from the filter's state
                rows.append(x)
                x = x @ Af
            kt_rows = np.array(rows)
            columns = [kt_rows[:, 0], kt_rows[:, 1]]
        if kind == "persistent":
            columns.append(self.decay)
        if kind == "autoregressive":
            self.ar = AutoRegressive(ar_order, ar_forgetting, window=ar_window)
            self.ar_sum = 0.0
            columns = list((np.kron(np.eye(H), np.ones((N, 1))) * self.decay[:, None]).T)
        self.basis = np.column_stack(columns) if columns else None   # (H N, m)

    def observe(self, a_g: float, k: int) -> None:
        self.a_g = a_g
        if self.kind == "kanai-tajimi":
            Af, cf, _ = self.kt
            self.kt_hat = self.kt_pred + self.kt_L[:, 0] * (a_g - cf @ self.kt_pred)
            self.kt_pred = Af @ self.kt_hat
        elif self.kind == "autoregressive":
            self.ar_sum += a_g
            if (k + 1) % self.N == 0:  # one sample per block: its mean
                self.ar.add(self.ar_sum / self.N)
                self.ar_sum = 0.0

    def weights(self) -> np.ndarray | None:
        """The Kanai-Tajimi filter's state (its free response), the present ground acceleration (fading), or the
        autoregressive forecast's H block values."""
        if self.kind == "kanai-tajimi":
            return self.kt_hat
        if self.kind == "persistent":
            return np.array([self.a_g])
        if self.kind == "autoregressive":
            return self.ar.forecast(self.H)
        return None

    def series(self) -> np.ndarray:
        """The forecast over the plan's H N control periods."""
        w = self.weights()
        return np.zeros(self.H * self.N) if w is None else self.basis @ w
