"""``/sweeps`` against the app (in process and behind a real uvicorn): token, 202 and
progress, CSV and Parquet results, limits, cancel, and a restart that keeps the sweeps."""

from __future__ import annotations

import concurrent.futures
import contextlib
import csv
import errno
import io
import json
import os
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import httpx
import pyarrow.parquet as pq
import pytest

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient

from server.app import create_app
from server.service.settings import Settings
from server.service.sweep_manager import PARQUET, SweepSettings
from server.wire import sweeps as sweeps_module
from server.wire.sweeps import sweep
from tacan_core.study import sweep as engine

from server_support import REPO, child_pids, free_port

distributed = pytest.importorskip("distributed")

TOKEN = "s3cret"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
SPEC = {"name": "api", "block_runs": 2,
        "base": {"scenario": "frigate-ss5", "duration_s": 20, "rate_hz": 10},
        "grid": {"mast.height_m": [20, 30], "track.heading_deg": [0, 90, 180]}}
#: Long enough to be caught running (about 0.02 s a run on a quiet core, 60 runs).
SLOW = {"name": "slow", "block_runs": 4,
        "base": {"scenario": "paper-case-1", "duration_s": 600, "rate_hz": 20},
        "grid": {"track.heading_deg": list(range(0, 360, 30)), "mast.height_m": [20, 22, 24, 26, 28]}}


@pytest.fixture(scope="module")
def dask_client():
    with engine.dask_client(workers=2) as c:   # closed through engine.close_cluster
        yield c


@pytest.fixture
def own_client():
    """A cluster of the test's own, for a test whose DELETE of a running sweep kills the
    cluster's worker processes (their nannies start new ones, which on a loaded machine can
    take longer than the next test waits): the module's cluster is never killed."""
    with engine.dask_client(workers=2) as c:   # closed through engine.close_cluster
        yield c


def _app(directory: Path, dask_client=None, **limits):
    app = create_app(Settings(api_token=TOKEN), SweepSettings(directory=str(directory), workers=1, **limits))
    if dask_client is not None:
        app.state.sweeps.use_client(dask_client)
    return app, TestClient(app, raise_server_exceptions=False)


def _wait(get, sid: str, done, what: str, limit_s: float = 180.0) -> dict:
    """Poll the sweep's status until ``done(status)`` (the limit is a failsafe only)."""
    deadline = time.monotonic() + limit_s
    while True:
        st = get(f"/sweeps/{sid}", headers=AUTH).json()
        if done(st):
            return st
        assert st["status"] != "failed", st
        assert time.monotonic() < deadline, f"{what}: {st}"
        time.sleep(0.02)


def test_every_sweep_route_needs_the_token(tmp_path):
    app, c = _app(tmp_path)
    for method, path in [("POST", "/sweeps"), ("GET", "/sweeps"), ("GET", "/sweeps/0123456789abcdef"),
                         ("GET", "/sweeps/0123456789abcdef/results"), ("DELETE", "/sweeps/0123456789abcdef")]:
        r = c.request(method, path, json=SPEC if method == "POST" else None)
        assert r.status_code == 401, (method, path)
    assert not any(tmp_path.iterdir())


