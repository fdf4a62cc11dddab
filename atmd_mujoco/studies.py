"""A study: its YAML (Study, load_study), its runs (Task, plan, run_key), their execution and storage (execute,
run_task, pending) and their results (load_run, collect, run_study: tables, figures, recordings, summary.json).
The command is study.py (`python -m atmd_mujoco.study`, whose help lists the YAML's keys; docs/studies.md); the
benchmark and the IDA plan and run through here too.

Every run is independent and stored atomically in <out>/runs/<key>.json, keyed by a hash of everything that
determines it (run_key): a study that is interrupted resumes where it stopped, and a finished run is never
repeated. Runs go to local processes or a Dask cluster (cluster.py).
"""
from __future__ import annotations

import hashlib
import json
import sys
import time
from dataclasses import dataclass, field, replace
from functools import lru_cache, partial
from pathlib import Path

import numpy as np

from . import UserError, __version__
from .device import IDEAL, Device
from .histories import history_arrays
from .imperfections import Imperfections
from .io import atomic_savez, atomic_write_text, read_yaml, remove_partials
from .metrics import benchmark_criteria, reductions
from .results import RecordScaling, RunSummary
from .records import FEMA_SETS, fema_set, load_record
from .events import PlantEvent, event_from_dict
from .scaling import Scaling, parse_scaling, scale_record
from .sim import SimSettings, check_step
from .spec import NAMED_PLANTS, Plant, load_spec, make_plant, plant_ranges, story_factors
from .workspace import models_dir, params_root, user_params_dir



@dataclass
class Study:
    name: str
    records: list[str]
    controllers: list[str]
    plants: list[Plant]
    settings: SimSettings
    building: str | None = None
    histories: str = "nominal"
    monte_carlo: dict | None = None
    mc_plants: list[Plant] = field(default_factory=list)
    mc_ranges: dict[str, tuple[float, float]] = field(default_factory=dict)  # what mc_plants were drawn from
    # scenario name -> imperfections: every nominal run again under each, beside the ideal one
    scenarios: dict[str, Imperfections] = field(default_factory=dict)
    device: Device = Device()
    ideal_device: str = "none"  # "nominal": the nominal plant's runs again on the ideal device
    compare_with: str | None = None  # "sabetahd2022": write paper_comparison.md (atmd_mujoco/paper_comparison.py)
    scaling: Scaling = Scaling()  # the records' scaling rule (scaling.py)
    record_sets: dict[str, str] = field(default_factory=dict)  # record -> the FEMA P695 set it was named by
    event: PlantEvent | None = None  # the building damaged during every record (events.py)


SETTINGS_KEYS = ("physics_dt", "control_dt", "integrator", "duration")  # a study's `settings`: steps, integrator, length


def study_path(name_or_path: str) -> Path:
    """A study's YAML: a path, or the name of a shipped study (models/studies/<name>.yaml)."""
    path = Path(name_or_path)
    if not path.suffix and not path.exists():
        path = models_dir() / "studies" / f"{name_or_path}.yaml"
    if not path.is_file():
        shipped = ", ".join(p.stem for p in sorted((models_dir() / "studies").glob("*.yaml")))
        raise UserError(f"study {name_or_path}: no such file; give a YAML path or a shipped study ({shipped})")
    return path


