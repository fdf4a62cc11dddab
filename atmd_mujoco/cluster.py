"""Where a study's runs execute: in this process, in local worker processes, or on a Dask cluster, in batches.

The function the workers call, `run_batch`, lives here, in a module that is only ever imported (never run as
`__main__`): a task pickles a reference to it by module and name, which every worker can import. (A function of
a module started with `python -m` is `__main__.<name>` and no worker has that `__main__`.)

Batching: a Dask task carries several runs, so that the scheduler's per-task cost (`task_cost_s`: milliseconds) is a
small share of the simulation time of the task (seconds per run), the batches shrinking towards the end so that no
slot idles long (`batches`). `Usage.overhead` measures what is left on the cluster in use:

    overhead = (wall time x worker slots - sum of the runs' simulation wall times) / sum of simulation wall times,

which counts everything that is not a run (scheduling, transfer, idle slots at the end of a round) as overhead.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

BATCHES_PER_SLOT = 4   # enough batches per worker slot to balance the load, few enough to keep the scheduler idle
MAX_BATCH = 32         # runs per task at most: a lost worker loses no more than this to redo (each run is stored)
CONNECT_TIMEOUT_S = 20.0  # a scheduler that does not answer in this time is taken as not there


def run_batch(run_one, tasks: list, *args) -> list[float]:
    """run_one(task, *args) for each task in this (worker) process (studies.run_task, which stores each run
    atomically); their wall times (s)."""
    walls = []
    for task in tasks:
        t0 = time.perf_counter()
        run_one(task, *args)
        walls.append(time.perf_counter() - t0)
    return walls


def batches(tasks: list, slots: int) -> list[list]:
    """The tasks in consecutive batches, guided: each batch the remaining tasks over BATCHES_PER_SLOT x slots
    (at most MAX_BATCH, at least 1), so the first batches are large (few tasks for the scheduler) and the last
    ones single runs (an idle slot at the end waits for one run at most)."""
    out, i, per = [], 0, BATCHES_PER_SLOT * max(1, slots)
    while i < len(tasks):
        size = max(1, min(MAX_BATCH, math.ceil((len(tasks) - i) / per)))
        out.append(tasks[i:i + size])
        i += size
    return out


@dataclass
class Usage:
    """What the runs of a Runner cost: wall time of the rounds, the runs' own simulation time, worker slots."""
    wall_s: float = 0.0
    sim_s: float = 0.0
    runs: int = 0
    slots: int = 1

    @property
    def overhead(self) -> float:
        """(wall x slots - simulation) / simulation: the share of the slots' time spent on anything but runs."""
        return (self.wall_s * self.slots - self.sim_s) / self.sim_s if self.sim_s > 0 else math.nan

    def to_dict(self) -> dict:
        return {"wall_s": self.wall_s, "sim_s": self.sim_s, "runs": self.runs, "slots": self.slots,
                "overhead": self.overhead}


TRACES_PER_SLOT = 2  # run_traces: traces under way per worker slot (one running, one queued behind it)