def test_post_validates_every_combination_and_names_the_field(tmp_path):
    app, c = _app(tmp_path)
    r = c.post("/sweeps", headers=AUTH, json={**SPEC, "grid": {**SPEC["grid"], "track.speed_mps": [0, -1e9]}})
    assert r.status_code == 422
    (d,) = r.json()["detail"]
    assert d["loc"] == ["body", "grid", "track.speed_mps"] and "combination 1" in d["msg"]
    r = c.post("/sweeps", headers=AUTH, json={**SPEC, "grid": {"mast.hieght_m": [1, 2]}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "grid", "mast.hieght_m"]
    r = c.post("/sweeps", headers=AUTH, json={**SPEC, "base": {**SPEC["base"], "rate_hz": "fast"}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:3] == ["body", "base", "rate_hz"]
    r = c.post("/sweeps", headers=AUTH, json={**SPEC, "grid": {"mast.height_m": []}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "grid", "mast.height_m"]
    app, c = _app(tmp_path / "small", max_runs=5)
    r = c.post("/sweeps", headers=AUTH, json=SPEC)
    assert r.status_code == 422 and "exceeds the limit of 5" in r.json()["detail"][0]["msg"]
    assert c.get("/sweeps", headers=AUTH).json()["sweeps"] == []


def test_a_sweep_runs_and_its_results_come_as_csv_and_parquet(tmp_path, dask_client):
    app, c = _app(tmp_path / "srv", dask_client)
    r = c.post("/sweeps", headers=AUTH, json=SPEC)
    assert r.status_code == 202, r.text
    sid = r.json()["id"]
    assert r.headers["location"] == f"/sweeps/{sid}" and r.json()["runs"] == 6 and r.json()["blocks"] == 3
    st = _wait(c.get, sid, lambda s: s["status"] == "done", "sweep did not finish")
    assert st["runs_done"] == 6 and st["blocks_done"] == 3 and st["error"] is None
    assert [s["id"] for s in c.get("/sweeps", headers=AUTH).json()["sweeps"]] == [sid]
    reference = sweep(SPEC, tmp_path / "ref", client=dask_client)
    r = c.get(f"/sweeps/{sid}/results", headers={**AUTH, "Accept": PARQUET})
    assert r.status_code == 200 and r.headers["content-type"] == PARQUET
    table = pq.read_table(io.BytesIO(r.content))
    assert table.equals(reference)
    assert json.loads(table.schema.metadata[b"tacan.sweep.spec"])["grid"] == SPEC["grid"]
    r = c.get(f"/sweeps/{sid}/results", headers=AUTH)
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    assert r.headers["x-tacan-sweep-status"] == "done" and r.headers["x-tacan-runs-done"] == "6"
    rows = list(csv.DictReader(io.StringIO(r.text)))
    assert list(rows[0]) == reference.column_names
    for got, want in zip(rows, reference.to_pylist()):  # CSV keeps every float exactly
        for k, v in want.items():
            if isinstance(v, float):
                assert float(got[k]) == v, k


def test_unknown_sweeps_are_404(tmp_path):
    app, c = _app(tmp_path)
    for path in ("/sweeps/0123456789abcdef", "/sweeps/../../etc", "/sweeps/0123456789abcdef/results"):
        assert c.get(path, headers=AUTH).status_code == 404, path
    assert c.delete("/sweeps/0123456789abcdef", headers=AUTH).status_code == 404


def test_limits_on_active_sweeps_and_disk_and_cancel(tmp_path, own_client):
    app, c = _app(tmp_path / "a", own_client, max_active=1)
    sid = c.post("/sweeps", headers=AUTH, json=SLOW).json()["id"]
    r = c.post("/sweeps", headers=AUTH, json=SPEC)
    assert r.status_code == 429 and "TACAN_MAX_ACTIVE_SWEEPS" in r.json()["detail"]
    st = _wait(c.get, sid, lambda s: s["status"] == "running" and s["runs_done"] > 0, "never ran")
    assert st["runs_done"] < st["runs"] and st["runs_per_s"] > 0 and st["eta_s"] > 0
    assert c.delete(f"/sweeps/{sid}", headers=AUTH).status_code == 204
    assert app.state.sweeps.current is None  # the runner let go of it
    assert c.get(f"/sweeps/{sid}", headers=AUTH).status_code == 404
    assert not (tmp_path / "a" / sid).exists()
    r = c.post("/sweeps", headers=AUTH, json=SPEC)  # room again
    assert r.status_code == 202
    _wait(c.get, r.json()["id"], lambda s: s["status"] == "done", "second sweep")
    app, c = _app(tmp_path / "a", own_client, max_disk_bytes=1000)
    r = c.post("/sweeps", headers=AUTH, json=SPEC)
    assert r.status_code == 507 and "TACAN_SWEEP_DISK_BYTES" in r.json()["detail"]
    app.state.sweeps.close()


def test_a_closed_app_resumes_its_sweep_in_the_next_one(tmp_path, dask_client):
    app, c = _app(tmp_path / "srv", dask_client)
    sid = c.post("/sweeps", headers=AUTH, json=SLOW).json()["id"]
    _wait(c.get, sid, lambda s: s["blocks_done"] >= 1, "no block")
    app.state.sweeps.close()  # what the shutdown hook does
    kept = {p.name: p.stat().st_ino for p in (tmp_path / "srv" / sid).glob("block-*.parquet")}
    assert 1 <= len(kept) < 15
    app2, c2 = _app(tmp_path / "srv", dask_client)
    assert c2.get(f"/sweeps/{sid}", headers=AUTH).json()["status"] in ("queued", "running")
    _wait(c2.get, sid, lambda s: s["status"] == "done", "not resumed")
    assert {n: (tmp_path / "srv" / sid / n).stat().st_ino for n in kept} == kept
    r = c2.get(f"/sweeps/{sid}/results", headers={**AUTH, "Accept": PARQUET})
    assert pq.read_table(io.BytesIO(r.content)).equals(sweep(SLOW, tmp_path / "ref", client=dask_client))
    app2.state.sweeps.close()


def _serve(directory: Path, port: int) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO), "TACAN_API_TOKEN": TOKEN, "TACAN_SWEEP_DIR": str(directory),
           "TACAN_SWEEP_WORKERS": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "server.app:app", "--host", "127.0.0.1", "--port",
                             str(port), "--log-level", "warning"], cwd=REPO, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while True:
        assert proc.poll() is None, "server exited"
        try:
            if httpx.get(f"http://127.0.0.1:{port}/health", timeout=1).status_code == 200:
                return proc
        except httpx.TransportError:
            pass
        assert time.monotonic() < deadline, "server did not start"
        time.sleep(0.05)


def _kill(proc: subprocess.Popen) -> None:
    os.killpg(proc.pid, signal.SIGKILL)  # the server and its local dask workers
    proc.wait()


def test_a_killed_server_restarted_knows_its_sweeps_and_finishes_them(tmp_path, dask_client):
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    proc = _serve(tmp_path, port)
    try:
        with httpx.Client(base_url=url, timeout=60) as h:
            done = h.post("/sweeps", headers=AUTH, json=SPEC).json()["id"]
            _wait(h.get, done, lambda s: s["status"] == "done", "first sweep")
            sid = h.post("/sweeps", headers=AUTH, json=SLOW).json()["id"]
            _wait(h.get, sid, lambda s: s["blocks_done"] >= 1, "no block")
        _kill(proc)
        proc = _serve(tmp_path, port)
        with httpx.Client(base_url=url, timeout=60) as h:
            listed = {s["id"]: s for s in h.get("/sweeps", headers=AUTH).json()["sweeps"]}
            assert listed[done]["status"] == "done" and listed[sid]["status"] in ("queued", "running")
            _wait(h.get, sid, lambda s: s["status"] == "done", "not resumed after the restart")
            for key, spec in ((done, SPEC), (sid, SLOW)):
                r = h.get(f"/sweeps/{key}/results", headers={**AUTH, "Accept": PARQUET})
                assert pq.read_table(io.BytesIO(r.content)).equals(
                    sweep(spec, tmp_path / f"ref-{key}", client=dask_client))
    finally:
        if proc.poll() is None:
            _kill(proc)


def test_other_methods_are_405_with_every_allowed_method(tmp_path):
    app, c = _app(tmp_path)
    for method, path, allow in [("PUT", "/sweeps", "GET, POST"), ("OPTIONS", "/sweeps", "GET, POST"),
                                ("POST", "/sweeps/0123456789abcdef", "GET, DELETE"),
                                ("DELETE", "/sweeps/0123456789abcdef/results", "GET")]:
        r = c.request(method, path, headers=AUTH)
        assert r.status_code == 405 and r.headers["allow"] == allow, (method, path, r.headers)


# ------------------------------------------------------------------ hardening: limits, cancel, storage
#: Runs of 10^6 samples (seconds each): a sweep of them is still running when a test looks.
LONG = {"name": "long", "block_runs": 1,
        "base": {"scenario": "paper-case-1", "duration_s": 10_000, "rate_hz": 100},
        "grid": {"track.heading_deg": list(range(0, 360, 30))}}


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def _no_tracebacks(caplog) -> None:
    bad = [r for r in caplog.records if r.exc_info or r.levelname == "CRITICAL"]
    assert not bad, [r.getMessage() for r in bad]


@contextlib.contextmanager
def _tmpfs(path: Path, options: str):
    """A tmpfs mounted at ``path`` (a real full or read-only filesystem), or a skip where
    this process may not mount one (an unprivileged container)."""
    path.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=True)