def load_study(name_or_path: str, extra_keys: tuple[str, ...] = ()) -> Study:
    """The study of a YAML; `extra_keys`: keys another command reads itself (the IDA's `ida`), allowed here."""
    path = study_path(name_or_path)
    raw = read_yaml(path, "study")
    if not isinstance(raw, dict):
        raise UserError(f"study {path}: expected a mapping (records, controllers, plants, ...)")
    keys = ("name", "description", "records", "controllers", "plants", "settings", "monte_carlo", "histories",
            "building", "imperfections", "stroke_guard", "end_stops", "actuator", "ideal_device", "compare_with",
            "scaling", "set_subset", "event") + tuple(extra_keys)
    unknown = set(raw) - set(keys)
    if unknown == {"ida"}:  # an IDA's description: its own command runs it
        raise UserError(f"study {path} is an incremental dynamic analysis (its `ida` block): run it with "
                        f"python -m atmd_mujoco.ida {Path(path).stem}")
    if unknown:
        raise UserError(f"study {path}: unknown key(s) {sorted(unknown)}; a study's keys are {', '.join(keys)}")
    from controllers.base import default_comparison, lookup
    for key in ("records", "plants"):
        if key in raw and not isinstance(raw[key], list):
            raise UserError(f"study {path}: {key} must be a list")
    for key in ("records", "controllers"):
        if raw.get(key, None) == []:
            raise UserError(f"study {path}: {key} is an empty list; name at least one (or leave the key out for the "
                            f"default)")
    records, record_sets = [], {}
    subset = raw.get("set_subset")  # the first n records of each set (a documented subset of a long study)
    if subset is not None and (isinstance(subset, bool) or not isinstance(subset, int) or subset < 1):
        raise UserError(f"study {path}: set_subset must be a whole number of records, 1 or more, got {subset!r}")
    for r in raw.get("records", ["elcentro", "northridge", "kobe", "hachinohe"]):
        if not isinstance(r, str):
            raise UserError(f"study {path}: a record must be a name or a path, got {r!r}")
        if r in FEMA_SETS:
            names = fema_set(r)[:subset]
            records += names
            record_sets.update({n: r for n in names})
        else:
            records.append(r)
    ctl = raw.get("controllers", "all")
    b = study_spec(raw.get("building"))  # its default comparison, and its own steps unless the study sets them
    controllers = default_comparison(b) if ctl == "all" else list(ctl) if isinstance(ctl, list) else None
    if controllers is None or not all(isinstance(c, str) for c in controllers):
        raise UserError(f"study {path}: controllers must be 'all' or a list of names")
    records, controllers = list(dict.fromkeys(records)), list(dict.fromkeys(controllers))  # each named once
    for c in controllers:
        lookup(c)
    if "uncontrolled" not in controllers:
        controllers.insert(0, "uncontrolled")
    plants = []
    for p in raw.get("plants", list(NAMED_PLANTS)):
        if isinstance(p, str):
            plants.append(make_plant(p))
        elif isinstance(p, dict) and "name" in p:
            extra = set(p) - {"name", "dM", "dK", "dC", "story_dK"}
            if extra:
                raise UserError(f"study {path}: plant {p['name']!r}: unknown key(s) {sorted(extra)}; a plant's keys "
                                f"are name, dM, dK, dC, story_dK")
            story = story_factors(p.get("story_dK", []), b.n_floors, f"study {path}: plant {p['name']!r}")
            plants.append(Plant(str(p["name"]), p.get("dM", 0.0), p.get("dK", 0.0), p.get("dC", 0.0), story))
        else:
            raise UserError(f"study {path}: a plant is a name or {{name, dM, dK, dC, story_dK}}, got {p!r}")
    if len({p.name for p in plants}) < len(plants):
        raise UserError(f"study {path}: plants must have distinct names")
    if "nominal" not in [p.name for p in plants]:
        plants.insert(0, NAMED_PLANTS["nominal"])
    st = raw.get("settings") or {}
    if not isinstance(st, dict):
        raise UserError(f"study {path}: settings must be a mapping")
    unknown = sorted(set(st) - set(SETTINGS_KEYS), key=str)
    if unknown:  # a misspelt key would be silently ignored and the study run at the defaults
        raise UserError(f"study {path}: unknown settings key {unknown[0]!r}; the settings are "
                        f"{', '.join(SETTINGS_KEYS)}")
    try:
        steps = [float(st.get(k, getattr(b, f"{k}_s"))) for k in ("physics_dt", "control_dt")]
    except (TypeError, ValueError):
        raise UserError(f"study {path}: settings physics_dt and control_dt must be numbers") from None
    for k, v in zip(("physics_dt", "control_dt"), steps):
        check_step(v, f"study {path}: settings {k}")
    duration = st.get("duration")  # s: every run this long (a short record for a test), else the record's own
    if duration is not None and (isinstance(duration, bool) or not isinstance(duration, (int, float))):
        raise UserError(f"study {path}: settings duration must be a number of seconds, got {duration!r}")
    settings = SimSettings(*steps, str(st.get("integrator", "RK4")), None if duration is None else float(duration))
    mc = raw.get("monte_carlo")
    if mc is not None and not isinstance(mc, dict):
        raise UserError(f"study {path}: monte_carlo must be a mapping {{n, seed, dM, dK}}")
    if raw.get("histories", "nominal") not in ("nominal", "all", "none"):
        raise UserError(f"study {path}: histories must be nominal, all or none")
    study = Study(str(raw.get("name", path.stem)), records, controllers, plants, settings, raw.get("building"),
                  str(raw.get("histories", "nominal")), mc)
    if mc:
        study.mc_plants, study.mc_ranges = monte_carlo_plants(mc, path, b.n_floors), mc_ranges(mc, path)
    for plant in study.plants + study.mc_plants:  # a plant that does not fit the building: an error at load
        b.perturbed(plant)
    for key in ("stroke_guard", "end_stops"):
        if not isinstance(raw.get(key, True), bool):
            raise UserError(f"study {path}: {key} must be true or false")
    if raw.get("actuator", "built") not in ("built", "ideal"):
        raise UserError(f"study {path}: actuator must be built or ideal")
    if raw.get("ideal_device", "none") not in ("none", "nominal"):
        raise UserError(f"study {path}: ideal_device must be none or nominal")
    study.device = Device(raw.get("stroke_guard", True), raw.get("end_stops", True), raw.get("actuator", "built"))
    study.ideal_device = raw.get("ideal_device", "none")
    if raw.get("compare_with") not in (None, "sabetahd2022"):
        raise UserError(f"study {path}: compare_with must be sabetahd2022 (the reference study), got "
                        f"{raw.get('compare_with')!r}")
    study.compare_with = raw.get("compare_with")
    study.scaling = parse_scaling(raw.get("scaling", "as-recorded"), f"study {path}: scaling")
    study.record_sets = record_sets
    if raw.get("event") is not None:
        study.event = event_from_dict(raw["event"], f"study {path}")
        if study.event.story is not None and not 1 <= study.event.story <= b.n_floors:
            raise UserError(f"study {path}: event story {study.event.story} is not a story of the building (1 to "
                            f"{b.n_floors})")
    imp = raw.get("imperfections")
    if imp:
        # one scenario (the keys of atmd_mujoco/imperfections.py), or named scenarios {name: {...}, ...}
        single = not isinstance(imp, dict) or set(imp) <= {"sensors", "actuator", "end_stops", "seed"}
        named = {"imperfect": imp} if single else imp
        study.scenarios = {str(n): Imperfections.from_dict(v, where=f"study {path}: imperfections {str(n)!r}")
                           for n, v in named.items()}
    return study


