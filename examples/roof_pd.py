"""A controller of your own, as a file the testbed runs:

    python -m atmd_mujoco.run --quake kobe --controller policy:examples/roof_pd.py:make

The policy sees the observation dict (SI units, relative to the ground; each value an array of shape (1,)):
roof_displacement (m), roof_velocity (m/s), stroke (m, damper minus roof), stroke_rate (m/s); it returns the
action in [-1, 1], the actuator's force as a fraction of u_max (clipped there). Sign: a positive action pushes the
damper mass towards +x and the roof towards -x (the roof feels the reaction). The force then passes the device as built (stroke guard, actuator lag and rate limit).

`make` is a factory of the control context (the control period, the force limit and the nominal building: what a
real designer knows); a factory of no argument, or the policy function itself, work too.
"""
import numpy as np


KD = 20.0  # u / u_max per m of roof displacement (5 cm asks for the full force)
KV = 1.0   # u / u_max per m/s of roof velocity


def make(context):
    """A PD law on the roof, u / u_max = KD x_roof + KV v_roof (measured, device as built, nominal plant, peak roof:
    El Centro 6.60 cm against the passive TMD's 8.04, Kobe 30.66 against 42.30)."""
    def policy(obs):
        return np.array([np.clip(KD * obs["roof_displacement"][0] + KV * obs["roof_velocity"][0], -1.0, 1.0)])
    return policy


def wrong_sign(obs):
    """The same law with the sign reversed: it drives the building (El Centro 48 cm; the run warns about it)."""
    return np.array([np.clip(-KD * obs["roof_displacement"][0] - KV * obs["roof_velocity"][0], -1.0, 1.0)])
