"""`at2nf`: adaptive interval type-2 fuzzy neural network controller with an MLP identifier and an EKF, plus a PID.

Sensors: the roof displacement and velocity relative to the ground (nothing else). Signals are normalised:
y = x_roof / Y_REF (0.1 m), v = x'_roof / V_REF (0.5 m/s), forces as u / u_max. Periods:
- the PID runs every control period (1 ms);
- the identifier, its Jacobian, the EKF and the fuzzy network's (held) output run every identification period
  T_id = 20 ms. Over one 1 ms step the full force moves the roof by ~3 micrometres against decimetres of response,
  so a Jacobian identified at 1 kHz carries no information. Over 20 ms the full force moves it 1.1 mm, while the
  constant-acceleration extrapolation of the roof leaves ~0.2 mm: the force is the largest thing left to learn.
  Longer periods are worse, not better: at 50 ms the building's own dynamics in the residual swamp the force
  (a least-squares fit of the same closed-loop data then gets even the sign of dy/du wrong).
Parts (parameters in controllers/params/at2nf.yaml):
1. Identifier: one-hidden-layer MLP predicting y(t + T_id) from the tapped delay lines U = [u(t), u(t - T_id), ...,
   y(t), y(t - T_id), ..., 1] (n_u = n_y = 3 delays; forces in units of u_ref_id u_max; u(t) the force commanded
   at the start of the period, decided from y(t) alone, so the input cannot leak the target through the feedback),
   plus a PRBS probing force of +-dither u_max held over each period (closed-loop identifiability: the PID's force
   is a function of y(t), which is also an input). Hidden g(net) = (1 - exp(-net)) / (1 + exp(-net)), linear
   output; the MLP predicts the residual of the constant-acceleration extrapolation in units of residual_ref:
   y_hat = 3 y(t) - 3 y(t - T) + y(t - 2T) + residual_ref (w2 . o).
   Online gradient descent on E = (y - y_hat)^2 / 2:  w2 += eta e o;  w1_i += eta e g'(net_i) w2_i U, with e
   clipped to +-id_error_clip in the step (a pulse's one violent sample must not saturate every hidden neuron),
   and no step for a period whose force was clipped (the clip hides the dither and the force's variation: the
   net would learn that the force does nothing). Weights start random (seeded).
2. Jacobian: dy/du = (residual_ref / u_ref_id) sum_i w1_{i,u} g'(net_i) w2_i, w1_{i,u} the weights from the newest
   force input. The EKF uses its low-pass J_s (time constant jacobian_tau_s) and takes no step while J and J_s
   disagree in sign, or disagree with the actuator's sign (jacobian_sign = -1: the force that pushes the TMD +x
   pulls the roof -x, so over 20 ms dy/du < 0 in any building; the PID's sign encodes the same fact, as SAC's
   sign assumption does in OSAC). A Jacobian of the wrong sign teaches the network positive feedback: with 1 %
   sensor noise the identifier can get there, and did (El Centro, 32.9 cm); the EKF now holds still instead.
3. IT2FNN: inputs X = (y, x'_roof / V_REF_FNN), N = 9 rules on a 3 x 3 grid of centres c_k with widths
   [sigma_lower, sigma_upper]; f_upper_k = exp(-|X - c_k|^2 / sigma_upper^2), f_lower_k = exp(-|X - c_k|^2 /
   sigma_lower^2); Nie-Tan type reduction z_k = (f_upper_k + f_lower_k) / sum_j (f_upper_j + f_lower_j);
   u_c = w . z. With odd_symmetric the rules at c and -c share one weight with opposite signs (w = S theta, the
   centre rule has none): a shear building is symmetric in +-x, and without the tie the centre rule learns a
   constant force offset. theta starts at zero: the controller knows nothing of the building.
4. EKF on theta driving the roof displacement to zero: phi = J_s S' z, gain K = P phi / (R + phi' P phi),
   theta -= K y, P = P - K phi' P + Q; z is the rule activation that produced the force of the period just ended
   (the fuzzy output is evaluated once per T_id and held, so that force and activation belong together). The EKF
   starts after a warm-up (ekf_warmup_s) in which the identifier alone learns. Anti-windup: while the period's
   force was clipped, only a step that moves u_c back from the clipped side is taken. Projection: |theta| <=
   weight_max. The one-step target always asks for more gain; unbounded, the network grows stiffer with every
   second of shaking until, after a long record, it sustains a limit cycle in free vibration (measured: 12 mm RMS
   after three Hachinohe records in a row, against 0.1 mm for the PID alone).
   Dead zone: while the roof's recent peak (a peak-hold of |y| decaying with quiet_tau_s) stays below quiet_m,
   there is no dither and neither the identifier nor the EKF learns: the quiet building carries no information,
   and probing it forever would shake it for nothing.
   PID in parallel: the roof force f = Kp e + Ki int e + Kd de/dt with e = -y, applied as u_PID = -f (the actuator
   pulls the roof with -u). u = u_max (u_c + u_PID + dither), clipped; the integral is not integrated while
   saturated. The PID is deliberately soft (Kp = 0.5: full force at 0.2 m): it keeps the building safe while the
   network learns, and the network supplies the rest.
Non-finite weights, covariance or Jacobian raise Diverged: the loop falls back to the passive TMD.
Ablation: `at2nf-pid` (the PID alone, dither included) and `at2nf-fnn` (the fuzzy network with its identifier and
EKF, no PID).
"""
from __future__ import annotations

