"""What `run` prints of a remote controller's link (remote.py) and of a paced run (realtime.py), from their
summaries (a run's `remote` and `realtime` entries)."""
from __future__ import annotations

from .results import LinkReport, PacingReport


def remote_lines(name: str, r: LinkReport) -> list[str]:
    """What `run` prints of a remote run (the fallback has its own note)."""
    us = lambda s: "-" if s is None else f"{1e6 * s:.0f} us"  # noqa: E731
    dropped = {"late": r.late, "malformed": r.malformed, "foreign": r.foreign}
    counts = ", ".join(f"{n} {k}" for k, n in dropped.items() if n)
    lines = [f"note: {name}: {r.replies} replies in {r.periods} periods, {r.misses} missed (force held)"
             + (f", {counts} dropped" if counts else "") + f"; round trip p50 {us(r.round_trip_p50_s)}, p99 "
             f"{us(r.round_trip_p99_s)}, max {us(r.round_trip_max_s)}"]
    lines += [f"note: {name}: {e['message']}" for e in r.events]
    return lines


def paced_lines(name: str, r: PacingReport) -> list[str]:
    """What `run` prints of a paced run."""
    us = lambda s: f"{1e6 * s:.0f} us"  # noqa: E731
    line = (f"note: {name} paced at {r.rate_hz:g} Hz over {r.periods} periods: release jitter p50 "
            f"{us(r.jitter_p50_s)}, p99 {us(r.jitter_p99_s)}, max {us(r.jitter_max_s)}; ")
    if r.misses == 0:
        return [line + "no deadline missed"]
    return [line + f"{r.misses} deadlines missed (first at t = {r.first_miss_at_s:.3f} s; longest by "
            f"{us(r.longest_miss_s)} at t = {r.longest_miss_at_s:.3f} s; {r.longest_miss_streak} in a row "
            f"at most), {r.overruns} overruns"]
