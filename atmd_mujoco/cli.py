"""`atmd`: one console script for the testbed's commands, each a peer (`atmd run`, `atmd study`, ...).

`atmd COMMAND ARGS...` is `python -m atmd_mujoco.COMMAND ARGS...`: the command's own main(argv) runs with the rest of
the line, so its options, help and exit codes are the same either way. The commands are imported only when run, so
`atmd --help` is quick and a command's heavy imports (MuJoCo, OpenSees) cost only that command.
"""
from __future__ import annotations

import importlib
import sys

# subcommand -> (module, what it does): the one list of the project's commands
COMMANDS = {
    "run": ("atmd_mujoco.run", "simulate one record: the controllers side by side, cross-checked, with the bound"),
    "study": ("atmd_mujoco.study", "a study YAML (models/studies/ or a file): its runs, tables and figures"),
    "ida": ("atmd_mujoco.ida", "incremental dynamic analysis and fragility curves of every controller (docs/ida.md)"),
    "bench": ("atmd_mujoco.bench", "the benchmark: MuJoCo's own limit, every controller, OpenSeesPy (--quick)"),
    "tune": ("atmd_mujoco.tune", "tune flc or fopid by differential evolution (--install to ship the result)"),
    "tune-mpc": ("atmd_mujoco.tune_mpc", "the searches that chose mpc.yaml's weights"),
    "train": ("atmd_mujoco.train", "learn a linear policy on the dm_control environment (cross-entropy method)"),
    "paper": ("atmd_mujoco.paper", "a study side by side with the reference paper's tables, with verdicts"),
    "mjcf": ("atmd_mujoco.mjcf", "regenerate the shipped MJCF files from the building specs"),
    "remote": ("atmd_mujoco.remote", "the bridge's reference client: a registered controller served over UDP/TCP"),
    "opensees": ("atmd_mujoco.opensees", "write a building as a standalone OpenSeesPy script (docs/exports.md)"),
}


def usage() -> str:
    width = max(map(len, COMMANDS))
    lines = ["usage: atmd COMMAND [ARGS...]   (atmd COMMAND --help: the command's options)", "",
             "A MuJoCo testbed for seismic structural control with an active tuned mass damper.", "", "commands:"]
    lines += [f"  {name:<{width}}  {what}" for name, (_, what) in COMMANDS.items()]
    lines += ["", "atmd COMMAND is python -m atmd_mujoco.COMMAND (tune-mpc: atmd_mujoco.tune_mpc)."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv:
        print(usage(), file=sys.stderr)
        return 2
    if argv[0] in ("-h", "--help", "help"):
        print(usage())
        return 0
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f"error: unknown command {name!r}; the commands are {', '.join(COMMANDS)} (see atmd --help)",
              file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[name][0])
    return module.main(rest)


if __name__ == "__main__":
    sys.exit(main())