import math

import numpy as np

from .base import ControlContext, Controller, Diverged, register
from .params import flag, integer, load_params, number, numbers

PARAMS = {  # what controllers/params/at2nf.yaml must hold (the values and their meaning are documented there)
    "Y_REF": number(positive=True), "V_REF": number(positive=True), "V_REF_FNN": number(positive=True),
    "T_id": number(positive=True), "n_u": integer(1), "n_y": integer(3),  # the extrapolation uses 3 samples
    "q": integer(1), "eta": number(positive=True), "centres_1d": numbers(),
    "sigma_lower": number(positive=True), "sigma_upper": number(positive=True),
    "ekf_P0": number(positive=True), "ekf_Q": number(low=0.0), "ekf_R": number(positive=True),
    "ekf_warmup_s": number(low=0.0), "Kp": number(), "Ki": number(), "Kd": number(), "dither": number(low=0.0),
    "residual_ref": number(positive=True), "init_scale": number(positive=True), "u_ref_id": number(positive=True),
    "id_error_clip": number(positive=True), "odd_symmetric": flag, "jacobian_tau_s": number(positive=True),
    "jacobian_sign": number(low=-1.0), "quiet_m": number(low=0.0), "quiet_tau_s": number(positive=True),
    "weight_max": number(positive=True),
}


def g(net):
    """(1 - exp(-net)) / (1 + exp(-net)) = tanh(net / 2)."""
    return np.tanh(0.5 * net)


def g_prime(net):
    gn = g(net)
    return 0.5 * (1.0 - gn * gn)


class MLPIdentifier:
    """y_hat = w2 . g(W1 U), trained by gradient descent on (y - y_hat)^2 / 2."""

    def __init__(self, n_in: int, q: int, eta: float, rng: np.random.Generator, scale: float = 0.3):
        self.W1 = rng.normal(0.0, scale, (q, n_in))
        self.w2 = rng.normal(0.0, scale, q)
        self.eta = eta

    def predict(self, U: np.ndarray) -> float:
        return float(self.w2 @ g(self.W1 @ U))

    def train(self, U: np.ndarray, y: float, e_clip: float = math.inf) -> float:
        """One gradient step on the sample (U, y); returns the error before the step. The step uses the error
        clipped to +-e_clip, so that one violent sample (a pulse) cannot saturate every hidden neuron."""
        net = self.W1 @ U
        o = g(net)
        e = y - float(self.w2 @ o)
        e_step = max(-e_clip, min(e_clip, e))
        gp = 0.5 * (1.0 - o * o)
        self.W1 += self.eta * e_step * np.outer(gp * self.w2, U)
        self.w2 += self.eta * e_step * o
        return e

    def jacobian(self, U: np.ndarray, input_index: int) -> float:
        """d y_hat / d U[input_index] = sum_i W1[i, input_index] g'(net_i) w2_i."""
        return float(np.sum(self.W1[:, input_index] * g_prime(self.W1 @ U) * self.w2))


def nie_tan(X: np.ndarray, centres: np.ndarray, sigma_lower: float, sigma_upper: float) -> np.ndarray:
    """Type-reduced rule activations z_k = (f_upper_k + f_lower_k) / sum_j (f_upper_j + f_lower_j)."""
    d2 = np.sum((X - centres) ** 2, axis=1)
    f = np.exp(-d2 / sigma_upper**2) + np.exp(-d2 / sigma_lower**2)
    return f / f.sum()


