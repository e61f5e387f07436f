"""Helpers shared by the server tests: clients, reference computations, a live uvicorn."""

from __future__ import annotations

import contextlib
import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any, Iterator

import httpx
import numpy as np

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from fastapi.testclient import TestClient

import tacan_core as core
from server.wire import simulate as simulate_wire
from server.app import create_app
from server.service.settings import Settings
from server.service.sweep_manager import SweepSettings

REPO = Path(__file__).resolve().parents[1]
ATOL_DEG = 1e-9

PAPER_SOLVE = {
    "mast": {"offset_m": 50, "bearing_deg": 60, "height_m": 30},
    "ship": {"position_m": [200, 100, -2], "heading_deg": 30, "roll_deg": 10, "pitch_deg": 3, "yaw_deg": 2},
    "target_m": [1000, 500, -150],
}


def client(**settings: Any) -> TestClient:
    """An httpx-based client on a fresh ASGI app with the given settings (its /sweeps in a
    temporary directory, one local worker)."""
    sweeps = SweepSettings(directory=tempfile.mkdtemp(prefix="tacan-test-sweeps-"), workers=1)
    return TestClient(create_app(Settings(**settings), sweeps), raise_server_exceptions=False)


def core_solve(body: dict[str, Any]) -> core.Solution:
    """tacan_core's own solution of a /solve body (degrees converted here, independently)."""
    m, s = body["mast"], body["ship"]
    mast = core.Mast(m["offset_m"], math.radians(m["bearing_deg"]), m["height_m"])
    ship = core.ShipState(
        position=np.asarray(s["position_m"], dtype=float),
        **{k: np.radians(np.asarray(s.get(f"{k}_deg", 0.0), dtype=float)) for k in ("heading", "roll", "pitch", "yaw")},
    )
    return core.solve(mast, ship, np.asarray(body["target_m"], dtype=float), lever_arm=body.get("lever_arm", True),
                      model=body.get("model", "exact"))


def parameters_and_inputs(body: dict[str, Any]) -> tuple[simulate_wire.SimulationParameters, dict[str, Any]]:
    """A ``/simulate`` body through the service's own steps: its parameters after the
    preset and the overrides (``simulate_wire.resolve_parameters``), and the keyword arguments of
    ``tacan_core.simulate`` they give (``simulate_wire.simulation_inputs``)."""
    params = simulate_wire.resolve_parameters(simulate_wire.SimulateRequest.model_validate(body))
    return params, simulate_wire.simulation_inputs(params)


def assert_deg(wire: Any, radians: Any) -> None:
    """Wire degrees equal tacan_core radians to ATOL_DEG."""
    np.testing.assert_allclose(np.asarray(wire, dtype=float), np.degrees(np.asarray(radians)), rtol=0, atol=ATOL_DEG)


def documented_columns() -> list[str]:
    """The /simulate column names, in order, from the table under "Columns, in this order"
    in docs/api.md: the pinned contract that the tests hold the server to."""
    import re
    text = (REPO / "docs" / "api.md").read_text(encoding="utf-8")
    table = text.split("Columns, in this order", 1)[1].split("\n\n", 1)[1].split("\n\n", 1)[0]
    names: list[str] = []
    for row in table.splitlines()[2:]:
        names += re.findall(r"`([a-z_]+)`", row.split("|")[1])
    return names


def ctrl_c_as_in_a_terminal() -> None:
    """``preexec_fn`` for a child that a test stops with SIGINT, as Ctrl-C in a terminal
    would: SIGINT at its default disposition. A shell runs a background job (``cmd &``
    without job control, as ``nohup`` and many CI runners do) with SIGINT ignored, a child
    inherits that, and Python then installs no KeyboardInterrupt handler: ``tacan view``
    would never see the signal (found when CI ran that way: the viewer's stack showed
    its main thread still sleeping 120 s after the SIGINT)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def child_pids(pid: int) -> set[int]:
    """The processes whose parent is ``pid`` (read from /proc; those gone meanwhile skipped)."""
    out = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.add(int(entry.name))
            except (OSError, IndexError, ValueError):
                pass
    return out


@contextlib.contextmanager
def live_server(env: dict[str, str] | None = None, argv: list[str] | None = None) -> Iterator[str]:
    """A real uvicorn process on 127.0.0.1 and a free port; yields its base URL."""
    port = free_port()
    cmd = argv or [sys.executable, "-m", "uvicorn", "server.app:app", "--host", "127.0.0.1", "--port", str(port),
                   "--workers", "1", "--log-level", "warning"]
    cmd = [c.replace("{port}", str(port)) for c in cmd]
    proc = subprocess.Popen(cmd, cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO), **(env or {})},
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 30
        while True:
            if proc.poll() is not None:
                raise RuntimeError(f"server exited: {proc.stdout.read().decode(errors='replace')}")
            try:
                if httpx.get(url + "/health", timeout=1).status_code == 200:
                    break
            except httpx.TransportError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError("server did not start within 30 s")
            time.sleep(0.1)
        yield url
    finally:
        # The server runs in its own process group, with its worker processes: end them all,
        # so that no orphaned worker outlives the test.
        _signal_group(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        _signal_group(proc.pid, signal.SIGKILL)


def _signal_group(pgid: int, sig: int) -> None:
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass
