"""Design sweeps: spec validation, rows equal to direct simulations bit for bit, a
worker killed on a real distributed.LocalCluster, a CLI killed and resumed."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import tacan_core as core
from server.wire.sweeps import check_request, run_request, sweep, sweep_columns
from tacan_core.study import sweep as engine
from tacan_core.study.sweep import SweepSpecError

distributed = pytest.importorskip("distributed")

REPO = Path(__file__).resolve().parents[1]

SMALL = {"name": "small", "block_runs": 3,
         "base": {"scenario": "frigate-ss5", "duration_s": 20, "rate_hz": 10},
         "grid": {"mast.height_m": [20, 30.5], "track.heading_deg": [0, 45, 90, 135, 180],
                  "compensation.lever_arm": [True, False]}}


def _no_cluster_under_mutmut() -> None:
    """Skip in a mutmut mutant run: a dask cluster started in the process mutmut forks
    for each mutant deadlocks (a lock held by another thread at the fork; seen as workers
    asleep on a futex, which mutmut's CPU-time limit never stops). The sweep functions
    these tests reach are tested without a cluster where they can be."""
    if "__mutmut_" in os.environ.get("MUTANT_UNDER_TEST", ""):
        pytest.skip("no dask cluster in a forked mutmut run")


@pytest.fixture(scope="module")
def client():
    """A real LocalCluster: 2 worker processes, one thread each."""
    _no_cluster_under_mutmut()
    with engine.local_cluster(2) as cluster, distributed.Client(cluster) as c:
        yield c


def _direct(height_m: float, heading_deg: float, lever_arm: bool, duration=20.0, rate=10.0) -> dict[str, float]:
    """The same run through tacan_core alone: the preset with its fields replaced (radians here)."""
    sc = core.SCENARIOS["frigate-ss5"]
    sc = dataclasses.replace(sc, mast=dataclasses.replace(sc.mast, height=height_m),
                             track=dataclasses.replace(sc.track, heading=math.radians(heading_deg)),
                             lever_arm=lever_arm, duration=duration, rate=rate)
    s = sc.run().summary
    out = {"max_pointing_error_deg": math.degrees(s.max_pointing_error),
           "rms_pointing_error_deg": math.degrees(s.rms_pointing_error)}
    for axis in ("alpha", "gamma", "beta"):
        out[f"peak_rate_deg_s.{axis}"] = math.degrees(s.peak_rate[axis])
        out[f"peak_acceleration_deg_s2.{axis}"] = math.degrees(s.peak_acceleration[axis])
    return out


# ------------------------------------------------------------------ the spec
def test_combinations_are_the_product_in_order():
    spec = engine.parse_spec(SMALL)
    assert spec.runs == 2 * 5 * 2 and spec.blocks == 7
    import itertools
    expected = list(itertools.product(*SMALL["grid"].values()))
    assert [tuple(v.values()) for v in spec.iter_values()] == expected
    assert [tuple(spec.values(i).values()) for i in range(spec.runs)] == expected
    req = spec.request(7)  # (20, 135, False)
    assert req["mast"] == {"height_m": 20} and req["track"] == {"heading_deg": 135}
    assert req["compensation"] == {"lever_arm": False} and req["scenario"] == "frigate-ss5"
    assert spec.base == SMALL["base"]  # never mutated


def _check(spec_obj):
    spec = engine.parse_spec(spec_obj)
    engine.check_spec(spec, check_request)


@pytest.mark.parametrize("grid, field, combination, reason", [
    ({"mast.heigth_m": [20, 30]}, 'grid["mast.heigth_m"]', 0, "Extra inputs are not permitted"),
    ({"track.speed_mps": [0, 5], "mast.height_m": [20, -1]}, 'grid["mast.height_m"]', 1, "greater than or equal to 0"),
    ({"motion.roll.period_s": [9, 0]}, 'grid["motion.roll.period_s"]', 1, "greater than 0"),
    ({"model": ["exact", "printed"]}, 'grid["model"]', 1, "'exact' or 'paper'"),
    ({"scenario": ["paper-case-2", "no-such-ship"]}, 'grid["scenario"]', 1, "unknown scenario"),
    # each value is fine alone; one pair is too long (2e6 samples is the default limit)
    ({"duration_s": [10, 100_000], "rate_hz": [1, 100]}, 'grid["duration_s"]', 3, "exceeds the limit"),
    # a whole object as a value: the error is inside it
    ({"motion.roll": [{"amplitude_deg": 5, "period_s": 8}, {"amplitude_deg": 5, "phase": 1}]},
     'grid["motion.roll"]', 1, "motion.roll.phase: Extra inputs are not permitted"),
])
def test_a_bad_value_names_its_path_and_the_first_offending_combination(grid, field, combination, reason):
    with pytest.raises(SweepSpecError) as err:
        _check({"base": {"scenario": "paper-case-1", "duration_s": 10, "rate_hz": 10}, "grid": grid})
    e = err.value
    assert e.field == field and e.combination == combination, str(e)
    assert reason in e.reason, str(e)
    spec = engine.parse_spec({"grid": grid})
    assert e.values == spec.values(combination)
    assert f"combination {combination}" in str(e)


def test_a_bad_base_field_is_named_in_base():
    with pytest.raises(SweepSpecError) as err:
        _check({"base": {"scenario": "frigate-ss5", "duration_s": -1}, "grid": {"mast.height_m": [20]}})
    assert err.value.field == "base.duration_s" and err.value.combination == 0


@pytest.mark.parametrize("obj, field, reason", [
    ({"base": {}, "grid": {"mast.height_m": []}}, 'grid["mast.height_m"]', "non-empty list"),
    ({"base": {}, "grid": {"mast.height_m": 20}}, 'grid["mast.height_m"]', "non-empty list"),
    ({"base": {}, "grid": {"mast..height_m": [1]}}, 'grid["mast..height_m"]', "dotted field path"),
    ({"base": {}, "grid": {"mast": [{"height_m": 1}], "mast.height_m": [2]}}, 'grid["mast.height_m"]', "overlaps"),
    ({"base": {}, "grid": {"mast.height_m": [20, 20.0]}}, 'grid["mast.height_m"][1]', "repeats"),
    ({"base": {}, "grid": {"x": [math.nan]}}, 'grid["x"][0]', "finite"),
    ({"base": {}, "grid": {}, "seeds": 3}, "seeds", "unknown key"),
    ({"base": [], "grid": {}}, "base", "must be an object"),
    ({"base": {}, "grid": {}, "block_runs": 0}, "block_runs", "[1, 1000000]"),
])
def test_structural_errors_name_the_key(obj, field, reason):
    with pytest.raises(SweepSpecError) as err:
        engine.parse_spec(obj)
    assert err.value.field == field and reason in err.value.reason, str(err.value)
    assert err.value.combination is None


def test_a_path_through_a_non_object_is_refused():
    with pytest.raises(SweepSpecError) as err:
        _check({"base": {"scenario": "frigate-ss5", "mast": 5}, "grid": {"mast.height_m": [20]}})
    assert err.value.field == 'grid["mast.height_m"]' and "not an object" in err.value.reason


def test_too_many_runs_and_files(tmp_path):
    with pytest.raises(SweepSpecError, match=r"12 runs = 3 \(a\) x 4 \(b\) exceeds the limit of 10"):
        engine.parse_spec({"grid": {"a": [1, 2, 3], "b": [1, 2, 3, 4]}}, max_runs=10)
    bad = tmp_path / "s.toml"
    bad.write_text("[base\n")
    with pytest.raises(SweepSpecError, match="not valid TOML") as err:
        engine.load_spec(bad)
    assert err.value.field == "spec"
    with pytest.raises(SweepSpecError) as err:
        engine.load_spec(tmp_path / "missing.toml")
    assert err.value.field == "spec" and err.value.reason.startswith("cannot read ")
    assert "No such file" in err.value.reason
    js = tmp_path / "s.json"
    js.write_text(json.dumps(SMALL))
    toml = tmp_path / "small.toml"
    toml.write_text('name = "small"\nblock_runs = 3\n[base]\nscenario = "frigate-ss5"\nduration_s = 20\n'
                    'rate_hz = 10\n[grid]\n"mast.height_m" = [20, 30.5]\n"track.heading_deg" = [0, 45, 90, 135, 180]\n'
                    '"compensation.lever_arm" = [true, false]\n')
    assert engine.load_spec(js) == engine.load_spec(toml) == engine.parse_spec(SMALL)
    assert engine.load_spec(js).digest == engine.load_spec(toml).digest


def test_a_spec_is_read_as_utf_8_whatever_the_locale(tmp_path):
    """A spec file is UTF-8 (TOML's encoding, and JSON's), not the locale's: a spec with a
    degree sign in a comment loads in an interpreter whose locale is ASCII (C locale, no
    UTF-8 mode), as it would on a Windows machine set to cp1252."""
    toml = tmp_path / "degrees.toml"
    toml.write_text("# heading 0° to 180°, 30° steps\nname = \"degrees\"\n[base]\nscenario = \"frigate-ss5\"\n"
                    "[grid]\n\"track.heading_deg\" = [0, 30]\n", encoding="utf-8")
    code = ("import locale, sys; from tacan_core.study.sweep import load_spec; "
            "print(locale.getpreferredencoding(False), load_spec(sys.argv[1]).runs)")
    env = {**os.environ, "LC_ALL": "C", "LANG": "C", "PYTHONUTF8": "0", "PYTHONCOERCECLOCALE": "0",
           "PYTHONPATH": str(REPO)}
    out = subprocess.run([sys.executable, "-c", code, str(toml)], env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    encoding, runs = out.stdout.split()
    assert encoding != "UTF-8" and runs == "2"


def test_nothing_runs_when_the_spec_is_bad(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(SweepSpecError):
        sweep({"base": {"scenario": "frigate-ss5"}, "grid": {"mast.height_m": [20, -5]}}, out, workers=1)
    assert not out.exists()


# ------------------------------------------------------------------ running
def test_rows_equal_direct_simulations_bit_for_bit_serial_and_parallel(client, tmp_path):
    one = sweep(SMALL, tmp_path / "serial", workers=1)
    two = sweep(SMALL, tmp_path / "two", client=client)
    assert one.equals(two) and one.num_rows == 20
    rows = two.to_pylist()
    for i, row in enumerate(rows):
        assert row["run"] == i
        expected = _direct(row["mast.height_m"], row["track.heading_deg"], row["compensation.lever_arm"])
        got = {k: row[k] for k in expected}
        assert got == expected, i  # exact float equality: the same bits
        assert row["samples"] == 200 and row["error"] is None
    # the files: one per block, the spec's digest and the version in each one's metadata
    files = sorted((tmp_path / "two").glob("block-*.parquet"))
    assert len(files) == 7
    meta = pq.read_schema(files[-1]).metadata
    assert meta[b"tacan.sweep.digest"].decode() == engine.parse_spec(SMALL).digest
    assert b"tacan.sweep.spec" not in meta  # the spec is stored once, in _spec.json
    assert json.loads((tmp_path / "two" / "_spec.json").read_text()) == engine.parse_spec(SMALL).as_dict()
    assert meta[b"tacan.version"].decode() == core.__version__
    assert pq.read_table(files[-1]).num_rows == 2  # 20 = 6 x 3 + 2
    # grid columns keep one type across blocks (mast.height_m mixes int and float values)
    assert str(two.schema.field("mast.height_m").type) == "double"
    assert str(two.schema.field("compensation.lever_arm").type) == "bool"


def test_a_worker_killed_during_the_sweep(tmp_path):
    _no_cluster_under_mutmut()
    spec = engine.parse_spec({**SMALL, "block_runs": 2, "name": "killed"})
    killed: dict[str, object] = {}
    with engine.dask_client(workers=2) as c:   # closed through engine.close_cluster
        pids = c.run(os.getpid)

        def on_block(block: int, runs_done: int) -> None:
            if killed:
                return
            addr, pid = sorted(pids.items())[0]
            killed.update(addr=addr, pid=pid, runs_done=runs_done)
            os.kill(pid, signal.SIGKILL)
            deadline = time.monotonic() + 60  # a failsafe, not a wait: we wait for the scheduler's state
            while addr in c.scheduler_info()["workers"]:
                assert time.monotonic() < deadline, "the scheduler never noticed the lost worker"
                time.sleep(0.01)

        table = engine.run_sweep(spec, run_request, tmp_path / "out", client=c, on_block=on_block)
    assert killed and killed["runs_done"] < spec.runs  # the worker died with runs left to do
    with pytest.raises(ProcessLookupError):
        os.kill(killed["pid"], 0)
    reference = engine.run_sweep(spec, run_request, tmp_path / "ref", workers=1)
    assert table.equals(reference) and table.num_rows == spec.runs


def test_a_stop_event_keeps_completed_blocks_and_a_rerun_finishes(client, tmp_path):
    import threading

    spec = engine.parse_spec({**SMALL, "block_runs": 2, "name": "stopped"})
    stop = threading.Event()
    first = engine.run_sweep(spec, run_request, tmp_path / "out", client=client, stop=stop,
                             on_block=lambda b, n: stop.set())
    assert 0 < first.num_rows < spec.runs
    state = engine.sweep_state(tmp_path / "out")  # what `tacan sweep` reports after a Ctrl-C
    assert state["runs_done"] == first.num_rows and state["blocks_done"] == first.num_rows // 2
    kept = {p.name: p.stat().st_ino for p in (tmp_path / "out").glob("block-*.parquet")}
    full = engine.run_sweep(spec, run_request, tmp_path / "out", client=client)
    assert {n: (tmp_path / "out" / n).stat().st_ino for n in kept} == kept  # not rewritten
    assert full.equals(engine.run_sweep(spec, run_request, tmp_path / "ref", client=client))


def test_another_spec_in_the_same_directory_is_refused(client, tmp_path):
    sweep(SMALL, tmp_path, client=client)
    other = {**SMALL, "grid": {**SMALL["grid"], "mast.height_m": [20, 31]}}
    with pytest.raises(SweepSpecError, match="holds another sweep"):
        sweep(other, tmp_path, client=client)
    sweep({**SMALL, "name": "renamed"}, tmp_path, client=client)  # the name does not change the rows
    # 20 runs in blocks of 3: six full blocks and a last one of 2 runs (not 3)
    assert engine.sweep_state(tmp_path) == {"name": "small", "runs": 20, "runs_done": 20, "blocks": 7,
                                            "blocks_done": 7}


def test_a_run_refused_by_the_kinematics_is_a_row_with_its_error(client, tmp_path):
    # the target sits on the platform centre at t = 0 for one of the runs
    base = {"mast": {"offset_m": 0, "bearing_deg": 0, "height_m": 10},
            "track": {"position_m": [0, 0, 0]}, "target": {"position_m": [0, 0, -10]},
            "duration_s": 1, "rate_hz": 10}
    t = sweep({"base": base, "grid": {"target.position_m": [[0, 0, -10], [1000, 0, -10]]}}, tmp_path,
              client=client)
    bad, good = t.to_pylist()
    assert bad["error"].startswith("target") and "1e-06" in bad["error"] and bad["max_pointing_error_deg"] is None
    assert good["error"] is None and good["max_pointing_error_deg"] < 1e-9
    assert t.schema.field("target.position_m").type == "string"  # lists are stored as canonical JSON
    assert json.loads(good["target.position_m"]) == [1000, 0, -10]


# ------------------------------------------------------------------ the CLI
def _cli(*args: str, **kw):
    return subprocess.Popen([sys.executable, str(REPO / "tacan_cli.py"), *args], cwd=REPO,
                            env={**os.environ, "PYTHONPATH": str(REPO)}, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def test_cli_killed_then_rerun_resumes_to_the_uninterrupted_table(client, tmp_path):
    spec = {"name": "resume", "block_runs": 2,
            "base": {"scenario": "paper-case-1", "duration_s": 200, "rate_hz": 50},
            "grid": {"track.heading_deg": [0, 60, 120, 180], "mast.height_m": [20, 30]}}
    path = tmp_path / "resume.json"
    path.write_text(json.dumps(spec))
    out = tmp_path / "out"
    proc = _cli("sweep", str(path), "--out", str(out), "--workers", "1", start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not list(out.glob("block-*.parquet")):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no block within 120 s"
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGSTOP)  # freeze the client and its workers at this state
        kept = {p.name: p.stat().st_ino for p in out.glob("block-*.parquet")}
        os.killpg(proc.pid, signal.SIGKILL)  # kill -9 of the client (and its local workers)
    finally:
        proc.wait()
        proc.communicate()
    assert 1 <= len(kept) < 4
    again = _cli("sweep", str(path), "--out", str(out), "--workers", "1")
    stdout, stderr = again.communicate(timeout=300)
    assert again.returncode == 0, stderr
    assert "8 runs in" in stdout and "runs/s" in stderr and "left" in stderr and "8/8 runs" in stderr
    assert {n: (out / n).stat().st_ino for n in kept} == kept  # the kept blocks were not redone
    resumed = engine.read_results(out)
    reference = sweep(spec, tmp_path / "ref", client=client)
    assert resumed.equals(reference) and resumed.num_rows == 8


def test_cli_reports_a_bad_spec_and_plots(client, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[base]\nscenario = "frigate-ss5"\n[grid]\n"mast.height_m" = [20, -3]\n')
    p = _cli("sweep", str(bad), "--out", str(tmp_path / "x"))
    _, err = p.communicate(timeout=120)
    assert p.returncode == 2 and 'grid["mast.height_m"]' in err and "combination 1" in err
    assert not (tmp_path / "x").exists()
    pytest.importorskip("matplotlib")
    out = tmp_path / "res"
    sweep({**SMALL, "grid": {"track.heading_deg": [0, 90, 180], "track.speed_mps": [0, 5],
                             "mast.height_m": [20, 30]}}, out, client=client)
    p = _cli("sweep", "plot", str(out), "--figure", "peak_rate_deg_s.gamma", "--limit", "10.95",
             "--select", "mast.height_m=30")
    stdout, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    pngs = sorted(out.glob("*.png"))
    assert [x.name for x in pngs] == ["heatmap-peak_rate_deg_s_gamma-track_heading_deg-track_speed_mps.png",
                                      "polar-peak_rate_deg_s_gamma.png"]
    import matplotlib.image as mpimg
    for x in pngs:
        img = mpimg.imread(x)
        assert img.shape[0] > 300 and img.shape[1] > 300 and np.ptp(img[..., :3]) > 0.5
    p = _cli("sweep", "plot", str(out), "--x", "motion.sea_state")
    _, err = p.communicate(timeout=120)
    assert p.returncode == 2 and "not a swept path" in err


def test_cli_reports_a_spec_that_is_not_utf_8_in_one_line(tmp_path):
    """A spec in Latin-1 (a degree sign as the byte 0xB0) gets one line naming the file,
    the byte and its offset, and exit code 2, like every other malformed spec."""
    for name in ("latin1.toml", "latin1.json"):
        bad = tmp_path / name
        text = '# heading 0\u00b0 to 90\u00b0\n[base]\nscenario = "frigate-ss5"\n[grid]\n"track.heading_deg" = [0, 90]\n'
        bad.write_bytes(text.encode("latin-1"))
        p = _cli("sweep", str(bad), "--out", str(tmp_path / "x"))
        out, err = p.communicate(timeout=120)
        assert p.returncode == 2, err
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert str(bad) in err and "not UTF-8" in err and "0xb0" in err and "offset 11" in err, err
    assert not (tmp_path / "x").exists()


def test_an_irregular_sea_sweep_equals_simulate_over_rest_bit_for_bit(client, tmp_path):
    """Sea state, wave heading and seed are /simulate fields like any other: each row is
    the summary POST /simulate gives for the same body (JSON floats round-trip exactly)."""
    from server_support import client as api_client

    spec = {"name": "seas", "block_runs": 4,
            "base": {"scenario": "frigate-ss5", "duration_s": 30, "rate_hz": 10},
            "grid": {"motion.sea_state": [3, 6], "motion.wave_heading_deg": [0, 90, 180],
                     "motion.seed": [1, 2]}}
    table = sweep(spec, tmp_path, client=client)
    api = api_client()
    spec_obj = engine.parse_spec(spec)
    rows = table.to_pylist()
    for i, row in enumerate(rows):
        r = api.post("/simulate", json=spec_obj.request(i))
        assert r.status_code == 200, r.text
        want = sweep_columns(r.json()["summary"])
        assert {k: row[k] for k in want} == want, i
    by_seed = {}
    for row in rows:
        by_seed.setdefault((row["motion.sea_state"], row["motion.wave_heading_deg"]), set()).add(
            row["max_pointing_error_deg"] + row["peak_rate_deg_s.gamma"])
    assert all(len(v) == 2 for v in by_seed.values())  # the seed changes the sea
    with pytest.raises(SweepSpecError) as err:
        sweep({**spec, "grid": {**spec["grid"], "motion.sea_state": [3, 9]}}, tmp_path / "bad", client=client)
    assert err.value.field == 'grid["motion.sea_state"]' and "less than or equal to 8" in err.value.reason


def test_progress_line_counts_this_sessions_rate(monkeypatch):
    import io

    clock = [100.0]
    monkeypatch.setattr(engine.time, "monotonic", lambda: clock[0])
    out = io.StringIO()
    bar = engine.Progress(200, done=50, stream=out, every_s=0.0)  # 50 runs kept from before
    clock[0] += 10.0
    bar.update(80)  # 30 new runs in 10 s: 3 runs/s, 120 left: 40 s
    line = out.getvalue().strip()
    assert "80/200 runs (40%)" in line and "3.00 runs/s" in line and "0:00:40 left" in line, line
    assert "0:00:10 elapsed" in line and line.count("#") == int(24 * 0.4)


def test_progress_on_a_terminal_redraws_one_line_five_times_a_second(monkeypatch):
    import io

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    clock = [100.0]
    monkeypatch.setattr(engine.time, "monotonic", lambda: clock[0])
    out = Terminal()
    bar = engine.Progress(10, stream=out, every_s=100.0, label="waves")  # every_s: 0.2 s on a terminal
    bar.update(3)
    clock[0] += 0.3
    bar.update(5)
    clock[0] += 0.1
    bar.update(6)  # 0.1 s after the last draw: not drawn
    bar.close()
    text = out.getvalue()
    draws = text.split("\r")[1:]
    assert text.startswith("\r") and text.endswith("\x1b[K\n") and len(draws) == 3, repr(text)
    assert draws[0].startswith("waves [" + "#" * 7 + "." * 17 + "] 3/10 runs (30%)"), draws[0]
    assert draws[1].startswith("waves [" + "#" * 12 + "." * 12 + "] 5/10 runs (50%)"), draws[1]
    assert draws[2].startswith("waves [" + "#" * 14 + "." * 10 + "] 6/10 runs (60%)"), draws[2]


def test_progress_off_a_terminal_prints_every_few_seconds_and_at_the_close(monkeypatch):
    import io

    clock = [100.0]
    monkeypatch.setattr(engine.time, "monotonic", lambda: clock[0])
    out = io.StringIO()
    bar = engine.Progress(400, stream=out, every_s=5.0)
    bar.update(0)
    clock[0] += 3600.0
    bar.update(100)  # 100 runs in an hour; 300 left at that rate: 3 h
    clock[0] += 1.0
    bar.update(101)  # 1 s after the last line: not printed
    bar.close()      # always printed
    lines = out.getvalue().splitlines()
    assert len(lines) == 3, lines
    assert lines[1] == ("sweep [" + "#" * 6 + "." * 18 + "] 100/400 runs (25%), 0.03 runs/s, "
                        "3:00:00 left, 1:00:00 elapsed"), lines[1]
    assert lines[2].startswith("sweep [" + "#" * 6 + "." * 18 + "] 101/400 runs (25%)"), lines[2]


def test_a_worker_of_another_version_refuses_its_runs():
    """A task carries the client's version; a worker with another one raises (its rows could
    differ), naming both versions and the remedy, before running anything."""
    ran = []
    with pytest.raises(engine.VersionMismatch) as err:
        engine._run_block(ran.append, {}, [(0, {})], "0.0.0-other")
    assert str(err.value) == (f"a worker has tacan-platform {core.__version__}, the client 0.0.0-other; "
                              "install the same version on every worker")
    assert ran == []


def test_a_task_runs_each_combination_on_a_copy_of_the_base():
    """One dask task, called directly: each run sees the base with its grid values set at
    their dotted paths (objects created where missing), and the base itself is untouched."""
    base = {"scenario": "frigate-ss5", "mast": {"height_m": 20, "offset_m": 5}}
    items = [(4, {"mast.height_m": 30.5}), (5, {"track.heading_deg": 45, "motion.seed": 2})]
    rows = engine._run_block(lambda req: {"request": req}, base, items, core.__version__)
    assert rows == [
        (4, {"request": {"scenario": "frigate-ss5", "mast": {"height_m": 30.5, "offset_m": 5}}}),
        (5, {"request": {"scenario": "frigate-ss5", "mast": {"height_m": 20, "offset_m": 5},
                         "track": {"heading_deg": 45}, "motion": {"seed": 2}}}),
    ]
    assert base == {"scenario": "frigate-ss5", "mast": {"height_m": 20, "offset_m": 5}}


def test_flatten_joins_nested_keys_with_dots():
    assert engine.flatten({"max_deg": 1.5, "peak": {"alpha": 1, "gamma": {"x": 2, "y": None}}, "n": 3}) == \
        {"max_deg": 1.5, "peak.alpha": 1, "peak.gamma.x": 2, "peak.gamma.y": None, "n": 3}
    assert engine.flatten({"a": {}}) == {} and engine.flatten({"a": {"b": 1}}, "pre.") == {"pre.a.b": 1}


def test_a_block_table_keeps_the_run_and_grid_columns_and_each_output_once():
    """A block's Arrow table is ``run``, the grid columns, then each output once, in the
    order first met. An output that reuses the name of ``run`` or of a grid column (a run
    function of one's own may echo its parameters) cannot overwrite them: the table holds
    the run numbers and the swept values."""
    spec = engine.parse_spec({"name": "t", "grid": {"mast.height_m": [20.0, 30.5]}})
    rows = {0: {"run": 99, "mast.height_m": -1.0, "max_deg": 0.5},
            1: {"max_deg": 0.25, "extra": "x", "run": 98}}
    table = engine._block_table(spec, 0, rows)
    assert table.column_names == ["run", "mast.height_m", "max_deg", "extra"]
    assert table.column("run").to_pylist() == [0, 1]
    assert table.column("mast.height_m").to_pylist() == [20.0, 30.5]
    assert table.column("max_deg").to_pylist() == [0.5, 0.25]
    assert table.column("extra").to_pylist() == [None, "x"]


def test_a_blank_spec_name_is_refused_with_its_reason():
    for name in ("", "   ", 3):
        with pytest.raises(SweepSpecError) as err:
            engine.parse_spec({**SMALL, "name": name})
        assert (err.value.field, err.value.reason) == ("name", "must be a non-empty string")


def test_a_spec_value_that_is_not_json_data_is_refused_and_null_is_kept(tmp_path):
    """A spec is JSON data so that it has one canonical form (its digest decides resumes):
    a TOML date in the base or the grid is refused, naming where it is and its type, while
    JSON's null is data like any other and is kept as None."""
    toml = tmp_path / "dated.toml"
    toml.write_text('[base]\nscenario = "frigate-ss5"\n[base.log]\nstart = 1979-05-27\n'
                    '[grid]\n"mast.height_m" = [20]\n', encoding="utf-8")
    with pytest.raises(SweepSpecError) as err:
        engine.load_spec(toml)
    assert (err.value.field, err.value.reason) == (
        "base.log.start", "must be JSON data (number, string, bool, list, object), got date")
    toml.write_text('[base]\nscenario = "frigate-ss5"\n[grid]\n"x" = [1979-05-27T07:32:00Z]\n', encoding="utf-8")
    with pytest.raises(SweepSpecError) as err:
        engine.load_spec(toml)
    assert (err.value.field, err.value.reason) == (
        'grid["x"][0]', "must be JSON data (number, string, bool, list, object), got datetime")
    spec = engine.parse_spec({"base": {"target": None, "mast": {"height_m": None}}, "grid": {"x": [None, 1]}})
    assert spec.base == {"target": None, "mast": {"height_m": None}} and spec.grid == {"x": [None, 1]}
    assert spec.request(0) == {"target": None, "mast": {"height_m": None}, "x": None}


def _fail_run(request):
    raise AssertionError(f"a run was started for {request}")


def test_a_sweep_whose_blocks_are_all_on_disk_is_read_back_without_running(tmp_path):
    """Running a sweep again on a directory that holds all its blocks (a finished sweep, or
    one resumed after its last block was written) runs nothing and connects to nothing:
    the table comes from the files. Each block file carries the spec's digest and the
    package version in its schema metadata, and the table read back the spec (as
    ``SweepSpec.as_dict``) too, as ``read_results`` documents; the table has no block index."""
    spec = engine.parse_spec({"name": "on-disk", "block_runs": 2, "base": {"scenario": "frigate-ss5"},
                              "grid": {"mast.height_m": [20, 30.5, 40]}})
    out = tmp_path / "out"
    engine.prepare_dir(out, spec)
    rows = {0: {"peak": 1.0}, 1: {"peak": 2.5}, 2: {"peak": 4.0}}
    engine._write_block(out, spec, 0, {i: rows[i] for i in (0, 1)})
    engine._write_block(out, spec, 1, {2: rows[2]})
    for p in sorted(out.glob("block-*.parquet")):
        meta = pq.read_schema(p).metadata
        assert b"tacan.sweep.spec" not in meta, p.name
        assert meta[b"tacan.sweep.digest"].decode() == spec.digest
        assert meta[b"tacan.version"].decode() == core.__version__
    # a scheduler address nothing listens on: connecting to it would fail
    table = engine.run_sweep(spec, _fail_run, out, scheduler="tcp://127.0.0.1:9")
    assert table.to_pylist() == [{"run": 0, "mast.height_m": 20.0, "peak": 1.0},
                                 {"run": 1, "mast.height_m": 30.5, "peak": 2.5},
                                 {"run": 2, "mast.height_m": 40.0, "peak": 4.0}]
    meta = table.schema.metadata
    assert json.loads(meta[b"tacan.sweep.spec"]) == spec.as_dict()
    assert meta[b"tacan.version"].decode() == core.__version__ and b"tacan.sweep.block" not in meta
    assert engine.sweep_state(out) == {"name": "on-disk", "runs": 3, "runs_done": 3, "blocks": 2,
                                       "blocks_done": 2}


def test_the_spec_is_stored_once_whatever_the_number_of_blocks(tmp_path, monkeypatch):
    """A large base (a recorded motion) is written once, in ``_spec.json``: the blocks
    hold its digest, so 40 one-run blocks of a 0.38 MB spec take kilobytes each, not the
    spec 40 times. Blocks written when each carried the whole spec read the same."""
    n = 20_000
    spec = engine.parse_spec({"name": "big", "block_runs": 1,
                              "base": {"motion": {"kind": "recorded", "t_s": [0.1 * k for k in range(n)],
                                                  "roll_deg": [1.0 + 1e-5 * k for k in range(n)]}},
                              "grid": {"mast.height_m": list(range(40))}})
    spec_bytes = len(engine._canonical(spec.as_dict()))
    assert spec_bytes > 300_000
    out = tmp_path / "new"
    engine.prepare_dir(out, spec)
    for b in range(spec.blocks):
        engine._write_block(out, spec, b, {b: {"peak": float(b)}})
    sizes = [p.stat().st_size for p in out.glob("block-*.parquet")]
    assert len(sizes) == 40 and max(sizes) < 10_000
    total = sum(p.stat().st_size for p in out.iterdir())
    assert total < spec_bytes * 1.5 + 40 * 10_000  # the spec once (indented), not 40 times
    # the digest of a large spec is computed once, not once per block looked at
    fresh = engine.read_spec(out)
    canonical, calls = engine._canonical, []
    monkeypatch.setattr(engine, "_canonical", lambda obj: calls.append(1) or canonical(obj))
    assert engine.sweep_state(out, fresh)["blocks_done"] == 40 and len(calls) == 1
    assert engine.completed_blocks(out, fresh) == set(range(40)) and len(calls) == 1
    monkeypatch.undo()
    new = engine.read_results(out)
    assert json.loads(new.schema.metadata[b"tacan.sweep.spec"]) == spec.as_dict()
    assert new.column("peak").to_pylist() == [float(b) for b in range(40)]
    # an old directory: the same blocks, each with the whole spec in its metadata
    old = tmp_path / "old"
    engine.prepare_dir(old, spec)
    for b in range(spec.blocks):
        t = engine._block_table(spec, b, {b: {"peak": float(b)}})
        t = t.replace_schema_metadata({**t.schema.metadata, b"tacan.sweep.spec": engine._canonical(spec.as_dict())})
        pq.write_table(t, old / f"block-{b:06d}.parquet")
    assert engine.completed_blocks(old, spec) == set(range(40))
    assert engine.read_results(old).equals(new)
    assert engine.read_results(old).schema.metadata == new.schema.metadata


def test_a_local_cluster_has_the_workers_asked_for_one_thread_each():
    """``local_cluster(n)`` starts n worker processes of one thread each, whatever the
    number of cores (``--workers 1`` is how a user keeps a sweep off the other cores)."""
    _no_cluster_under_mutmut()
    with engine.local_cluster(1) as cluster, distributed.Client(cluster) as c:
        assert list(c.nthreads().values()) == [1]
        assert len(cluster.workers) == 1


_LOST_WORKER = """
import logging, os, signal, sys, time
import distributed
from tacan_core import sweep as engine

if __name__ == "__main__":
    with engine.local_cluster(1) as cluster, distributed.Client(cluster) as c:
        (old,) = c.run(os.getpid).values()
        os.kill(old, signal.SIGKILL)
        deadline = time.monotonic() + 60  # a failsafe: we wait for the restarted worker
        while True:
            try:
                pids = list(c.run(os.getpid).values())
            except Exception:
                pids = []
            if pids and old not in pids:
                break
            assert time.monotonic() < deadline, "the nanny never restarted the worker"
            time.sleep(0.05)
        print("restarted", len(pids), flush=True)
        logging.getLogger("distributed.scheduler").critical("probe: a critical message")
"""


def test_a_lost_worker_is_redone_without_log_lines_on_stderr(tmp_path):
    """The local cluster's processes log only critical messages (``local_cluster``'s
    docstring): a worker killed and restarted leaves no warning or error lines of
    distributed's on the user's terminal, while a critical message still reaches it (so
    the check sees the stream the logs go to)."""
    import re

    script = tmp_path / "lost_worker.py"
    script.write_text(_LOST_WORKER, encoding="utf-8")
    out = subprocess.run([sys.executable, str(script)], cwd=REPO, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(REPO)}, timeout=180)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip() == "restarted 1"
    logged = re.findall(r" - (distributed\.[\w.]+) - (\w+) - (.*)", out.stderr)
    assert logged == [("distributed.scheduler", "CRITICAL", "probe: a critical message")], out.stderr[-3000:]


