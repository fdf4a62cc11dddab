"""`flc`: fuzzy logic controller on roof displacement and roof velocity.

Inputs, normalised by their scales and clipped to [-1, 1]: d = x_roof / S_d, v = x'_roof / S_v. Each has five
trapezoidal sets NB NS ZE PS PB, symmetric about zero, from four breakpoints 0 < b1 < b2 < b3 < b4 <= 1:
    ZE = (-b2, -b1, b1, b2),  PS = (b1, b2, b3, b4),  PB = (b3, b4, +inf) (a shoulder), NS and NB mirrored,
so the memberships of each input sum to one. The output has seven triangular sets NB NM NS ZE PS PM PB with
centres 0, +-c1, +-c2, +-1 (0 < c1 < c2 < 1), each triangle's feet at its neighbours' centres. Rule table: the output
index is clip(i + j - 4, -3, 3) for input indices i, j in -2..2 (a larger displacement or velocity asks for a larger
force of the same sign; with the sign and size of S_u the optimiser decides the direction). Defuzzification: the
firing-weighted average of the output sets' centroids (l + c + r) / 3, times S_u (in units of u_max). Sensors: the roof displacement and velocity.
Parameters come from controllers/params/flc.yaml, the result of `python -m atmd_mujoco.tune flc` (differential
evolution on El Centro, device as built and ideal, and Kobe's first 15 s, as built; nominal plant).
"""
from __future__ import annotations

from .base import ControlContext, Controller, register
from .params import load_params, number, numbers

PARAMS = {  # what controllers/params/flc.yaml must hold (written by python -m atmd_mujoco.tune flc --install)
    "S_d": number(positive=True), "S_v": number(positive=True), "S_u": number(positive=True),
    "b_d": numbers(4, number(low=0.0)), "b_v": numbers(4, number(low=0.0)), "c": numbers(2, number(low=0.0)),
}


def input_memberships(x: float, b: tuple[float, float, float, float]) -> list[float]:
    """Memberships of x (normalised, in [-1, 1]) in NB NS ZE PS PB."""
    b1, b2, b3, b4 = b
    a = abs(x)
    if a <= b1:
        ze, s, big = 1.0, 0.0, 0.0
    elif a < b2:
        ze = (b2 - a) / (b2 - b1)
        s, big = 1.0 - ze, 0.0
    elif a <= b3:
        ze, s, big = 0.0, 1.0, 0.0
    elif a < b4:
        big = (a - b3) / (b4 - b3)
        ze, s = 0.0, 1.0 - big
    else:
        ze, s, big = 0.0, 0.0, 1.0
    return [big, s, ze, 0.0, 0.0] if x < 0 else [0.0, 0.0, ze, s, big]


def output_centroids(c1: float, c2: float) -> list[float]:
    """Centroids (l + c + r) / 3 of the seven output triangles; the end ones are symmetric about +-1."""
    c = [-1.0, -c2, -c1, 0.0, c1, c2, 1.0]
    out = []
    for k in range(7):
        left = c[k - 1] if k > 0 else -2.0 + c2
        right = c[k + 1] if k < 6 else 2.0 - c2
        out.append((left + c[k] + right) / 3.0)
    return out


def infer(d: float, v: float, bd, bv, centroids) -> float:
    """Weighted average of the fired rules' output centroids (rule strength: min of the two memberships)."""
    md, mv = input_memberships(d, bd), input_memberships(v, bv)
    num = den = 0.0
    for i in range(5):
        if md[i] == 0.0:
            continue
        for j in range(5):
            if mv[j] == 0.0:
                continue
            w = md[i] if md[i] < mv[j] else mv[j]
            k = i + j - 4
            k = 3 if k > 3 else (-3 if k < -3 else k)
            num += w * centroids[k + 3]
            den += w
    return num / den if den > 0.0 else 0.0


def params_from_vector(p) -> dict:
    """The optimiser's vector -> parameters: breakpoints from positive increments (so they stay ordered)."""
    def breakpoints(inc):
        total = sum(inc)
        acc, out = 0.0, []
        for x in inc:
            acc += x
            out.append(float(acc / total))
        return out
    return {"S_d": float(p[0]), "S_v": float(p[1]), "S_u": float(p[2]),
            "b_d": breakpoints(p[3:7]), "b_v": breakpoints(p[7:11]),
            "c": sorted([float(p[11]), float(p[12])])}  # plain floats: they go to YAML


class FLC(Controller):
    name = "flc"

    def __init__(self, params: dict | None = None):
        self.given = params  # else the building's parameter file, read at reset
        self.sensors = ("roof_displacement", "roof_velocity")  # output names (atmd_mujoco/outputs.py)

    def reset(self, context: ControlContext) -> None:
        p = self.given or load_params("flc", PARAMS, context.nominal)
        self.S_d, self.S_v, self.S_u = p["S_d"], p["S_v"], p["S_u"]
        self.b_d, self.b_v = tuple(p["b_d"]), tuple(p["b_v"])
        self.centroids = output_centroids(*p["c"])
        self.u_scale = self.S_u * context.force_limit_N

    def update(self, y) -> float:
        d = y[0] / self.S_d
        v = y[1] / self.S_v
        d = 1.0 if d > 1.0 else (-1.0 if d < -1.0 else d)
        v = 1.0 if v > 1.0 else (-1.0 if v < -1.0 else v)
        return self.u_scale * infer(d, v, self.b_d, self.b_v, self.centroids)


register("flc", FLC, "fuzzy logic on roof displacement and velocity (5x5 trapezoids, 7 triangles), tuned on El "
         "Centro and Kobe's first 15 s (controllers/params/flc.yaml)", params="flc")