MAX_MONTE_CARLO = 10000  # plants: each is a run of every controller on every record (1e8 hung at load)


MC_DEFAULTS = {"dM": (-0.15, 0.15), "dK": (-0.25, 0.25)}  # drawn always; dC and story_dK only when given


def mc_ranges(mc: dict, where) -> dict[str, tuple[float, float]]:
    """The ranges a Monte Carlo draws from: dM and dK always (MC_DEFAULTS unless given), dC and story_dK when given."""
    return {**MC_DEFAULTS, **plant_ranges(mc, f"study {where}: monte_carlo", extra=("n", "seed"))}


def monte_carlo_plants(mc: dict, where, n_stories: int) -> list[Plant]:
    """n plants with dM, dK drawn uniformly from the given ranges, seeded; with `dC: [low, high]` a damping factor
    and with `story_dK: [low, high]` one stiffness factor per story (n_stories, each drawn on its own), both from a
    second stream of the same seed, so that adding them leaves every plant's dM and dK as they were."""
    ranges = mc_ranges(mc, where)
    try:
        n, seed = int(mc["n"]), int(mc.get("seed", 0))
    except (KeyError, TypeError, ValueError, OverflowError):
        raise UserError(f"study {where}: monte_carlo needs n, a number of plants (and optional seed, and dM, dK, dC, "
                        f"story_dK, each a range [low, high])") from None
    if n > MAX_MONTE_CARLO:
        raise UserError(f"study {where}: monte_carlo n {n} is more than {MAX_MONTE_CARLO} plants (each is a run of "
                        f"every controller on every record); split the study or sample fewer")
    if n < 0 or seed < 0:
        raise UserError(f"study {where}: monte_carlo n and seed must not be negative (n {n}, seed {seed})")
    rng, extra = np.random.default_rng(seed), np.random.default_rng([seed, 1])
    plants = []
    for i in range(n):
        dM, dK = float(rng.uniform(*ranges["dM"])), float(rng.uniform(*ranges["dK"]))
        dC = float(extra.uniform(*ranges["dC"])) if "dC" in ranges else 0.0
        story = tuple(float(v) for v in extra.uniform(*ranges["story_dK"], n_stories)) if "story_dK" in ranges else ()
        plants.append(Plant(f"mc-{i:03d}", dM, dK, dC, story))
    return plants


