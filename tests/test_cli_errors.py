"""What a user of the ``tacan`` command meets: one line (no traceback) when something is
missing or taken, the summary on a terminal and the CSV elsewhere, titled figures.

Servers started here run in subprocesses on 127.0.0.1 and free ports; every wait is for a
state (a port answering, the process ending), bounded in time.
"""

from __future__ import annotations

import asyncio
import os
import pty
import select
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

import tacan_cli
from server_support import ctrl_c_as_in_a_terminal, free_port

ROOT = Path(__file__).resolve().parents[1]
ENV = {**{k: v for k, v in os.environ.items() if not k.startswith("TACAN_")}, "PYTHONPATH": str(ROOT)}


def _tacan(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tacan_cli", *args], cwd=ROOT, env=ENV,
                          capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)


def _busy_port() -> socket.socket:
    """A listening socket on 127.0.0.1 and a free port (the caller closes it)."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen()
    return s


def _one_line(r: subprocess.CompletedProcess) -> str:
    lines = (r.stdout + r.stderr).strip().splitlines()
    assert len(lines) == 1, r.stdout + r.stderr
    return lines[0]


# ---------------------------------------------------------------- a missing extra
def test_sweep_plot_without_matplotlib_names_the_extra(tmp_path):
    code = ("import sys; sys.modules['matplotlib'] = None; import tacan_cli; "
            f"sys.exit(tacan_cli.main(['sweep', 'plot', {str(tmp_path)!r}]))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=ENV, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2
    line = _one_line(r)
    assert line.startswith("tacan sweep plot: ") and "'plot' extra" in line and "scripts/setup plot" in line


# ---------------------------------------------------------------- busy ports
def test_serve_with_the_api_port_busy_is_one_line_before_anything_starts():
    with _busy_port() as busy:
        port = busy.getsockname()[1]
        r = _tacan("serve", "--port", str(port), "--viewer-port", str(free_port()), timeout=60)
    assert r.returncode == 2
    line = _one_line(r)                                  # no viser banner, no uvicorn log
    assert line.startswith("tacan serve: API port ") and f" {port} " in line
    assert "--port" in line and "TACAN_PORT" in line


def test_serve_with_the_viewer_port_busy_is_one_line_before_viser_starts():
    with _busy_port() as busy:
        port = busy.getsockname()[1]
        r = _tacan("serve", "--port", str(free_port()), "--viewer-port", str(port), timeout=60)
    assert r.returncode == 2
    line = _one_line(r)
    assert line.startswith("tacan serve: viewer port ") and f" {port} " in line
    assert "--viewer-port" in line and "TACAN_VIEWER_PORT" in line


def test_view_with_its_port_busy_is_one_line_before_viser_starts():
    with _busy_port() as busy:
        port = busy.getsockname()[1]
        r = _tacan("view", "--viewer-port", str(port), timeout=60)
    assert r.returncode == 2
    line = _one_line(r)
    assert line.startswith("tacan view: viewer port ") and "TACAN_VIEWER_PORT" in line


def test_the_api_port_variable_is_probed_too(monkeypatch):
    with _busy_port() as busy:
        port = busy.getsockname()[1]
        r = subprocess.run([sys.executable, "-m", "tacan_cli", "serve", "--no-viewer"], cwd=ROOT,
                           env={**ENV, "TACAN_PORT": str(port)}, capture_output=True, text=True,
                           timeout=60)
    assert r.returncode == 2 and f"API port {port} " in _one_line(r)


# ---------------------------------------------------------------- Ctrl-C
def _wait_for(url: str, proc: subprocess.Popen, seconds: float = 60) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()[0]
        try:
            if httpx.get(url, timeout=1).status_code == 200:
                return
        except httpx.TransportError:
            pass
        time.sleep(0.1)
    raise AssertionError(f"{url} did not answer within {seconds} s")


def test_ctrl_c_stops_serve_quietly_with_a_tab_connected():
    """A tab (a websocket client) connected, then SIGINT: exit 0, and no warning or
    traceback on the console; the log says how to get into the viewer (docs/viewer.md)."""
    import viser
    import websockets

    api, view = free_port(), free_port()
    proc = subprocess.Popen([sys.executable, "-m", "tacan_cli", "serve", "--port", str(api),
                             "--viewer-port", str(view)], cwd=ROOT, env=ENV, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True,
                            preexec_fn=ctrl_c_as_in_a_terminal)
    try:
        _wait_for(f"http://127.0.0.1:{api}/health", proc)

        async def tab():
            async with websockets.connect(f"ws://127.0.0.1:{view}", open_timeout=30,
                                          subprotocols=[f"viser-v{viser.__version__}"]) as ws:
                for _ in range(50):                      # the scene arriving, then Ctrl-C
                    try:
                        await asyncio.wait_for(ws.recv(), 1.0)
                    except asyncio.TimeoutError:
                        break
                proc.send_signal(signal.SIGINT)
                try:
                    while True:
                        await asyncio.wait_for(ws.recv(), 20)
                except (websockets.ConnectionClosed, asyncio.TimeoutError):
                    pass

        asyncio.run(tab())
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 0, out
    assert "Warning" not in out and "Traceback" not in out, out
    assert f"viewer on http://127.0.0.1:{view}  (loopback only, no token)" in out


# ---------------------------------------------------------------- simulate's output
_ARGS = ("simulate", "--scenario", "paper-case-1", "--duration-s", "2", "--rate-hz", "50")


def test_simulate_to_a_terminal_writes_the_summary_not_the_csv():
    primary, secondary = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "tacan_cli", *_ARGS], cwd=ROOT, env=ENV,
                            stdin=subprocess.DEVNULL, stdout=secondary, stderr=subprocess.PIPE)
    os.close(secondary)
    chunks, deadline = [], time.monotonic() + 120
    while time.monotonic() < deadline:
        ready, _, _ = select.select([primary], [], [], 1.0)
        if ready:
            try:
                data = os.read(primary, 65536)
            except OSError:                   # EIO: the other end closed
                break
            if not data:
                break
            chunks.append(data)
        elif proc.poll() is not None:
            break
    os.close(primary)
    assert proc.wait(timeout=60) == 0
    shown = b"".join(chunks).decode()
    assert "t_s," not in shown and shown.count("\n") <= 5, shown
    assert "tacan simulate: 100 samples; max pointing error" in shown
    assert "--out FILE" in shown


def test_simulate_into_a_pipe_or_out_writes_the_csv(tmp_path):
    r = _tacan(*_ARGS)
    lines = r.stdout.splitlines()
    assert r.returncode == 0 and lines[0].startswith("t_s,") and len(lines) == 101
    assert "100 samples" in r.stderr
    r = _tacan(*_ARGS, "--out", str(tmp_path / "run.csv"))
    assert r.returncode == 0 and r.stdout == ""
    assert (tmp_path / "run.csv").read_text().splitlines() == lines


def test_simulate_out_into_a_missing_directory_is_one_line(tmp_path):
    r = _tacan(*_ARGS, "--out", str(tmp_path / "no" / "run.csv"))
    assert r.returncode == 2
    assert _one_line(r).startswith("tacan simulate: --out: cannot write ")


def test_simulate_figures_are_titled_with_scenario_vessel_and_platform(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    titles = {}
    monkeypatch.setattr(Figure, "savefig", lambda fig, path, **k: titles.__setitem__(
        Path(path).name, fig._suptitle.get_text() if fig._suptitle else ""))
    assert tacan_cli.main(["simulate", "--scenario", "frigate-ss5", "--vessel", "s175",
                           "--platform", "heavy-tacan", "--duration-s", "2", "--rate-hz", "20",
                           "--out", str(tmp_path / "run.csv"), "--plots", str(tmp_path)]) == 0
    assert titles == {
        "motion.png": "Ship motion: scenario frigate-ss5, vessel s175, platform heavy-tacan",
        "gimbal.png": "Gimbal angles: scenario frigate-ss5, vessel s175, platform heavy-tacan",
        "pointing-error.png": "Pointing error: scenario frigate-ss5, vessel s175, platform heavy-tacan"}
    titles.clear()
    assert tacan_cli.main(["simulate", "--scenario", "paper-case-1", "--duration-s", "1",
                           "--out", str(tmp_path / "run.csv"), "--plots", str(tmp_path)]) == 0
    assert titles["motion.png"] == "Ship motion: scenario paper-case-1, vessel harmonic motion, platform ideal"