class Runner:
    """Runs batches of study tasks: `workers` <= 1 in this process, else a process pool, or with `scheduler`
    'local' a local Dask cluster of `workers` processes, or 'tcp://host:port' (or tls://) a running one. One Runner
    serves several rounds (an IDA's hunt-and-fill) with one cluster, started at the first round with work. Use as a
    context manager."""

    def __init__(self, workers: int, scheduler: str | None = None):
        self.workers, self.scheduler = max(1, workers), scheduler
        self.client = self.cluster = self.pool = self._pool_block = None
        self.usage = Usage()
        self.started = False

    def __enter__(self) -> "Runner":
        return self

    def _start(self) -> None:
        """The cluster or pool, at the first round with work (a study that resumes with nothing to do starts none)."""
        self.started = True
        if self.scheduler:
            from dask.distributed import Client, LocalCluster
            if self.scheduler == "local":
                # the scheduler's HTTP server on a free port (None still asks for 8787: a second local study at
                # the same time got "Port 8787 is already in use" as a warning)
                self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                            dashboard_address=":0")
            try:
                self.client = Client(self.cluster if self.cluster is not None else self.scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
            except (OSError, TimeoutError, ValueError) as exc:
                from . import UserError
                raise UserError(f"--scheduler {self.scheduler}: no Dask scheduler answers there ({exc}); start one "
                                f"(dask scheduler, docs/ida.md) or use --scheduler local") from None
            self.usage.slots = max(1, sum(self.client.nthreads().values()))
        elif self.workers > 1:  # faults.worker_pool: an error or a Ctrl-C ends its workers at once
            from .faults import worker_pool
            self._pool_block = worker_pool(self.workers)
            self.pool = self._pool_block.__enter__()
            self.usage.slots = self.workers

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        if self.pool is not None:
            self._pool_block.__exit__(*exc)

    def run(self, run_one, tasks: list, args: tuple, progress=None) -> None:
        """run_one(task, *args) for every task (a function of an importable module, never of __main__);
        `progress(n)` after every n runs done."""
        if not tasks:
            return
        t0, walls = self._begin()
        if self.client is not None or self.pool is not None:
            futures = [self._submit(run_one, b, args) for b in batches(tasks, self.usage.slots)]
            for fut in self._as_completed(futures):
                w = fut.result()
                walls += w
                progress and progress(len(w))
        else:
            for t in tasks:
                walls += run_batch(run_one, [t], *args)
                progress and progress(1)
        self._account(t0, walls)

    def _begin(self) -> tuple[float, list[float]]:
        """Start the cluster if it is not yet: the wall clock's start and the list of each run's own time."""
        if not self.started:
            self._start()
        return time.perf_counter(), []

    def _account(self, t0: float, walls: list[float]) -> None:
        self.usage.wall_s += time.perf_counter() - t0
        self.usage.sim_s += sum(walls)
        self.usage.runs += len(walls)

    def _submit(self, run_one, batch: list, args: tuple):
        if self.client is not None:
            return self.client.submit(run_batch, run_one, batch, *args, pure=False)
        return self.pool.submit(run_batch, run_one, batch, *args)

    def _as_completed(self, futures: list):
        if self.client is not None:
            from dask.distributed import as_completed
        else:
            from concurrent.futures import as_completed
        return as_completed(futures)

    def run_traces(self, run_one, first: list, args: tuple, then) -> None:
        """Adaptive work (an IDA's hunt-and-fill): run each trace's `first` task, and as each task completes, the
        tasks `then(task)` returns (its trace's next run, which depends on it; none when the trace is done); one
        run per submission, and no round that waits for the slowest trace. The traces start in the order of
        `first`, at most TRACES_PER_SLOT per worker slot at a time (the next as one ends), so they also end in about
        that order: a study stopped part-way has its first traces whole, not a part of every one."""
        if not first:
            return
        t0, walls = self._begin()
        waiting = list(first)
        if self.client is None and self.pool is None:  # in this process: trace by trace
            while waiting:
                todo = [waiting.pop(0)]
                while todo:
                    t = todo.pop(0)
                    walls += run_batch(run_one, [t], *args)
                    todo = then(t) + todo
        else:
            live = {}

            def start(task) -> None:
                live[self._submit(run_one, [task], args)] = task
            for task in waiting[:TRACES_PER_SLOT * self.usage.slots]:
                start(task)
            del waiting[:TRACES_PER_SLOT * self.usage.slots]
            while live:
                for fut in self._first_completed(list(live)):
                    walls += fut.result()
                    following = then(live.pop(fut))
                    if not following and waiting:  # its trace is done: the next trace begins
                        following = [waiting.pop(0)]
                    for task in following:
                        start(task)
        self._account(t0, walls)

    def _first_completed(self, futures: list) -> set:
        if self.client is not None:
            from dask.distributed import wait
        else:
            from concurrent.futures import wait
        return wait(futures, return_when="FIRST_COMPLETED").done


def overhead_line(usage: Usage) -> str:
    return (f"{usage.runs} runs on {usage.slots} worker slot(s): {usage.wall_s:.1f} s wall, {usage.sim_s:.1f} s of "
            f"runs; scheduling and idle overhead {100 * usage.overhead:.1f} % of the run time")



def _nothing(*_) -> None:
    return None


def task_cost_s(runner: Runner, n: int = 200) -> float:
    """The cluster's cost of one task (s of a worker slot): n empty tasks submitted together, their wall time times
    the slots over n (submission, scheduling, transfer and the result, with no run in it)."""
    if not runner.started:
        runner._start()
    t0 = time.perf_counter()
    if runner.client is not None:
        from dask.distributed import wait
        wait([runner.client.submit(run_batch, _nothing, [i], pure=False) for i in range(n)])
    elif runner.pool is not None:
        for f in [runner.pool.submit(run_batch, _nothing, [i]) for i in range(n)]:
            f.result()
    return (time.perf_counter() - t0) * runner.usage.slots / n
