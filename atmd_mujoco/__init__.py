"""atmd-mujoco: a MuJoCo testbed for seismic control of shear buildings with an active tuned mass damper."""

__version__ = "0.1.0"


class UserError(Exception):
    """Bad input or an impossible request: the command line prints the message (one line) and exits non-zero."""