# --- one run ----------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Task:
    record: str
    controller: str
    plant: Plant
    keep_histories: bool
    key: str
    imperfections: Imperfections | None = None
    scenario: str = "ideal"
    device: Device = Device()
    scale: float = 1.0   # the scaling rule's factor of this record (computed once, in the planning process)
    scaling: str = ""    # its RecordScaling as JSON: what the run's summary says of its record
    event: PlantEvent | None = None


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """A hash of the testbed's and the controllers' code: a run stored by other code is stale. (Their parameter
    files are each in the keys of the runs that read them: params_fingerprint.)"""
    import controllers
    h = hashlib.sha256()
    for root in (Path(__file__).parent, Path(controllers.__file__).parent):
        for path in sorted(root.rglob("*.py")):
            h.update(path.read_bytes())
    return h.hexdigest()


def params_fingerprint(controller: str) -> str:
    """A hash of the parameter files a controller reads: <params>/<name>.yaml and <params>/<building>/<name>.yaml
    (and $ATMD_PARAMS_DIR/<building>/<name>.yaml) for each word of its name (mpc-preview:0.5 reads mpc.yaml), and
    for policy:<file> the file. Editing one controller's parameters changes only its own runs' keys; the
    references (uncontrolled, passive, the bounds) read none."""
    words = set(controller.replace(":", "-").split("-"))
    user_dir = user_params_dir()
    files = []  # (name in the hash: where the file is relative to its folder, so that a moved checkout agrees)
    for r in [params_root()] + ([user_dir] if user_dir else []):
        if r.is_dir():
            found = sorted(list(r.glob("*.yaml")) + list(r.glob("*/*.yaml")))
            files += [(p.relative_to(r).as_posix(), p) for p in found if p.stem in words]
    if controller.startswith("policy:"):  # policy:<file.npz>, policy:<file.py>:<function>
        target = Path(controller.split(":")[1])
        files += [(target.name, target)] if target.is_file() else []
    h = hashlib.sha256()
    for name, path in files:
        st = path.stat()
        h.update(name.encode() + b"\0" + _file_digest(path, st.st_mtime_ns, st.st_size))
    return h.hexdigest()


@lru_cache(maxsize=256)
def _file_digest(path: Path, mtime_ns: int, size: int) -> bytes:
    """A file's hash, read once per version of it (a study keys thousands of runs)."""
    return hashlib.sha256(path.read_bytes()).digest()


