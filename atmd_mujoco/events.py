"""Plants that change during the record: a story (or every story) loses a fraction of its stiffness, at a given
time or when its drift ratio first passes a threshold (damage makes the building time-varying).

    k_i -> (1 - loss) k_i   from the event's step k_e on (steps k >= k_e integrate the damaged building)

k_e is the first sample t_k = k h (k >= 1) at or after the given time, or the first sample whose drift ratio
|x_i - x_(i-1)| / h_i passes the threshold (the story's; with every story, any story's). The MuJoCo model is changed
in place at that step (the story tendons' stiffness, mjcf.py) and restored after the run; the analytic cross-check
(crossval.py) integrates the nominal plant's state space up to k_e and the damaged one's from its state there. The
damping stays the plant's (Rayleigh's dashpots are the nominal building's), the dampers and the device too;
controllers keep their design.

Written `--event STORY:LOSS@t=T` or `STORY:LOSS@drift=R` (STORY a story number, 1 the first, or `all`), e.g.
`--event 1:0.3@drift=0.005`; in a study `event: {story: 1, loss: 0.3, drift_ratio: 0.005}` (or `time_s: T`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import UserError
from .spec import Plant
from .validate import known


@dataclass(frozen=True)
class PlantEvent:
    story: int | None         # 1 = the first story; None: every story
    loss: float               # the fraction of the stiffness lost, in (0, 1)
    time_s: float | None = None
    drift_ratio: float | None = None

    def __post_init__(self):
        if not (isinstance(self.loss, (int, float)) and not isinstance(self.loss, bool) and 0 < self.loss < 1):
            raise UserError(f"plant event: the stiffness loss {self.loss!r} must be a fraction in (0, 1), e.g. 0.3")
        if (self.time_s is None) == (self.drift_ratio is None):
            raise UserError("plant event: give either a time (t=T) or a drift-ratio threshold (drift=R), one of them")
        if self.time_s is not None and not (isinstance(self.time_s, (int, float)) and math.isfinite(self.time_s)
                                            and self.time_s >= 0):
            raise UserError(f"plant event: the time {self.time_s!r} must be a finite number of seconds, 0 or more")
        if self.drift_ratio is not None and not (isinstance(self.drift_ratio, (int, float))
                                                 and math.isfinite(self.drift_ratio) and self.drift_ratio > 0):
            raise UserError(f"plant event: the drift-ratio threshold {self.drift_ratio!r} must be a positive number "
                            f"(e.g. 0.005 for 0.5 %)")

    @property
    def where(self) -> str:
        return "every story" if self.story is None else f"story {self.story}"

    def label(self) -> str:
        when = f"at t = {self.time_s:g} s" if self.time_s is not None else \
            f"when its drift ratio first passes {100 * self.drift_ratio:g} %"
        return f"{self.where} loses {100 * self.loss:g} % of its stiffness {when}"

    def to_dict(self) -> dict:
        return {"story": self.story if self.story is not None else "all", "loss": self.loss, "time_s": self.time_s,
                "drift_ratio": self.drift_ratio}

    def check(self, n_stories: int, duration_s: float) -> None:
        """Against the building and the run: a story it has, a time within the run."""
        if self.story is not None and not 1 <= self.story <= n_stories:
            raise UserError(f"plant event: story {self.story} is not a story of the building (1 to {n_stories})")
        if self.time_s is not None and self.time_s > duration_s:
            raise UserError(f"plant event: t = {self.time_s:g} s is beyond the record ({duration_s:g} s run); give "
                            f"a time within it")

    def stories(self, n_stories: int) -> np.ndarray:
        """Indices (0 = the first story) of the stories that lose stiffness."""
        return np.arange(n_stories) if self.story is None else np.array([self.story - 1])

    def first_step(self, h: float) -> int | None:
        """k_e of a timed event: the first sample at or after its time, at least 1."""
        return None if self.time_s is None else max(1, int(math.ceil(self.time_s / h - 1e-9)))

    def passed(self, drift_ratios: np.ndarray) -> bool:
        """Whether these drift ratios (one per story, at one sample) pass the threshold."""
        return bool(np.max(np.abs(drift_ratios[self.stories(len(drift_ratios))])) > self.drift_ratio)

    def first_crossing(self, disp: np.ndarray, story_height_m) -> int | None:
        """k_e of a drift-triggered event from floor displacements (N+1, n): the first sample k >= 1 past it."""
        ratios = np.abs(np.diff(disp, axis=1, prepend=0.0)) / np.asarray(story_height_m)
        over = np.flatnonzero(np.max(ratios[:, self.stories(disp.shape[1])], axis=1) > self.drift_ratio)
        over = over[over >= 1]
        return int(over[0]) if len(over) else None

    def damaged_plant(self, plant: Plant, n_stories: int) -> Plant:
        """The plant after the event: k_i (1 + dK)(1 + story_dK_i)(1 - loss) on the stories it hits."""
        story = np.asarray(plant.story_dK if plant.story_dK else np.zeros(n_stories), dtype=float)
        story = story.copy()
        idx = self.stories(n_stories)
        story[idx] = (1 + story[idx]) * (1 - self.loss) - 1
        return replace(plant, name=f"{plant.name}+damaged", story_dK=tuple(float(v) for v in story))


def parse_event(text: str, where: str = "--event") -> PlantEvent:
    """STORY:LOSS@t=T or STORY:LOSS@drift=R (STORY a number or all)."""
    head, at, trigger = str(text).partition("@")
    story, colon, loss = head.partition(":")
    key, eq, value = trigger.partition("=")
    if not (at and colon and eq) or key.strip() not in ("t", "drift"):
        raise UserError(f"{where} {text!r}: write STORY:LOSS@t=SECONDS or STORY:LOSS@drift=RATIO (STORY a number or "
                        f"all), e.g. 1:0.3@drift=0.005")
    try:
        s = None if story.strip() == "all" else int(story)
        lo, v = float(loss), float(value)
    except ValueError:
        raise UserError(f"{where} {text!r}: the story must be a number or all, the loss and the "
                        f"{'time' if key.strip() == 't' else 'threshold'} numbers") from None
    try:
        return PlantEvent(s, lo, v if key.strip() == "t" else None, v if key.strip() == "drift" else None)
    except UserError as exc:
        raise UserError(f"{where} {text!r}: {str(exc).removeprefix('plant event: ')}") from None


def event_from_dict(raw, where: str) -> PlantEvent:
    """A study's event: {story: N or all, loss, time_s or drift_ratio}."""
    if isinstance(raw, dict):
        known(raw, {"story", "loss", "time_s", "drift_ratio"}, f"{where}: event")
    if not isinstance(raw, dict) or "loss" not in raw:
        raise UserError(f"{where}: event must be a mapping {{story: N or all, loss: L, time_s: T or drift_ratio: R}}, "
                        f"got {raw!r}")
    story = raw.get("story", "all")
    if story != "all" and (isinstance(story, bool) or not isinstance(story, int)):
        raise UserError(f"{where}: event story must be a story number or all, got {story!r}")
    try:
        return PlantEvent(None if story == "all" else story, raw["loss"], raw.get("time_s"), raw.get("drift_ratio"))
    except UserError as exc:
        raise UserError(f"{where}: {exc}") from None


class StoryStiffness:
    """The story tendons' stiffness in a compiled MuJoCo model: damaged in place, restored after the run."""

    def __init__(self, mj_model, event: PlantEvent, n_stories: int):
        self.m, self.event = mj_model, event
        self.ids = np.array([mj_model.tendon(f"story_{i + 1}").id for i in event.stories(n_stories)])
        self.intact = mj_model.tendon_stiffness[self.ids].copy()

    def damage(self) -> None:
        self.m.tendon_stiffness[self.ids] = (1 - self.event.loss) * self.intact

    def restore(self) -> None:
        self.m.tendon_stiffness[self.ids] = self.intact
