"""The server's child processes (the worker pool, its resource tracker, the sweeps' dask
workers) end with it, and the temporary files of work it was doing do not outlive it.

Against a real server started the way ``tacan serve`` starts it (``server.main.serve``)
on 127.0.0.1; every wait waits for a state (a process gone, a sweep running) with a
deadline, never for a fixed time.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import pytest

from server_support import PAPER_SOLVE, REPO, child_pids, ctrl_c_as_in_a_terminal, free_port

pytest.importorskip("distributed")

#: A sweep long enough to be caught running (60 runs of 12 000 samples).
SLOW = {"name": "slow", "block_runs": 4,
        "base": {"scenario": "paper-case-1", "duration_s": 600, "rate_hz": 20},
        "grid": {"track.heading_deg": list(range(0, 360, 30)), "mast.height_m": [20, 22, 24, 26, 28]}}


def _until(predicate, limit_s: float, what: str):
    """Poll ``predicate`` until it returns a true value (the limit fails the test)."""
    deadline = time.monotonic() + limit_s
    while True:
        value = predicate()
        if value:
            return value
        assert time.monotonic() < deadline, what
        time.sleep(0.05)


def _descendants(pid: int) -> set[int]:
    out, todo = set(), [pid]
    while todo:
        kids = child_pids(todo.pop()) - out
        out |= kids
        todo.extend(kids)
    return out


def _running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _start(env: dict[str, str], log=subprocess.DEVNULL) -> tuple[subprocess.Popen, str]:
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-c", f"from server.main import serve; serve('127.0.0.1', {port})"],
                            cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO), **env},
                            stdout=subprocess.DEVNULL, stderr=log, preexec_fn=ctrl_c_as_in_a_terminal)
    url = f"http://127.0.0.1:{port}"

    def up():
        assert proc.poll() is None, "the server exited"
        try:
            return httpx.get(url + "/health", timeout=1).status_code == 200
        except httpx.TransportError:
            return False
    _until(up, 60, "the server did not start")
    return proc, url


def _big_solve(n: int) -> dict:
    return {**PAPER_SOLVE, "ship": {**PAPER_SOLVE["ship"], "roll_deg": [float(i % 30) for i in range(n)]}}


#: Seconds from the signal until the last child process is gone (the goals; after SIGKILL
#: nothing of the server runs, and its children notice by polling). bench/attack.py D12
#: measures the times.
LIMIT_S = {signal.SIGTERM: 10.0, signal.SIGINT: 10.0, signal.SIGKILL: 30.0}


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGKILL])
def test_every_child_process_ends_with_the_server(tmp_path, sig):
    """SIGTERM and SIGINT stop every child (the worker pool's process, its resource
    tracker, the sweep's dask worker) within 10 s, and start none while stopping (the
    cluster's nannies must not replace the workers that the sweep's stop kills); after
    SIGKILL (nothing of the server runs) the children notice that their parent is gone
    and exit by themselves within 30 s."""
    log = (tmp_path / "server.log").open("wb")
    proc, url = _start({"TACAN_SWEEP_DIR": str(tmp_path / "sweeps"), "TACAN_SWEEP_WORKERS": "1"}, log)
    children: set[int] = set()
    try:
        assert httpx.post(url + "/solve", json=_big_solve(3000), timeout=60).status_code == 200   # the pool
        sid = httpx.post(url + "/sweeps", json=SLOW, timeout=60).json()["id"]                     # dask
        _until(lambda: httpx.get(f"{url}/sweeps/{sid}").json()["runs_done"] > 0, 120, "the sweep did not run")
        children = _descendants(proc.pid)
        assert len(children) >= 3, children        # a pool worker, its resource tracker, a dask worker
        proc.send_signal(sig)
        t0 = time.monotonic()
        started: set[int] = set()

        def all_gone() -> bool:
            if proc.poll() is None:
                started.update(_descendants(proc.pid) - children)
            return proc.poll() is not None and not any(_running(p) for p in children | started)
        _until(all_gone, LIMIT_S[sig], f"after {LIMIT_S[sig]} s: server running {proc.poll() is None}, children "
                                       f"running {[p for p in children | started if _running(p)]}")
        elapsed_s = time.monotonic() - t0
        if sig != signal.SIGKILL:
            assert not started, f"processes started while stopping: {started}"
            assert b"Restarting worker" not in (tmp_path / "server.log").read_bytes()
        assert elapsed_s <= LIMIT_S[sig]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for p in children:                         # only what this test started
            if _running(p):
                os.kill(p, signal.SIGKILL)
        log.close()


def test_temporary_files_of_dead_servers_are_removed_at_start(tmp_path, monkeypatch):
    """A file of a server that no longer runs is removed when a server starts; one of a
    server that still runs is kept."""
    from server import app as app_module
    from server.service import workers

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()                                    # a process id that no longer runs
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    dead = tmp_path / f"{workers.TEMP_PREFIX}{gone.pid}-abc.json"
    live = tmp_path / f"{workers.TEMP_PREFIX}{os.getpid()}-def.json"
    other = tmp_path / "tacan-other.json"
    for f in (dead, live, other):
        f.write_bytes(b"{}")
    app_module.create_app()
    assert not dead.exists() and live.exists() and other.exists()


def test_a_large_solve_leaves_no_file_name_while_it_is_sent(tmp_path, monkeypatch):
    """The worker's file is unlinked as soon as the server opens it: a server killed while
    sending a large answer leaves nothing behind."""
    from server.service import workers
    from server.service.responses import TemporaryFileResponse

    path = tmp_path / f"{workers.TEMP_PREFIX}{os.getpid()}-x.json"
    path.write_bytes(b'{"a": 1}' * 30_000)
    response = TemporaryFileResponse(str(path), media_type="application/json")
    assert not path.exists()
    assert response.headers["content-length"] == str(8 * 30_000)


def test_a_worker_exits_when_its_parent_is_gone():
    """The pool's initializer watches the parent: a worker whose parent has died exits
    by itself (here the 'parent' is a process id that has already ended)."""
    from server.service import workers

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    code = ("import time, sys; from server import workers; workers._watch_parent(%d); "
            "time.sleep(60); sys.exit(3)" % gone.pid)
    child = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)})
    try:
        assert child.wait(timeout=30) == 0        # os._exit(0) by the watcher, not the sleep's exit 3
    finally:
        if child.poll() is None:
            child.kill()
    assert workers.PARENT_POLL_S <= 1.0