def run_key(spec_dict: dict, record_fingerprint: str, controller: str, plant: Plant, settings: SimSettings,
            imperfections: Imperfections | None = None, device: Device = Device(),
            event: PlantEvent | None = None) -> str:
    """A hash of everything that determines one run: building, record data, controller and the parameter files it
    reads, plant, stepping, imperfections, device, event, the code."""
    extra = {} if event is None else {"event": event.to_dict()}  # only then: every other run keeps its key
    blob = json.dumps({**extra, "spec": spec_dict, "record": record_fingerprint, "controller": controller,
                       "device": str(device), "params": params_fingerprint(controller),
                       "code": code_fingerprint(), "plant": plant.params(),
                       "settings": [settings.physics_dt, settings.control_dt, settings.integrator]
                       + ([settings.duration] if settings.duration is not None else []),  # old keys unchanged
                       "imperfections": imperfections.to_dict() if imperfections else None,
                       "version": __version__}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


@lru_cache(maxsize=8)
def study_record(name: str, records_dir: str | None, building: str | None = None):
    """The record as the building runs it (a laboratory model's at its record_time_scale)."""
    return load_record(name, records_dir).time_scaled(study_spec(building).record_time_scale)


@lru_cache(maxsize=2)
def study_spec(building: str | None):
    """The study's building, loaded once per process (incremental.py shares it)."""
    return load_spec(building)


def run_task(task: Task, out: str, building: str | None, records_dir: str | None,
             settings: SimSettings) -> RunSummary:
    """Run one case in this (worker) process and store it atomically; return its summary. A run already stored
    whole is returned as stored: a batch that Dask gives to another worker after its first worker died (the runs
    that worker finished are kept, only the missing ones computed)."""
    from .case import run_case
    from .faults import stored_run_damage
    runs = Path(out) / "runs"
    if (runs / f"{task.key}.json").is_file() and stored_run_damage(runs, task.key, task.keep_histories) is None:
        return load_run(runs / f"{task.key}.json")
    record = study_record(task.record, records_dir, building)
    record = record if task.scale == 1.0 else record.scaled(task.scale)
    result = run_case(study_spec(building), record, task.controller, task.plant, settings,
                      imperfections=task.imperfections, device=task.device, event=task.event)
    scaling = RecordScaling.from_dict(json.loads(task.scaling)) if task.scaling else None
    summary = replace(result.run, scaling=scaling, key=task.key, variant=task.scenario)
    if task.keep_histories:
        h = result.hist
        arrays = history_arrays(h)  # envelopes at 20 ms, float32 (atmd_mujoco/histories.py)
        for name, values in (h.signals or {}).items():
            arrays[f"signal/{name}"] = values
        if h.signal_t is not None:
            arrays["signal_t"] = h.signal_t
        atomic_savez(runs / f"{task.key}.npz", arrays)
    atomic_write_text(runs / f"{task.key}.json", json.dumps(summary.to_dict()))  # last: its presence means "done"
    return summary


# --- the grid ---------------------------------------------------------------------------------------------------

def plan(study: Study, records_dir: str | None, keyed: bool = True) -> list[Task]:
    """The study's runs. keyed=False: without their keys (empty), so without reading the records (to count them)."""
    from controllers.base import lookup
    spec = study_spec(study.building)
    spec_dict = spec.to_dict()
    tasks = []
    for rname in study.records:
        sc, key = {}, lambda *a, **k: ""  # noqa: E731  (keyed=False: counting only)
        if keyed:
            scaled = scale_record(rname, study_record(rname, records_dir, study.building), study.scaling, spec,
                                  study.record_sets.get(rname))
            rec = scaled.record  # as recorded: the record itself, so an unscaled study's keys stay as they were
            fingerprint = hashlib.sha256(rec.accel.tobytes()).hexdigest() + f"{rec.dt}"
            sc = {"scale": scaled.factor, "scaling": json.dumps(scaled.report().to_dict())} \
                if study.scaling.rule != "as-recorded" or study.record_sets else {}
            if study.event is not None:
                study.event.check(spec.n_floors, study.settings.n_steps(rec) * study.settings.physics_dt)
                sc["event"] = study.event
            key = partial(run_key, spec_dict, fingerprint)
        for plant in study.plants + study.mc_plants:
            keep = study.histories == "all" or (study.histories == "nominal" and plant.name == "nominal")
            dev = study.device
            for c in study.controllers:
                clairvoyant = lookup(c).clairvoyant
                reference = clairvoyant or c == "uncontrolled"
                if plant in study.mc_plants and clairvoyant:
                    continue  # the bound is a reference per named plant, not a robustness statistic
                if study.event is not None and clairvoyant:
                    continue  # its LP is of an unchanging plant: with an event it bounds nothing
                tasks.append(Task(rname, c, plant, keep, key(c, plant, study.settings, device=dev, event=study.event),
                                  device=dev, **sc))
                if plant.name == "nominal" and not reference:
                    for scenario, imp in study.scenarios.items():
                        tasks.append(Task(rname, c, plant, False, key(c, plant, study.settings, imp, dev, study.event),
                                          imp, scenario, dev, **sc))
                    if study.ideal_device == "nominal" and c != "passive":
                        tasks.append(Task(rname, c, plant, False,
                                          key(c, plant, study.settings, device=IDEAL, event=study.event),
                                          None, "ideal-device", IDEAL, **sc))
    return tasks


def execute(tasks: list[Task], out: Path, study: Study, records_dir: str | None, workers: int,
            scheduler: str | None, runner=None) -> tuple[int, int]:
    """Run the tasks not yet stored (on `runner`, a cluster.Runner, if given: its cluster serves several rounds);
    returns (computed, reused)."""
    from .cluster import Runner
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    todo = pending(tasks, runs)
    if todo and len(todo) < len(tasks):
        print(f"resuming study {study.name} in {out}: {len(tasks) - len(todo)} of {len(tasks)} runs stored, "
              f"computing the other {len(todo)}", file=sys.stderr)
    # bounds first and alone per (record, plant): their LP is cached on disk, so a second run reuses it
    todo.sort(key=lambda t: not t.controller.startswith("bound"))
    if not todo:
        return 0, len(tasks)
    from tqdm import tqdm
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), desc=f"study {study.name}", unit="run",
               file=sys.stderr, disable=not sys.stderr.isatty())
    args = (str(out), study.building, records_dir, study.settings)
    try:
        if runner is not None:
            runner.run(run_task, todo, args, bar.update)
        else:
            with Runner(workers, scheduler) as own:
                own.run(run_task, todo, args, bar.update)
    finally:
        bar.close()
        remove_partials(runs)  # an ended worker's temporary file (its run is not stored)
    return len(todo), len(tasks) - len(todo)


def pending(tasks: list[Task], runs: Path) -> list[Task]:
    """The tasks to compute: those not stored, and those whose stored files are damaged (named in one warning line
    each, removed, computed again); a killed worker's temporary files go too."""
    from .faults import discard_stored_run, stored_run_damage
    remove_partials(runs)
    todo = []
    for t in tasks:
        if (runs / f"{t.key}.json").is_file():
            damage = stored_run_damage(runs, t.key, t.keep_histories)
            if damage is None:
                continue
            print(f"warning: stored run {runs / t.key}.* ({t.controller} on {t.record}, plant {t.plant.name}, "
                  f"{t.scenario}): {damage}; computing it again", file=sys.stderr)
            discard_stored_run(runs, t.key)
        todo.append(t)
    return todo


# --- the shipped studies' sizes ----------------------------------------------------------------------------------

def study_estimate(study, records_dir: str | None) -> tuple[int, float, list[str]]:
    """(runs, expected wall seconds on one core, the records whose length was assumed) of a study: its plan, each
    run's cost (inputs.run_cost_s) over its record's length (a yielding building's with the free-vibration tail)."""
    from .case import FREE_VIBRATION_TAIL_S
    from .inputs import ASSUMED_RECORD_S, run_cost_s
    tail = FREE_VIBRATION_TAIL_S if study_spec(study.building).hysteresis is not None else 0.0
    length, assumed = {}, []
    for name in study.records:
        try:
            length[name] = study_record(name, records_dir, study.building).duration
        except UserError:
            length[name] = ASSUMED_RECORD_S
            assumed.append(name)
    tasks = plan(study, records_dir, keyed=False)
    seconds = sum(run_cost_s(t.controller, length[t.record] + tail, study.settings.physics_dt) for t in tasks)
    return len(tasks), seconds, assumed


# --- results ----------------------------------------------------------------------------------------------------

def load_run(path: Path) -> RunSummary:
    """A stored run (<out>/runs/<key>.json), typed."""
    return RunSummary.from_dict(json.loads(path.read_text()))


def collect(tasks: list[Task], out: Path, spec) -> list[RunSummary]:
    """Summaries of all tasks with reductions and J criteria against the uncontrolled run of the same record/plant."""
    summaries = [load_run(out / "runs" / f"{t.key}.json") for t in tasks]
    unc = {(s.quake, s.plant): s for s in summaries if s.controller == "uncontrolled" and s.variant == "ideal"}
    return [replace(s, reduction=reductions(s, ref := unc[(s.quake, s.plant)]),
                    criteria=benchmark_criteria(s, ref, spec.story_height_m, spec.weight_N)) for s in summaries]


def run_study(study: Study, out: Path, records_dir: str | None, workers: int, scheduler: str | None,
              recordings: bool = True, paper_dir: str | None = None) -> dict:
    t0 = time.perf_counter()
    spec = study_spec(study.building)
    reference = None
    if study.compare_with:  # found before the runs: a missing file is an error now, not after an hour
        from .paper_comparison import load_reference
        reference = load_reference(paper_dir)
    tasks = plan(study, records_dir)
    from .cluster import Runner
    with Runner(workers, scheduler) as runner:
        computed, reused = execute(tasks, out, study, records_dir, workers, scheduler, runner)
    summaries = collect(tasks, out, spec)
    from .report import write_figures, write_recordings, write_tables
    tables = write_tables(summaries, study, spec, out)
    write_figures(summaries, tasks, study, spec, out)
    if study.record_sets:  # record sets: medians, dispersions, paired ratios, the verdict (suites.py)
        from .suites import write_suite_report
        scalings = list({s.scaling.record: s.scaling for s in summaries if s.scaling is not None}.values())
        tables += "\n\n" + write_suite_report(summaries, out, scalings)
    if recordings:
        write_recordings(summaries, tasks, spec, out)
    if reference is not None:
        from .paper_comparison import write_comparison
        write_comparison(reference, summaries, out)
    from .preview import write_preview
    write_preview(summaries, out)
    wall = time.perf_counter() - t0
    summary = {"study": study.name, "runs": [s.to_dict() for s in summaries], "computed": computed, "reused": reused, "wall_s": wall,
               "execution": runner.usage.to_dict()}
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1))
    return {"summary": summary, "runs": summaries, "tables": tables, "spec": spec}
