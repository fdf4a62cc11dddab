"""`atmd`: one console script for the testbed's commands, each a peer (`atmd run`, `atmd study`, ...), and the
plumbing they share (option types and groups, the one-line usage error, error handling, output folders): every
command imports its plumbing from here, and no command imports another.

`atmd COMMAND ARGS...` is `python -m atmd_mujoco.COMMAND ARGS...`: the command's own main(argv) runs with the rest of
the line, so its options, help and exit codes are the same either way. The commands are imported only when run, so
`atmd --help` is quick and a command's heavy imports (MuJoCo, OpenSees) cost only that command.
"""
from __future__ import annotations

import argparse
import importlib
import math
import sys
from pathlib import Path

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
    "publish": ("atmd_mujoco.publish", "a finished study's report and figures as a docs page (--docs DIR)"),
    "mjcf": ("atmd_mujoco.mjcf", "regenerate the shipped MJCF files from the building specs"),
    "remote": ("atmd_mujoco.remote", "the bridge's reference client: a registered controller served over UDP/TCP"),
    "opensees": ("atmd_mujoco.opensees", "write a building as a standalone OpenSeesPy script (docs/exports.md)"),
}


# --- the commands' shared plumbing: option types, option groups, the one-line parser, errors, out folders -------
# (each imports the library inside the function, so that `atmd --help` stays quick)

def finite_float(text: str) -> float:
    """An option that is a finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return v


def finite_floats(text: str) -> tuple[float, ...]:
    """A comma-separated list of finite numbers."""
    return tuple(finite_float(t.strip()) for t in text.split(","))


def story_factors_option(text: str) -> tuple[float, ...] | dict[int, float]:
    """--story-dK: one factor per story (K1,K2,...), or STORY:K pairs for some stories (1:-0.3,6:0.1)."""
    if ":" not in text:
        return finite_floats(text)
    out = {}
    for item in text.split(","):
        story, sep, factor = item.partition(":")
        try:
            n = int(story)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{item.strip()!r} is not STORY:K (a story number, a colon, a factor: "
                                             f"1:-0.3)") from None
        if not sep or n in out:
            raise argparse.ArgumentTypeError(f"{item.strip()!r}: give each story once, as STORY:K (1:-0.3)")
        out[n] = finite_float(factor.strip())
    return out


def positive_float(text: str) -> float:
    """An option that is a finite number above zero (a time, a scale)."""
    v = finite_float(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{v}: must be above 0")
    return v


def whole(text: str) -> int:
    """An option that is a whole number."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None


def count(text: str, what: str = "") -> int:
    """An option that counts something (iterations, repeats, a population): a whole number, 1 or more."""
    v = whole(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"{v}: give 1 or more{what}")
    return v


def seed(text: str) -> int:
    """--seed: a whole number, 0 or more (what numpy's generators take)."""
    v = whole(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"{v}: a seed is 0 or more")
    return v