def test_interrupt_kills_the_workers_first_and_cancels_in_one_request():
    """``interrupt_runs`` on a client's own cluster: the worker process is killed before
    the futures are cancelled, and they are cancelled in one request to the scheduler
    (``Future.cancel`` makes one round trip each: seconds for a window of runs on a
    loaded machine). A fake client and cluster around a real child process."""
    worker = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    calls = []

    class Future:
        def __init__(self, key):
            self.key = key

        def cancel(self):
            raise AssertionError("one request per future")

    class Nanny:
        worker_address, pid = "tcp://127.0.0.1:1", worker.pid

    class Cluster:
        workers = {0: Nanny()}

    class Client:
        cluster = Cluster()

        def cancel(self, futures):
            # killed before this request: the SIGKILL was sent, so the process dies (a state
            # waited for, bounded); had it not been sent, it sleeps on and the wait times out
            try:
                worker.wait(timeout=20)
                dead = True
            except subprocess.TimeoutExpired:
                dead = False
            calls.append(([f.key for f in futures], dead))

    try:
        futures = [Future(f"k{i}") for i in range(8)]
        assert engine.interrupt_runs(Client(), futures, timeout_s=30) == ["tcp://127.0.0.1:1"]
        assert calls == [([f"k{i}" for i in range(8)], True)]
        assert worker.wait(timeout=30) == -9
    finally:
        if worker.poll() is None:
            worker.kill()
            worker.wait()


class _Closing:
    """A cluster whose close fails the way its caller says."""

    def __init__(self, fail):
        self.fail, self.closed = fail, False

    def close(self):
        self.closed = True
        self.fail()


def _update_worker_status():  # the name of distributed's watcher method that raises
    raise KeyError("tcp://127.0.0.1:1")


def _elsewhere():
    raise KeyError("tcp://127.0.0.1:1")


def test_close_cluster_rides_over_only_the_worker_status_race():
    """distributed's cluster watcher fails with a KeyError for a removed worker it never saw
    registered: that one is dropped; a KeyError from anywhere else, or another error, is
    raised."""
    race = _Closing(_update_worker_status)
    engine.close_cluster(race)
    assert race.closed
    with pytest.raises(KeyError):
        engine.close_cluster(_Closing(_elsewhere))

    def other():
        raise RuntimeError("closing failed")

    with pytest.raises(RuntimeError, match="closing failed"):
        engine.close_cluster(_Closing(other))