def mirror_tying(centres: np.ndarray) -> np.ndarray:
    """S with w = S theta: the rule at c and the rule at -c get opposite weights (one free weight per pair), a rule
    at the origin none, so u_c(-X) = -u_c(X). A shear building is symmetric in +-x: the force for -X is minus the
    force for X, and no rule can learn a constant offset."""
    N = len(centres)
    cols = []
    for k in range(N):
        m = int(np.argmin(np.sum((centres + centres[k]) ** 2, axis=1)))
        if k < m:
            col = np.zeros(N)
            col[k], col[m] = 1.0, -1.0
            cols.append(col)
    return np.array(cols).T if cols else np.zeros((N, 0))


def ekf_step(w: np.ndarray, P: np.ndarray, phi: np.ndarray, y: float, R: float, Q: np.ndarray):
    """K = P phi / (R + phi' P phi);  w -= K y;  P = P - K phi' P + Q."""
    Pphi = P @ phi
    K = Pphi / (R + phi @ Pphi)
    return w - K * y, P - np.outer(K, Pphi) + Q


class AT2NF(Controller):
    name = "at2nf"

    def __init__(self, params: dict | None = None, use_pid: bool = True, use_fnn: bool = True):
        self.p = params or load_params("at2nf", PARAMS)
        self.use_pid, self.use_fnn = use_pid, use_fnn
        self.sensors = ("roof_displacement", "roof_velocity")  # output names (atmd_mujoco/outputs.py)

    def reset(self, context: ControlContext) -> None:
        p = self.p
        self.dt = context.control_dt
        self.u_max = context.force_limit_N
        self.y_ref, self.v_ref = float(p["Y_REF"]), float(p["V_REF"])
        self.v_ref_fnn = float(p["V_REF_FNN"])
        self.every = max(1, int(round(p["T_id"] / self.dt)))
        self.n_u, self.n_y = int(p["n_u"]), int(p["n_y"])
        rng = np.random.default_rng(context.seed)
        self.mlp = MLPIdentifier(self.n_u + self.n_y + 1, int(p["q"]), float(p["eta"]), rng, float(p["init_scale"]))
        self.res_ref = float(p["residual_ref"]) / self.y_ref
        grid = np.asarray(p["centres_1d"], float)
        self.centres = np.array([(a, b) for a in grid for b in grid])
        self.sig_lo, self.sig_hi = float(p["sigma_lower"]), float(p["sigma_upper"])
        N = len(self.centres)
        self.S = mirror_tying(self.centres) if p["odd_symmetric"] else np.eye(N)
        M = self.S.shape[1]
        self.theta = np.zeros(M)  # the EKF's state: the free rule weights, w = S theta
        self.theta_max = float(p["weight_max"])
        self.w = np.zeros(N)
        self.P = np.eye(M) * float(p["ekf_P0"]) ** 2
        self.Q = np.eye(M) * float(p["ekf_Q"]) ** 2
        self.R = float(p["ekf_R"]) ** 2
        self.Kp, self.Ki, self.Kd = float(p["Kp"]), float(p["Ki"]), float(p["Kd"])
        self.warmup = float(p["ekf_warmup_s"])
        self.u_hist = np.zeros(self.n_u)  # force at the start of each of the last n_u periods, newest first
        self.y_hist = np.zeros(self.n_y)
        self.z = np.zeros(N)
        self.z_free = np.zeros(M)
        self.u_start = 0.0
        self.clip_sign = 0.0
        self.e_clip = float(p["id_error_clip"])
        self.u_ref_id = float(p["u_ref_id"])
        self.dither = 0.0
        self.dither_amp = float(p["dither"])
        self.envelope = 0.0  # peak-hold of |y|, decaying with quiet_tau_s
        self.envelope_decay = math.exp(-self.dt / float(p["quiet_tau_s"]))
        self.quiet = float(p["quiet_m"]) / self.y_ref
        self.rng = np.random.default_rng(context.seed + 1)
        self.integral = 0.0
        self.k = 0
        self.u_c = self.u_pid = 0.0
        self.id_error = 0.0
        self.jac = 0.0
        self.jac_smooth = 0.0
        self.jacobian_sign = float(p["jacobian_sign"])
        self.jac_alpha = 1.0 - math.exp(-self.every * self.dt / float(p["jacobian_tau_s"]))
        self.saturated = False

    def update(self, y) -> float:
        yn = float(y[0]) / self.y_ref
        vn = float(y[1]) / self.v_ref
        self.envelope = max(abs(yn), self.envelope * self.envelope_decay)
        new_period = self.k % self.every == 0
        if new_period:
            self._identify_and_train(yn)
            sign = 1.0 if self.rng.random() < 0.5 else -1.0  # drawn every period, so the sequence stays seeded
            self.dither = self.dither_amp * sign if self.moving else 0.0
            if self.use_fnn:
                self.z = nie_tan(np.array([yn, vn * self.v_ref / self.v_ref_fnn]), self.centres, self.sig_lo,
                                 self.sig_hi)
                self.u_c = float(self.w @ self.z)
                self.z_free = self.S.T @ self.z
        if self.use_pid:
            e = -yn
            if not self.saturated:
                self.integral += e * self.dt
            f_roof = self.Kp * e + self.Ki * self.integral + self.Kd * (-vn)
            self.u_pid = -f_roof
        u = self.u_c + self.u_pid + self.dither
        self.saturated = abs(u) >= 1.0
        u = max(-1.0, min(1.0, u))
        if new_period:
            self.clip_sign = 0.0
            self.u_start = u  # the identifier's force input: decided from y(t) alone, so it cannot leak y(t + T)
        if self.saturated:
            self.clip_sign = math.copysign(1.0, u)  # the period's force was clipped, on this side
        self.k += 1
        return u * self.u_max

    @property
    def moving(self) -> bool:
        """The building moves enough to learn from (dead zone): below it, no probing, no identifier or EKF step."""
        return self.envelope > self.quiet

    def _identify_and_train(self, yn: float) -> None:
        """Every T_id, at time t: the identifier learns y(t) from the force held over [t - T_id, t) and the earlier
        samples; its Jacobian to that force weighs the EKF step on w for the activation z that produced it."""
        if self.k > 0:
            self.u_hist = np.roll(self.u_hist, 1)
            self.u_hist[0] = self.u_start
            U = np.concatenate([self.u_hist / self.u_ref_id, self.y_hist, [1.0]])
            y0, y1, y2 = self.y_hist[:3]
            y_ext = 3.0 * y0 - 3.0 * y1 + y2  # constant-acceleration extrapolation
            target = (yn - y_ext) / self.res_ref
            learn = self.moving
            if learn and self.clip_sign == 0.0:  # a clipped period hides the dither and the force's variation
                self.id_error = self.mlp.train(U, target, self.e_clip) * self.res_ref
            else:
                self.id_error = (target - self.mlp.predict(U)) * self.res_ref
            self.jac = self.mlp.jacobian(U, 0) * self.res_ref / self.u_ref_id
            if learn:
                self.jac_smooth += self.jac_alpha * (self.jac - self.jac_smooth)
            # the identifier agrees with its own recent past, and with the actuator's sign (the one prior, see above)
            consistent = self.jac * self.jac_smooth > 0.0 and self.jac * self.jacobian_sign >= 0.0
            if self.use_fnn and learn and self.k * self.dt >= self.warmup and consistent:
                theta, P = ekf_step(self.theta, self.P, self.jac_smooth * self.z_free, yn, self.R, self.Q)
                theta = np.clip(theta, -self.theta_max, self.theta_max)  # projection onto the weights' box
                # conditional anti-windup: while the force was clipped, only steps that pull it back are taken
                if self.clip_sign == 0.0 or (theta - self.theta) @ self.z_free * self.clip_sign < 0:
                    self.theta, self.P = theta, P
                    self.w = self.S @ theta
            if not (np.all(np.isfinite(self.w)) and np.all(np.isfinite(self.mlp.W1)) and math.isfinite(self.jac)
                    and np.all(np.isfinite(self.P))):
                raise Diverged("at2nf: non-finite identifier or fuzzy-network weights")
        self.y_hist = np.roll(self.y_hist, 1)
        self.y_hist[0] = yn

    def signals(self) -> dict:
        return {"identifier_error_m": self.id_error * self.y_ref,
                "jacobian_m_per_N": self.jac * self.y_ref / self.u_max,
                "jacobian_smoothed_m_per_N": self.jac_smooth * self.y_ref / self.u_max,
                "weights_norm": float(np.linalg.norm(self.w)),
                "u_fuzzy_N": self.u_c * self.u_max, "u_pid_N": self.u_pid * self.u_max}


register("at2nf", AT2NF, "adaptive type-2 neural-fuzzy control: MLP identifier, IT2FNN trained by an EKF, plus PID")
register("at2nf-pid", lambda: AT2NF(use_fnn=False), "at2nf's PID alone (ablation)", in_default=False)
register("at2nf-fnn", lambda: AT2NF(use_pid=False), "at2nf's fuzzy-neural part alone, EKF on (ablation)",
         in_default=False)
