"""The run header's building lines: the periods of the first three modes and each damper's tuning.

Periods are the undamped ones, T_i = 2 pi / w_i with K phi = w^2 M phi, of the plant simulated (a perturbed plant's
M and K; a yielding building's initial, elastic stiffness), without and with its dampers. A damper's tuning is
given against the bare nominal building's mode it is tuned to (mode 1 for a damper of given k and c):

    frequency ratio f = sqrt(k / m_d) / w_mode,   damping ratio zeta = c / (2 sqrt(k m_d)),   mass ratio m_d / M
"""
from __future__ import annotations

import math

import numpy as np

from .structure import modal_analysis, structural_matrices


def first_periods_s(spec, plant, with_dampers: bool, count: int = 3) -> list[float]:
    """The `count` longest finite undamped periods of the plant (an active mass driver's free mode, of infinite
    period, left out)."""
    periods = modal_analysis(structural_matrices(spec, plant, with_dampers)).periods_s
    return [float(t) for t in periods if math.isfinite(t)][:count]


def periods_line(spec, plant) -> str:
    bare, damped = first_periods_s(spec, plant, False), first_periods_s(spec, plant, True)
    elastic = " (initial stiffness)" if spec.hysteresis is not None else ""
    names = "dampers" if len(spec.dampers) > 1 else ("AMD" if spec.active.stiffness_N_per_m == 0 else "TMD")
    fmt = lambda ts: " ".join(f"{t:.3f}" for t in ts)  # noqa: E731  (no comma: the line breaks only at commas)
    free = " (its free mode left out)" if any(d.stiffness_N_per_m == 0 for d in spec.dampers) else ""
    pronoun = "them" if names == "dampers" else "it"
    return (f"periods of modes 1-3{elastic}: {fmt(bare)} s without the {names}, {fmt(damped)} s with "
            f"{pronoun}{free}")


def tuning_line(spec, damper) -> str:
    """One damper's tuning (module docstring); an active mass driver has no spring, so only its mass ratio."""
    kind = "AMD" if damper.stiffness_N_per_m == 0 else "TMD"
    head = (f"{kind} {damper.name} on floor {damper.floor}{' (active)' if damper.active else ''}: mass ratio "
            f"{100 * damper.mass_ratio:.2f} %")
    if damper.stiffness_N_per_m == 0:
        return head + f", no spring (an active mass driver), dashpot {damper.damping_Ns_per_m:g} N s/m"
    mode = damper.mode or 1
    w_d = math.sqrt(damper.stiffness_N_per_m / damper.mass_kg)
    ratio = w_d / float(np.asarray(spec.frequencies_rad_s)[mode - 1])
    zeta = damper.damping_Ns_per_m / (2 * math.sqrt(damper.stiffness_N_per_m * damper.mass_kg))
    return (head + f", frequency ratio {ratio:.3f} to mode {mode} ({w_d / (2 * math.pi):.3f} Hz), damping ratio "
            f"{100 * zeta:.2f} % (rule {damper.rule})")


def building_lines(spec, plant) -> list[str]:
    """The header's lines for the building: its periods, then each damper's tuning."""
    return [periods_line(spec, plant)] + [tuning_line(spec, d) for d in spec.dampers]
