"""A real multi-process Dask cluster (a `dask scheduler` and two `dask worker` processes on 127.0.0.1): a study
through `python -m atmd_mujoco.study --scheduler tcp://...` gives the numbers of one process; a killed client
resumes with only the missing runs redone; batching."""
import json
import os
import signal
import socket
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

import pytest

from atmd_mujoco.cluster import MAX_BATCH, Usage, batches
from atmd_mujoco.studies import load_study, run_study
from atmd_mujoco.records import packaged_records_dir
from tests.conftest import ROOT

SHARED_RECORDS = packaged_records_dir()  # the package's records

DASK = Path(sys.executable).parent / "dask"
STUDY = """name: tiny-cluster
records: [elcentro, northridge]
controllers: [passive, lqr]
plants: [nominal]
histories: none
settings: {duration: 3.0}
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """The address of a scheduler with two single-threaded workers; every process killed at the end."""
    tmp = tmp_path_factory.mktemp("dask")
    addr = f"tcp://127.0.0.1:{free_port()}"
    procs = []

    def start(*args):
        log = open(tmp / f"{len(procs)}.log", "w")
        procs.append(subprocess.Popen([str(DASK), *args], cwd=ROOT, stdout=log, stderr=subprocess.STDOUT,
                                      start_new_session=True))  # its own group: killed with whatever it spawned
    try:
        start("scheduler", "--host", "127.0.0.1", "--port", addr.rsplit(":", 1)[1], "--no-dashboard")
        for _ in range(2):
            start("worker", addr, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--local-directory", str(tmp))
        from dask.distributed import Client
        with Client(addr, timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
        yield addr, procs
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def stored(out: Path) -> dict:
    """The stored runs by key, without the wall times (which differ between any two runs)."""
    return {f.stem: {k: v for k, v in json.loads(f.read_text()).items() if "wall" not in k}
            for f in (out / "runs").glob("*.json")}


@pytest.mark.slow  # a scheduler and two workers started, a study through them
def test_study_on_a_real_cluster_gives_the_numbers_of_one_process(cluster, tmp_path):
    addr, _ = cluster
    (tmp_path / "s.yaml").write_text(STUDY)
    r = subprocess.run([sys.executable, "-m", "atmd_mujoco.study", str(tmp_path / "s.yaml"), "--out",
                        str(tmp_path / "dask"), "--scheduler", addr, "--records-dir", str(SHARED_RECORDS),
                        "--no-rerun"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "(6 computed, 0 reused)" in r.stdout
    run_study(load_study(str(tmp_path / "s.yaml")), tmp_path / "one", str(SHARED_RECORDS), workers=1,
              scheduler=None, recordings=False)
    a, b = stored(tmp_path / "dask"), stored(tmp_path / "one")
    assert len(a) == 6 and a == b  # the same keys and every number identical
    usage = json.loads((tmp_path / "dask" / "summary.json").read_text())["execution"]
    assert usage["slots"] == 2 and usage["runs"] == 6


IDA = """name: ida-cluster
records: [elcentro, northridge]
controllers: [passive]
plants: [nominal]
histories: none
settings: {duration: 3.0}
ida: {method: hunt-fill, first_g: 0.1, step_g: 0.2, step_growth_g: 0.1, budget: 4, collapse_drift_ratio: 0.004}
"""


@pytest.mark.slow  # a scheduler and two workers started, an IDA through them
def test_ida_on_a_real_cluster_gives_the_numbers_of_one_process(cluster, tmp_path):
    """`python -m atmd_mujoco.ida --scheduler tcp://...`: four hunt-and-fill traces (two records, uncontrolled
    and passive), each trace's next run submitted to the cluster when its last is done; the same runs, in the same
    order, and every number, as in one process."""
    from atmd_mujoco.incremental import load_ida, run_ida
    addr, _ = cluster
    (tmp_path / "i.yaml").write_text(IDA)
    r = subprocess.run([sys.executable, "-m", "atmd_mujoco.ida", str(tmp_path / "i.yaml"), "--out",
                        str(tmp_path / "dask"), "--scheduler", addr, "--records-dir", str(SHARED_RECORDS)],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "16 runs (16 computed, 0 reused)" in r.stdout
    study, plan = load_ida(str(tmp_path / "i.yaml"))
    one = run_ida(study, plan, tmp_path / "one", str(SHARED_RECORDS), workers=1, scheduler=None)
    on_cluster = json.loads((tmp_path / "dask" / "ida.json").read_text())
    assert on_cluster["points"] == [json.loads(json.dumps(asdict(p))) for p in one.points]
    assert stored(tmp_path / "dask") == stored(tmp_path / "one")
    assert on_cluster["execution"]["slots"] == 2 and on_cluster["execution"]["runs"] == 16


@pytest.mark.slow  # a scheduler and two workers started, a study through them
def test_killed_client_resumes_with_only_the_missing_runs(cluster, tmp_path):
    addr, _ = cluster
    (tmp_path / "s.yaml").write_text(STUDY.replace("duration: 3.0", "duration: 4.0"))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "atmd_mujoco.study", str(tmp_path / "s.yaml"), "--out", str(out),
           "--scheduler", addr, "--records-dir", str(SHARED_RECORDS), "--no-rerun"]
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline and len(list((out / "runs").glob("*.json"))) < 1:
        time.sleep(0.1)
    p.send_signal(signal.SIGKILL)
    p.wait()
    from dask.distributed import Client
    with Client(addr, timeout="30s") as c:  # the scheduler drops a lost client's tasks; a running one finishes
        def busy(dask_worker):
            return len(dask_worker.state.executing) + len(dask_worker.state.ready)
        while time.time() < deadline and (c.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks))
                                          or any(c.run(busy).values())):
            time.sleep(0.2)
    done = {f.name: f.stat().st_mtime_ns for f in (out / "runs").glob("*.json")}
    assert 1 <= len(done) < 6
    assert not list((out / "runs").glob("*.partial"))
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    assert f"({6 - len(done)} computed, {len(done)} reused)" in r.stdout, r.stdout[-300:]
    for name, mtime in done.items():
        assert (out / "runs" / name).stat().st_mtime_ns == mtime


@pytest.mark.slow  # a scheduler and three workers started, one killed mid-batch
def test_killed_worker_loses_only_its_running_batch(cluster, tmp_path):
    """A third worker joins and, the other two paused, takes the first batch (two runs); it is killed (kill -9)
    once it has stored the first of them. Dask gives its batch to the two others, which keep the run already stored
    (written once) and compute the rest; the numbers are one process's."""
    addr, procs = cluster
    study = STUDY.replace("controllers: [passive, lqr]", "controllers: [passive, lqr, lqg, osac, at2nf]") \
        .replace("plants: [nominal]", "plants: [nominal, model1]").replace("duration: 3.0", "duration: 1.0")
    (tmp_path / "s.yaml").write_text(study)  # 24 runs on 3 slots: the first batches hold two runs each
    extra = subprocess.Popen([str(DASK), "worker", addr, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                              "--local-directory", str(tmp_path)], cwd=ROOT, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
    workers = procs[1:]
    try:
        from dask.distributed import Client
        with Client(addr, timeout="60s") as c:
            c.wait_for_workers(3, timeout=120)
        for w in workers:
            os.killpg(w.pid, signal.SIGSTOP)
        out = tmp_path / "out"
        p = subprocess.Popen([sys.executable, "-m", "atmd_mujoco.study", str(tmp_path / "s.yaml"), "--out", str(out),
                              "--scheduler", addr, "--records-dir", str(SHARED_RECORDS), "--no-rerun"], cwd=ROOT,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 300
        while time.time() < deadline and not list((out / "runs").glob("*.json")):
            time.sleep(0.02)
        os.killpg(extra.pid, signal.SIGKILL)
        extra.wait()
        first = {f.name: f.stat().st_mtime_ns for f in (out / "runs").glob("*.json")}
        for w in workers:
            os.killpg(w.pid, signal.SIGCONT)
        stdout, stderr = p.communicate(timeout=600)
        assert p.returncode == 0, stderr[-2000:]
        assert "(24 computed, 0 reused)" in stdout
        assert len(first) == 1
        for name, mtime in first.items():  # the killed worker's stored run: never computed again
            assert (out / "runs" / name).stat().st_mtime_ns == mtime
    finally:
        for w in workers:
            os.killpg(w.pid, signal.SIGCONT)
        if extra.poll() is None:
            os.killpg(extra.pid, signal.SIGKILL)
            extra.wait()
    run_study(load_study(str(tmp_path / "s.yaml")), tmp_path / "one", str(SHARED_RECORDS), workers=1,
              scheduler=None, recordings=False)
    a, b = stored(out), stored(tmp_path / "one")
    assert len(a) == 24 and a == b


def test_unreachable_scheduler_is_a_user_error(monkeypatch):
    import atmd_mujoco.cluster as cl
    from atmd_mujoco import UserError
    from atmd_mujoco.cluster import Runner
    monkeypatch.setattr(cl, "CONNECT_TIMEOUT_S", 0.5)  # nobody listens: refused at once, then retried until this
    with pytest.raises(UserError, match="no Dask scheduler answers there"):
        with Runner(1, f"tcp://127.0.0.1:{free_port()}") as r:
            r.run(print, [1], ())


def test_batches_cover_every_task_once_in_order():
    tasks = list(range(1000))
    b = batches(tasks, 2)
    assert [t for x in b for t in x] == tasks and len(b[0]) == MAX_BATCH and len(b[-1]) == 1
    b = batches(tasks[:20], 2)  # guided: ceil(remaining / (4 batches per slot x 2 slots)) each
    assert [len(x) for x in b] == [3, 3, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1]
    assert [t for x in b for t in x] == tasks[:20]
    assert batches([], 4) == []


def test_overhead_is_idle_slot_time_over_run_time():
    assert Usage(wall_s=10.0, sim_s=19.0, runs=4, slots=2).overhead == pytest.approx(1 / 19)
