"""`python -m atmd_mujoco.opensees`: write a building on a record as a standalone OpenSeesPy script.

The model and the analysis are atmd_mujoco/opensees_model.py's (the one description the benchmark runs in process):
one node per floor and per damper, each story a zeroLength element (Elastic, or BoucWen for a yielding building), the
dampers' springs and dashpots, Rayleigh damping as specified, the record as a Path time series under
UniformExcitation, Newmark average acceleration at the step. The TMD is passive (no actuator): the script is the
testbed's `passive` run, and matches its peak roof.
"""
from __future__ import annotations

import argparse
import sys

from . import UserError


def main(argv: list[str] | None = None) -> int:
    from .records import NAMED_RECORDS, load_record
    from .cli import OneLineParser, guarded, positive_float
    from .spec import load_spec
    from .opensees_model import write_script
    p = OneLineParser(prog="python -m atmd_mujoco.opensees", description=__doc__,
                      formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--building", help="building spec (default: the shipped 11-story building)")
    p.add_argument("--quake", default="elcentro", help=f"record in the script ({', '.join(NAMED_RECORDS)} or a "
                                                        f"record file; default elcentro)")
    p.add_argument("--records-dir", help="folder of the record files (as for run)")
    p.add_argument("--step", type=positive_float, help="analysis step in s (default: the building's physics step)")
    p.add_argument("--out", required=True, help="the script to write, e.g. model.py")
    args = p.parse_args(argv)

    def body() -> int:
        spec = load_spec(args.building)
        record = load_record(args.quake, args.records_dir).time_scaled(spec.record_time_scale)
        if args.step is not None and args.step > record.dt * (1 + 1e-9):
            raise UserError(f"--step {args.step:g} s is coarser than the record's step {record.dt:g} s; give "
                            f"{record.dt:g} or less")
        path = write_script(spec, record, args.out, args.step)
        print(f"wrote {path}: {spec.name} on {record.name} in OpenSeesPy; run it with  python {path}")
        return 0
    return guarded(body)


if __name__ == "__main__":
    sys.exit(main())
