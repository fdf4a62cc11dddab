"""atmd-mujoco: a MuJoCo testbed for seismic control of shear buildings with an active tuned mass damper."""

import os

# dm_control picks an OpenGL backend at import; the testbed renders nothing (Rerun draws), so ask for none.
os.environ.setdefault("MUJOCO_GL", "disable")

__version__ = "0.1.0"


class UserError(Exception):
    """Bad input or an impossible request: the command line prints the message (one line) and exits non-zero."""