def test_delete_stops_the_runs_in_progress(tmp_path, own_client):
    """DELETE of a running sweep stops its runs, not only the pending ones: the worker
    processes that were computing one are gone when DELETE answers (dask cannot cancel a
    running task), and the cluster has its workers again for the next sweep."""
    app, c = _app(tmp_path, own_client)
    sid = c.post("/sweeps", headers=AUTH, json=LONG).json()["id"]
    _wait(c.get, sid, lambda s: s["status"] == "running", "never ran")
    deadline = time.monotonic() + 120
    while not any(own_client.processing().values()):  # a run is executing on a worker
        assert time.monotonic() < deadline, "no task reached a worker"
        time.sleep(0.02)
    pids = own_client.run(os.getpid)
    busy = [pids[a] for a, keys in own_client.processing().items() if keys]
    assert c.delete(f"/sweeps/{sid}", headers=AUTH).status_code == 204
    assert busy and not any(_alive(p) for p in busy), (busy, [_alive(p) for p in busy])
    assert app.state.sweeps.current is None
    own_client.wait_for_workers(2, timeout=120)
    assert own_client.submit(sum, [1, 2], pure=False).result(timeout=120) == 3
    app.state.sweeps.close()


def _cpu_ticks(pid: int) -> int:
    """User + system time of a process [clock ticks] (0 once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0
    return int(fields[11]) + int(fields[12])


def test_delete_over_http_stops_the_runs_within_a_second(tmp_path):
    """Behind a real uvicorn (the server's own cluster of 2 workers, warmed by a first
    sweep): the worker processes computing the runs of a sweep are gone within 1 s of
    its DELETE being sent (killed first, then the runs cancelled in one request), and
    the sweep is gone when DELETE answers."""
    from server_support import live_server

    env = {"TACAN_API_TOKEN": TOKEN, "TACAN_SWEEP_DIR": str(tmp_path), "TACAN_SWEEP_WORKERS": "2"}
    with live_server(env) as url, httpx.Client(base_url=url, timeout=120) as c:
        port = url.rsplit(":", 1)[1].encode()
        server = next(p for p in child_pids(os.getpid()) if port in Path(f"/proc/{p}/cmdline").read_bytes())
        first = c.post("/sweeps", headers=AUTH, json=SPEC).json()["id"]
        _wait(c.get, first, lambda s: s["status"] == "done", "the first sweep did not finish")
        sid = c.post("/sweeps", headers=AUTH, json=LONG).json()["id"]
        _wait(c.get, sid, lambda s: s["status"] == "running", "never ran")
        busy: list[int] = []
        deadline = time.monotonic() + 120
        while not busy:                            # the processes computing runs: their CPU grows
            assert time.monotonic() < deadline, "no worker process computed"
            before = {p: _cpu_ticks(p) for p in child_pids(server)}
            time.sleep(0.3)
            busy = [p for p, t in before.items() if _cpu_ticks(p) - t >= 2]
        sent = time.monotonic()
        with concurrent.futures.ThreadPoolExecutor(1) as pool:
            answer = pool.submit(c.delete, f"/sweeps/{sid}", headers=AUTH)
            while any(_alive(p) for p in busy):    # a bounded poll for the processes' end
                assert time.monotonic() - sent < 1.0, f"still running 1 s after DELETE was sent: {busy}"
                time.sleep(0.01)
            assert answer.result().status_code == 204
        assert c.get(f"/sweeps/{sid}", headers=AUTH).status_code == 404


def test_concurrent_submissions_cannot_overshoot_the_active_limit(tmp_path, own_client):
    """Twelve POSTs at once with TACAN_MAX_ACTIVE_SWEEPS = 4 and nothing finishing: exactly
    4 are accepted, since a slot is taken before the spec is checked."""
    app, c = _app(tmp_path, own_client, max_active=4)
    go = threading.Barrier(12)

    def post(_):
        go.wait()
        return c.post("/sweeps", headers=AUTH, json=LONG)

    with concurrent.futures.ThreadPoolExecutor(12) as pool:
        answers = list(pool.map(post, range(12)))
    codes = sorted(r.status_code for r in answers)
    assert codes == [202] * 4 + [429] * 8, codes
    assert all("TACAN_MAX_ACTIVE_SWEEPS" in r.json()["detail"] for r in answers if r.status_code == 429)
    assert app.state.sweeps.reserved == set()
    for r in answers:
        if r.status_code == 202:
            assert c.delete(f"/sweeps/{r.json()['id']}", headers=AUTH).status_code == 204
    assert c.post("/sweeps", headers=AUTH, json=SPEC).status_code == 202  # the slots came back
    app.state.sweeps.close()


def test_a_bad_spec_gives_its_slot_back(tmp_path):
    app, c = _app(tmp_path, max_active=1)
    for _ in range(3):
        r = c.post("/sweeps", headers=AUTH, json={**SPEC, "grid": {"mast.height_m": [20, -1]}})
        assert r.status_code == 422
    assert app.state.sweeps.reserved == set() and not app.state.sweeps.queue


def test_the_check_runs_in_a_worker_process_and_is_bounded_in_time(tmp_path, monkeypatch):
    """The combinations are checked in a worker process (the server's own copy of the check
    is never called), and a check that takes longer than the limit is a 422 on grid."""
    def not_here(*a, **k):
        raise AssertionError("checked in the server process")

    monkeypatch.setattr(sweeps_module, "check_request", not_here)
    app, c = _app(tmp_path / "a", check_limit_s=0.0)
    r = c.post("/sweeps", headers=AUTH, json=SPEC)
    assert r.status_code == 422, r.text
    (d,) = r.json()["detail"]
    assert d["loc"] == ["body", "grid"] and "takes more than 0 s (1 of 6 checked)" in d["msg"], d
    assert app.state.sweeps.reserved == set()
    app, c = _app(tmp_path / "b")
    r = c.post("/sweeps", headers=AUTH, json=SPEC)
    assert r.status_code == 202, r.text
    app.state.sweeps.close()


def test_the_disk_limit_holds_during_the_sweep(tmp_path, dask_client):
    """A sweep that takes the directory over TACAN_SWEEP_DISK_BYTES fails after that block,
    naming the limit; its blocks stay, and the directory ends at most one block over."""
    spec = {**SPEC, "block_runs": 1, "grid": {"track.heading_deg": list(range(0, 360, 20))}}  # 18 blocks
    app, c = _app(tmp_path, dask_client, max_disk_bytes=60_000)
    sid = c.post("/sweeps", headers=AUTH, json=spec).json()["id"]
    deadline = time.monotonic() + 180
    while (st := c.get(f"/sweeps/{sid}", headers=AUTH).json())["status"] in ("queued", "running"):
        assert time.monotonic() < deadline, st
        time.sleep(0.02)
    assert st["status"] == "failed" and "TACAN_SWEEP_DISK_BYTES = 60000" in st["error"], st
    blocks = sorted((tmp_path / sid).glob("block-*.parquet"))
    assert 1 <= st["blocks_done"] == len(blocks) < 18
    one = max(os.stat(p).st_blocks * 512 for p in blocks)
    used = sum(os.stat(os.path.join(d, f)).st_blocks * 512 for d, _, fs in os.walk(tmp_path) for f in fs)
    assert 60_000 < used <= 60_000 + one
    assert c.get("/sweeps", headers=AUTH).json()["limits"]["disk_bytes_used"] == used
    app.state.sweeps.close()


def test_a_full_disk_mid_sweep_gives_a_failed_status_naming_it(tmp_path, dask_client, monkeypatch, caplog):
    """The disk fills while the sweep runs: its block cannot be written, and neither can its
    failed status. The status is failed with the cause (kept in memory), never running,
    and nothing logs a traceback."""
    real = engine._write_atomic
    full = threading.Event()

    def write_atomic(path, write):
        if path.name.startswith("block-"):
            full.set()
        if full.is_set():
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, write)

    app, c = _app(tmp_path, dask_client)
    monkeypatch.setattr(engine, "_write_atomic", write_atomic)
    sid = c.post("/sweeps", headers=AUTH, json=SPEC).json()["id"]
    deadline = time.monotonic() + 120
    while (st := c.get(f"/sweeps/{sid}", headers=AUTH).json())["status"] in ("queued", "running"):
        assert time.monotonic() < deadline, st
        time.sleep(0.02)
    assert st["status"] == "failed" and "No space left on device" in st["error"] and "block-" in st["error"], st
    assert json.loads((tmp_path / sid / "_status.json").read_text())["status"] == "running"  # the disk is full
    assert c.get(f"/sweeps/{sid}/results", headers=AUTH).status_code == 200
    assert [s["status"] for s in c.get("/sweeps", headers=AUTH).json()["sweeps"]] == ["failed"]
    _no_tracebacks(caplog)
    app.state.sweeps.close()


def test_a_really_full_disk_mid_sweep(tmp_path, dask_client, caplog):
    """The same on a real 160 kB filesystem that fills up during the sweep."""
    with _tmpfs(tmp_path / "small", "size=160k") as root:
        spec = {**SPEC, "block_runs": 1, "grid": {"track.heading_deg": list(range(0, 360, 5))}}  # 72 blocks
        app, c = _app(root, dask_client, max_disk_bytes=10**9)
        r = c.post("/sweeps", headers=AUTH, json=spec)
        assert r.status_code == 202, r.text
        sid = r.json()["id"]
        deadline = time.monotonic() + 180
        while (st := c.get(f"/sweeps/{sid}", headers=AUTH).json())["status"] in ("queued", "running"):
            assert time.monotonic() < deadline, st
            time.sleep(0.05)
        assert st["status"] == "failed" and "No space left on device" in st["error"], st
        assert 0 < st["blocks_done"] < 72
        assert c.get(f"/sweeps/{sid}/results", headers=AUTH).status_code == 200
        _no_tracebacks(caplog)
        app.state.sweeps.close()


def test_interrupted_sweeps_resume_when_the_server_starts(tmp_path, dask_client):
    """A sweep left running by a stopped server goes on as soon as the next one starts
    (the app's startup), with no request to /sweeps: its status file reaches done."""
    app, c = _app(tmp_path, dask_client)
    sid = c.post("/sweeps", headers=AUTH, json=SLOW).json()["id"]
    _wait(c.get, sid, lambda s: s["blocks_done"] >= 1, "no block")
    app.state.sweeps.close()
    status = tmp_path / sid / "_status.json"
    assert json.loads(status.read_text())["status"] == "running"
    app2, _ = _app(tmp_path, dask_client)
    with TestClient(app2) as c2:  # runs the startup
        deadline = time.monotonic() + 180
        while json.loads(status.read_text())["status"] != "done":
            assert time.monotonic() < deadline, "not resumed at startup"
            assert c2.get("/health").status_code == 200
            time.sleep(0.05)
    assert app2.state.sweeps.current is None


def test_a_sweep_directory_that_cannot_be_created(tmp_path, caplog):
    """TACAN_SWEEP_DIR under a regular file: POST is a 503 naming the directory and the
    cause; listing works (nothing to list); nothing logs a traceback."""
    (tmp_path / "file").write_text("not a directory")
    app, c = _app(tmp_path / "file" / "sweeps")
    r = c.post("/sweeps", headers=AUTH, json=SPEC)
    assert r.status_code == 503 and "Not a directory" in r.json()["detail"], r.text
    assert str(tmp_path / "file" / "sweeps") in r.json()["detail"]
    r = c.get("/sweeps", headers=AUTH)
    assert r.status_code == 200 and r.json()["sweeps"] == []
    assert c.get("/sweeps/0123456789abcdef", headers=AUTH).status_code == 404
    assert app.state.sweeps.reserved == set()
    _no_tracebacks(caplog)


def test_a_read_only_sweep_directory(tmp_path, caplog):
    """TACAN_SWEEP_DIR on a read-only filesystem: POST is a 503 naming it; nothing is left
    reserved, nothing logs a traceback."""
    with _tmpfs(tmp_path / "ro", "ro,size=64k") as root:
        app, c = _app(root)
        r = c.post("/sweeps", headers=AUTH, json=SPEC)
        assert r.status_code == 503 and "Read-only file system" in r.json()["detail"], r.text
        assert c.get("/sweeps", headers=AUTH).json()["sweeps"] == []
        assert app.state.sweeps.reserved == set()
        _no_tracebacks(caplog)


def test_the_check_limit_comes_from_the_environment():
    from server.service.settings import SettingsError

    s = Settings.from_env({"TACAN_SWEEP_CHECK_S": "3"})
    assert s.sweep_check_s == 3 and SweepSettings.from_settings(s).check_limit_s == 3.0
    assert SweepSettings.from_settings(Settings.from_env({})).check_limit_s == 10.0
    with pytest.raises(SettingsError, match="TACAN_SWEEP_CHECK_S"):
        Settings.from_env({"TACAN_SWEEP_CHECK_S": "0"})