def workers(text: str) -> int:
    """--workers: a count of processes, 1 or more."""
    return count(text, " processes")


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr (and exit 2), like every other error of the command."""

    def error(self, message: str):
        self.exit(2, f"error: {message} (see {self.prog} --help)\n")


def add_building_options(p: argparse.ArgumentParser) -> None:
    """The building and the plant it stands for: --building, --plant, --dM, --dK, --dC, --story-dK."""
    from .spec import NAMED_PLANTS
    g = p.add_argument_group("the building and the plant (default: the shipped 11-story building, nominal)")
    g.add_argument("--building", help="building spec YAML or name (default: the shipped 11-story building)")
    g.add_argument("--plant", default="nominal", help=f"named plant: {', '.join(NAMED_PLANTS)} (default nominal)")
    g.add_argument("--dM", type=finite_float, help="relative mass change of the building, e.g. 0.15")
    g.add_argument("--dK", type=finite_float, help="relative stiffness change of the building")
    g.add_argument("--dC", type=finite_float, help="relative damping change of the building")
    g.add_argument("--story-dK", type=story_factors_option, default=(), metavar="K1,K2,... or STORY:K,...",
                   help="relative stiffness change of each story, the first story first, comma-separated (one per "
                        "story: a building that departs from its model story by story), or only some stories as "
                        "STORY:K pairs (1:-0.3: the first story 30%% softer)")
    return g


def add_record_options(p: argparse.ArgumentParser):
    """How a record is read and scaled: --records-dir, --record-dt, --units, --scale, --pga, --time-scale,
    --duration. (The record itself, --quake, is the command's own.) Returns the group for the command's own."""
    from .workspace import RECORDS_ENV
    g = p.add_argument_group("the record")
    g.add_argument("--records-dir", help=f"folder holding kobe_1995_jma.txt and hachinohe_1968_ns.txt to read "
                                         f"instead of the shipped ones (default ${RECORDS_ENV}, else the package's)")
    g.add_argument("--record-dt", type=finite_float, help="time step of a one-column record file, s")
    g.add_argument("--units", help="units of a record file: g, m/s2 or cm/s2")
    g.add_argument("--scale", type=finite_float, help="scale the record by this factor")
    g.add_argument("--pga", type=finite_float, help="scale the record to this peak ground acceleration, in g")
    g.add_argument("--time-scale", type=finite_float, help="run the record at dt x this factor (similitude of a "
                   "laboratory model; default: the building's record_time_scale, 1 for full-scale buildings)")
    g.add_argument("--duration", type=finite_float, help="simulated time in s (default: the record; longer = free "
                                                         "vibration)")
    return g


def add_stepping_options(p: argparse.ArgumentParser):
    """The simulation's stepping and the runs' processes: --physics-dt, --control-dt, --integrator, --seed,
    --workers."""
    from .sim import INTEGRATORS
    g = p.add_argument_group("stepping")
    g.add_argument("--physics-dt", type=finite_float, help="physics step in s (default: the building's, 0.001 s for "
                   "the full-scale buildings)")
    g.add_argument("--control-dt", type=finite_float, help="control period in s (default: the building's, 0.001 s)")
    g.add_argument("--integrator", default="RK4", choices=list(INTEGRATORS), help="MuJoCo integrator (default RK4)")
    g.add_argument("--seed", type=seed, default=0, help="seed for anything random (default 0)")
    g.add_argument("--workers", type=workers, help="processes for the runs (default: all cores, and at most that; "
                                                   "1: one after another)")
    return g


def actuator_option(text: str) -> str | float:
    """--actuator: built, ideal, or a number: the actuator as built with this first-order lag time constant, s."""
    if text in ("built", "ideal"):
        return text
    try:
        v = finite_float(text)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"{text!r}: give built, ideal or a lag time constant in s (0.03)") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"{v}: a lag time constant is 0 s or more")
    return v


def add_device_options(p: argparse.ArgumentParser):
    """The device, one switch per part: --stroke-guard, --end-stops, --actuator; --ideal-device for all three."""
    g = p.add_argument_group("the device (default: as built, with the stroke guard, the end stops and the real "
                             "actuator)")
    g.add_argument("--stroke-guard", choices=["on", "off"],
                   help="the stroke guard around every active controller (default on; off with --ideal-device)")
    g.add_argument("--end-stops", choices=["on", "off"],
                   help="the damper's end stops at +-s_max, a bumper (default on; off with --ideal-device, where on "
                        "adds them)")
    g.add_argument("--actuator", type=actuator_option, metavar="built|ideal|LAG",
                   help="built: the building's actuator, its lag and rate limit (default); ideal: instantaneous, no "
                        "lag and no rate limit (with --ideal-device); a number: the actuator's first-order lag time "
                        "constant in s instead of the building's (0.02 s), its rate limit kept")
    g.add_argument("--ideal-device", action="store_true",
                   help="the ideal device: no guard, no end stops, an ideal actuator (the force limit stays)")
    return g


def add_imperfection_options(p: argparse.ArgumentParser):
    """Sensor and actuator imperfections: --imperfections YAML, and the options that add to it."""
    g = p.add_argument_group("imperfections (default none)")
    g.add_argument("--imperfections", help="YAML of sensor/actuator imperfections and end stops "
                                           "(see atmd_mujoco/imperfections.py); the options below add to it")
    g.add_argument("--sensor-noise", type=finite_float, help="sensor noise std as a fraction of each sensor's ideal "
                                                             "peak")
    g.add_argument("--sensor-delay", type=int, help="sensor sampling delay, control periods")
    g.add_argument("--actuator-delay", type=finite_float, help="actuator pure delay, s")
    return g


def add_output_options(p: argparse.ArgumentParser):
    """Where and what a run writes: --out, --overwrite, --no-rerun, --json."""
    g = p.add_argument_group("output")
    g.add_argument("--out", help="output folder (default a new folder under logs/)")
    g.add_argument("--overwrite", action="store_true", help="replace the earlier run in the --out folder (refused "
                                                            "without it)")
    g.add_argument("--no-rerun", action="store_true", help="do not write the Rerun recording")
    g.add_argument("--json", action="store_true", help="print summary.json to standard output (the rest to stderr)")
    return g


def device_from_args(args):
    """The device of a command's options: as built (or the ideal device, --ideal-device) with the parts switched.
    The ideal device takes added end stops and another lag through the imperfections (imperfections_from_args), so
    that it stays labelled the ideal device."""
    from . import UserError
    from .device import IDEAL, Device
    if args.ideal_device:
        if args.stroke_guard == "on" or args.actuator == "built":
            given = "--stroke-guard on" if args.stroke_guard == "on" else "--actuator built"
            raise UserError(f"--ideal-device has no stroke guard and an ideal actuator; {given} contradicts it: "
                            f"leave out one of the two")
        return IDEAL
    return Device(stroke_guard=args.stroke_guard != "off", end_stops=args.end_stops != "off",
                  actuator="ideal" if args.actuator == "ideal" else "built")


def imperfections_from_args(args):
    """The imperfections of a command's options: the --imperfections YAML, with the options given added to it
    (--actuator LAG: the actuator's lag; --end-stops on with --ideal-device: the end stops)."""
    from . import UserError
    from .imperfections import Imperfections
    raw: dict = {}
    if args.imperfections:
        from .io import read_yaml
        raw = read_yaml(Path(args.imperfections), "--imperfections") or {}
        if not isinstance(raw, dict):
            raise UserError(f"--imperfections {args.imperfections}: expected a mapping")
    sensors, actuator = dict(raw.get("sensors") or {}), dict(raw.get("actuator") or {})
    if args.sensor_noise is not None:
        sensors["noise_fraction"] = args.sensor_noise
    if args.sensor_delay is not None:
        sensors["delay_periods"] = args.sensor_delay
    if isinstance(args.actuator, float):
        actuator["lag_s"] = args.actuator
    if args.actuator_delay is not None:
        actuator["delay_s"] = args.actuator_delay
    raw = {**raw, "sensors": sensors or None, "actuator": actuator or None}
    if args.ideal_device and args.end_stops == "on":
        raw["end_stops"] = True
    return Imperfections.from_dict(raw, where=f"imperfections{' ' + args.imperfections if args.imperfections else ''}")


def default_out_dir(kind: str, label: str) -> Path:
    """A new folder under the output root (logs/): <kind>-<time>-<label>, -1, -2... if taken."""
    from datetime import datetime
    from .workspace import OUTPUT_ROOT
    stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
    base = OUTPUT_ROOT / f"{kind}-{stamp}-{label}"
    out, i = base, 1
    while out.exists():
        out, i = Path(f"{base}-{i}"), i + 1
    return out


def guarded(body, interrupted="interrupted: nothing of this command was written as complete") -> int:
    """Run a command's body: its errors become one line on stderr and an exit code, never a traceback.
    `interrupted`: the line for a Ctrl-C (or a function that makes it)."""
    from concurrent.futures.process import BrokenProcessPool
    from . import UserError
    from .faults import exit_on_second_interrupt
    from .sim import ControllerError
    try:
        return body()
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ControllerError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        exit_on_second_interrupt()
        print(interrupted() if callable(interrupted) else interrupted, file=sys.stderr)
        return 130
    except OSError as exc:  # a folder that cannot be made or written, a full disk: the user's to fix, not a bug
        where = f" ({exc.filename})" if exc.filename else ""
        print(f"error: {exc.strerror or exc}{where}; check the path, its permissions and the disk's free space",
              file=sys.stderr)
        return 2
    except (BrokenProcessPool, MemoryError):  # a worker killed by the system, most often for its memory
        print("error: a run ran out of memory or its worker process was killed; run fewer at once (--workers 1) "
              "or ask for less (a shorter --duration, horizon or preview; no --full-histories)", file=sys.stderr)
        return 5


# --- `atmd`: the dispatcher ----------------------------------------------------------------------------------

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
