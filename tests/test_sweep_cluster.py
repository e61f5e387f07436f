"""A sweep on a real multi-process dask cluster, started as a user starts one: a
`dask scheduler` and two `dask worker` processes, each from its own command line, on
loopback; `tacan sweep --scheduler` runs on them, one worker (its nanny and its worker
process) is killed with SIGKILL mid-sweep, and the table equals a local run bit for bit.
docs/sweeps.md ("On a real cluster") gives the same commands."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import tacan_core as core
from server.wire import platform as platform_wire
from server.wire.sweeps import sweep
from tacan_core.study import sweep as engine

distributed = pytest.importorskip("distributed")

REPO = Path(__file__).resolve().parents[1]
#: A failsafe on every wait below (each waits for a state, not for a time).
DEADLINE_S = 240.0
#: The design of the heavy-tacan platform (sensor, servo, inhibit) in the irregular sea state 5.
HEAVY = {k: v for k, v in platform_wire.platform_to_wire(core.PLATFORMS["heavy-tacan"]).items()
         if k in ("sensor", "servo", "inhibit")}
SPEC = {"name": "cluster", "block_runs": 2,
        "base": {"scenario": "frigate-ss5", "duration_s": 300, "rate_hz": 50, **HEAVY},
        "grid": {"track.heading_deg": [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330],
                 "mast.height_m": [20, 30]}}


def _start(*args: str, tmp: Path, name: str) -> subprocess.Popen:
    """``dask <args>`` (python -m dask: the `dask` command of this environment) in its own
    session, so that killing its process group kills a worker's nanny and its child."""
    log = open(tmp / f"{name}.log", "w")
    return subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=REPO, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True,
                            env={**os.environ, "PYTHONPATH": str(REPO)})


def _wait(what: str, ready, procs=()) -> None:
    deadline = time.monotonic() + DEADLINE_S
    while not ready():
        for p in procs:
            assert p.poll() is None, f"{what}: a process ended with {p.returncode}"
        assert time.monotonic() < deadline, f"{what}: not within {DEADLINE_S:g} s"
        time.sleep(0.05)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=20)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait(timeout=20)


def test_tacan_sweep_on_a_dask_scheduler_survives_a_killed_worker(tmp_path):
    if "__mutmut_" in os.environ.get("MUTANT_UNDER_TEST", ""):
        pytest.skip("no dask cluster in a forked mutmut run")
    spec_file = tmp_path / "cluster.json"
    spec_file.write_text(json.dumps(SPEC))
    spec = engine.parse_spec(SPEC)
    started: list[subprocess.Popen] = []
    try:
        info = tmp_path / "scheduler.json"
        started.append(_start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                              "--scheduler-file", str(info), tmp=tmp_path, name="scheduler"))
        _wait("the scheduler's address file", info.exists, started)
        _wait("the scheduler's address", lambda: "address" in (info.read_text() or "{}") and
              json.loads(info.read_text()).get("address"), started)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for name in ("w1", "w2"):
            started.append(_start("worker", address, "--nworkers", "1", "--nthreads", "1",
                                  "--host", "127.0.0.1", "--no-dashboard", "--name", name,
                                  "--local-directory", str(tmp_path / name), tmp=tmp_path, name=name))
        with distributed.Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=DEADLINE_S)
            worker_pids = c.run(os.getpid)
        assert len(worker_pids) == 2

        out = tmp_path / "out"
        cli = subprocess.Popen([sys.executable, str(REPO / "tacan_cli.py"), "sweep", str(spec_file),
                                "--out", str(out), "--scheduler", address], cwd=REPO,
                               env={**os.environ, "PYTHONPATH": str(REPO)}, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
        started.append(cli)
        _wait("the first block", lambda: any(out.glob("block-*.parquet")), [cli])
        done_at_kill = len(list(out.glob("block-*.parquet")))
        os.killpg(started[1].pid, signal.SIGKILL)       # worker w1: its nanny and its process
        started[1].wait(timeout=20)
        stdout, stderr = cli.communicate(timeout=DEADLINE_S)
        assert cli.returncode == 0, stderr[-3000:]
        assert done_at_kill < spec.blocks               # killed mid-sweep
        alive = []                                      # one worker process is gone, one runs
        for pid in worker_pids.values():
            try:
                os.kill(pid, 0)
                alive.append(pid)
            except ProcessLookupError:
                pass
        assert len(alive) == 1
        table = engine.read_results(out)
    finally:
        for p in reversed(started):
            _stop(p)
    reference = sweep(SPEC, tmp_path / "local", workers=1)
    assert table.num_rows == spec.runs and table.equals(reference)


_HEAP_PROBE = r"""
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from tacan_core.study.sweep import tune_worker_malloc

def in_heap(a):
    addr = a.__array_interface__["data"][0]
    for line in open("/proc/self/maps"):
        if line.rstrip().endswith("[heap]"):
            lo, hi = (int(x, 16) for x in line.split()[0].split("-"))
            if lo <= addr < hi:
                return True
    return False

def rss():
    return int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")

def kept():
    # whether 96 MiB freed (four 24 MiB blocks: more than one 64 MiB heap of a thread's
    # arena) stay with the process (are not given back)
    a = [np.ones(3 * 2 ** 20) for _ in range(4)]
    full = rss()
    del a
    return full - rss() < 16 * 2 ** 20

pool = ThreadPoolExecutor(1)             # dask runs its tasks in a thread pool
before = in_heap(np.ones(2 ** 18))       # 2 MiB
kept_before = kept()
tuned = tune_worker_malloc()
in_threads = all(pool.submit(kept).result() for _ in range(3))
print(before, tuned, in_heap(np.ones(2 ** 18)), tune_worker_malloc(), kept_before, kept(),
      in_threads)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux") or not os.confstr("CS_GNU_LIBC_VERSION"),
                    reason="glibc's malloc only")
def test_a_worker_gets_large_arrays_from_the_heap_again():
    """Under the environment dask's nanny gives a worker (MALLOC_TRIM_THRESHOLD_=65536),
    glibc maps every array above 128 KiB afresh; after ``tune_worker_malloc`` a 2 MiB
    array comes from the heap, and 96 MiB freed, in the main thread or in a pool thread as
    a task runs in, stay with the worker for its next run (they were given back to the
    system at once). A user's MALLOC_MMAP_THRESHOLD_ is left
    alone, a trim threshold of the user's keeps its effect, and so is a process without the
    nanny's variable."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "MALLOC_TRIM_THRESHOLD_": "65536"}
    env.pop("MALLOC_MMAP_THRESHOLD_", None)
    out = subprocess.run([sys.executable, "-c", _HEAP_PROBE], cwd=REPO, env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    assert out == ["False", "True", "True", "True", "False", "True", "True"]
    env["MALLOC_TRIM_THRESHOLD_"] = "65537"                 # the user's: the heap, but trimmed
    out = subprocess.run([sys.executable, "-c", _HEAP_PROBE], cwd=REPO, env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    assert out[:6] == ["False", "True", "True", "True", "False", "False"]
    env["MALLOC_TRIM_THRESHOLD_"] = "65536"
    env["MALLOC_MMAP_THRESHOLD_"] = "131072"
    out = subprocess.run([sys.executable, "-c", _HEAP_PROBE], cwd=REPO, env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    assert out == ["False", "False", "False", "False", "False", "False", "False"]
    for name in ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_"):   # a plain process
        env.pop(name)
    out = subprocess.run([sys.executable, "-c", _HEAP_PROBE], cwd=REPO, env=env, check=True,
                         capture_output=True, text=True).stdout.split()
    assert out[1] == "False" and out[3] == "False"
