"""`remote:udp://HOST:PORT` (or tcp://): a controller in another process, language or machine, over the network.

The protocol, the client side and the reference client are in atmd_mujoco/remote.py; docs/bridge.md has the wire
format and how to point a real-time target at the testbed.
"""
from __future__ import annotations

from .base import register


def _remote_variant(arg: str):
    from atmd_mujoco.remote import RemoteController
    return RemoteController(arg)


def _no_address():
    from atmd_mujoco import UserError
    raise UserError("remote needs the client's address: remote:udp://HOST:PORT or remote:tcp://HOST:PORT")


register("remote", _no_address, "a controller over the network: remote:udp://HOST:PORT or remote:tcp://HOST:PORT "
         "(options ?deadline=S&fallback=N&sensors=a,b; docs/bridge.md)", in_default=False, variant=_remote_variant)
