"""tacan_core.study.operability where its second mutation sample found the tests short: the
words of two refusals, a spec file read as UTF-8 with its CSV climate beside it, a check's
refusal of the whole design named ``design``, a JONSWAP study's gamma in its seas, and a
study on an in-process dask cluster with a run whose pass/fail threshold is known, so that
the limits, the step count, the phases' run counts, the cell table and the operability
have closed forms."""

from __future__ import annotations

import hashlib
import json
import math

import pyarrow.csv as pcsv
import pyarrow.parquet as pq
import pytest

from tacan_core.errors import InputError
from tacan_core.sea import climate as climates
from tacan_core.study import operability as ops
from tacan_core.study import sweep as engine

distributed = pytest.importorskip("distributed")

#: The highest Hs [m] at which a run passes, per heading [deg]: 0 deg passes the whole
#: climate, 90 deg has its transition at 5 m.
THRESHOLD_M = {0.0: 100.0, 90.0: 5.0}


def threshold_run(req):
    """A run whose figure ``score`` is the Hs over the heading's threshold (pass: <= 1)."""
    sea = req["sea"]
    heading = float(sea["wave_heading_deg"] if "wave_heading_deg" in sea else req["motion"]["wave_heading_deg"])
    return {"score": sea["hs_m"] / THRESHOLD_M[heading]}


def _spec(hs_m, **kw):
    obj = {"name": "threshold", "design": {}, "criterion": "score <= 1",
           "climate": {"hs_m": hs_m, "tz_s": [6.5] * len(hs_m), "count": list(range(1, len(hs_m) + 1))},
           "headings_deg": [0, 90], "heading_weights": [1, 3], "speeds_mps": [5.0], "seeds": [0, 1],
           "duration_s": 20, "hs_tolerance_m": 1.0, "block_runs": 4, **kw}
    return ops.parse_spec(obj)


# ------------------------------------------------------------------ refusals and files
def test_a_criterion_over_2000_characters_is_refused_with_its_length():
    text = "availability >= 0.99" + " " * 1981
    assert len(text) == 2001
    with pytest.raises(InputError) as e:
        ops.parse_criterion(text)
    assert e.value.field == "criterion" and e.value.reason == "is 2001 characters long; at most 2000"


def test_a_zero_hs_tolerance_is_refused():
    with pytest.raises(InputError) as e:
        _spec([1.5, 7.5], hs_tolerance_m=0)
    assert e.value.field == "hs_tolerance_m" and e.value.reason == "must be in (0, 30], got 0"


def test_a_spec_file_is_utf_8_and_its_csv_climate_lies_beside_it(tmp_path, monkeypatch):
    d = tmp_path / "study"
    d.mkdir()
    (d / "climate.csv").write_text("hs_m,tz_s,probability\n1.5,6.5,0.25\n4.5,8.5,0.75\n", encoding="utf-8")
    (d / "study.toml").write_text(
        "# headings 0° and 90°, the second three times as likely\n"
        'criterion = "score <= 1"\nclimate = "climate.csv"\nheadings_deg = [0, 90]\n'
        "heading_weights = [1, 3]\nspeeds_mps = [5.0]\n[design]\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)  # the CSV is not in the working directory
    spec = ops.load_spec(d / "study.toml")
    assert spec.name == "study"
    assert spec.climate.as_dict() == climates.read_csv(d / "climate.csv").as_dict()
    assert list(spec.climate.hs_m) == [1.5, 4.5] and list(spec.climate.probability) == [0.25, 0.75]


def test_a_check_refusing_the_whole_design_names_the_design():
    def check(req):
        raise InputError("", "is not a design")

    with pytest.raises(InputError) as e:
        ops.check_spec(_spec([1.5, 7.5]), check)
    assert e.value.field == "design" and e.value.reason.startswith("is not a design (")


def test_the_operability_of_hand_made_cells():
    rows = [  # P(cell), P(heading), speed, seed, passed
        (0.5, 0.25, 5.0, 0, True), (0.5, 0.75, 5.0, 0, False), (0.5, 0.25, 5.0, 1, True),
        (0.5, 0.75, 5.0, 1, True), (0.5, 0.25, 9.0, 0, True), (0.3, 0.75, 5.0, 0, True),
    ]
    cells = [dict(zip(("probability", "heading_probability", "speed_mps", "seed", "passed"), r)) for r in rows]
    got = ops.operability_from_cells(cells, [5.0, 9.0], [0, 1])
    assert set(got) == {"5", "9"}
    assert got["5"]["per_seed"] == pytest.approx([0.125 + 0.225, 0.125 + 0.375], abs=1e-15)
    assert got["5"]["operability"] == pytest.approx((0.35 + 0.5) / 2, abs=1e-15)
    assert got["9"]["per_seed"] == [0.125, 0.0] and got["9"]["speed_mps"] == 9.0


def test_a_jonswap_studys_seas_carry_its_peak_enhancement():
    """A JONSWAP study's gamma is the spec's (3.3 when not given), in the spec's canonical
    form and in the sea it gives a run (``sea``, which the cell and bisection sweeps use),
    whose Tp is Tz over DNV-RP-C205's Tz/Tp at that gamma."""
    spec = _spec([1.5, 7.5], spectrum="jonswap", gamma=2.0)
    tz_over_tp = 0.6673 + 0.05037 * 2.0 - 0.006230 * 4.0 + 0.0003341 * 8.0    # the fit at gamma = 2, written out
    assert spec.gamma == 2.0 and spec.as_dict()["gamma"] == 2.0
    assert spec.sea(3.0, 6.5) == {"hs_m": 3.0, "tz_s": 6.5, "tp_s": pytest.approx(6.5 / tz_over_tp, rel=1e-12),
                                  "spectrum": "jonswap", "gamma": 2.0}
    default = _spec([1.5, 7.5], spectrum="jonswap")
    assert default.gamma == 3.3 and default.sea(3.0, 6.5)["gamma"] == 3.3


# ------------------------------------------------------------------ a study in process
@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) \
            as cluster, distributed.Client(cluster) as c:
        yield c


def _no_other_cluster(workers=None):
    raise AssertionError("a second cluster was started: one client serves every sweep")


def _study(spec, out, client, monkeypatch):
    monkeypatch.setattr(engine, "local_cluster", _no_other_cluster)
    phases = []
    result = ops.run_operability(spec, out, threshold_run, client=client, on_phase=lambda *a: phases.append(a))
    return result, phases, pcsv.read_csv(out / "limits.csv").to_pylist()


def test_a_study_with_a_known_threshold(tmp_path, client, monkeypatch):
    spec = _spec([1.5, 4.5, 7.5, 8.0])
    result, phases, limits = _study(spec, tmp_path / "out", client, monkeypatch)
    assert spec.steps == 1 + math.ceil(math.log2(8.0 / 1.0)) == 4
    # 0 deg passes at the climate's top; 90 deg: the highest multiple of the final bracket's
    # width hs_max / 2**3 = 1 m that passes the threshold of 5 m
    assert limits == [
        {"heading_deg": 0.0, "speed_mps": 5.0, "tz_s": 6.5, "limiting_hs_m": 8.0, "upper_hs_m": 8.0,
         "limit_status": "above-climate"},
        {"heading_deg": 90.0, "speed_mps": 5.0, "tz_s": 6.5, "limiting_hs_m": math.floor(5.0 / 1.0) * 1.0,
         "upper_hs_m": 6.0, "limit_status": "bisected"}]
    seeds = len(spec.seeds)
    per_step = [2 * seeds, seeds, seeds, seeds]  # both lines at the top, then the 90 deg line
    assert result["bisection_runs"] == sum(per_step)
    cell_runs = 4 * 2 * 1 * seeds
    assert [p[0] for p in phases] == ["cells", "bisection 1/4", "bisection 2/4", "bisection 3/4", "bisection 4/4",
                                      "done"]
    bound = cell_runs + spec.bisection_runs_max
    assert [p[1] for p in phases] == [0, cell_runs, cell_runs + 4, cell_runs + 6, cell_runs + 8,
                                      cell_runs + sum(per_step)]
    assert {p[2] for p in phases} == {bound}
    cells = pq.read_table(tmp_path / "out" / "cells.parquet").to_pylist()
    assert len(cells) == cell_runs
    total = 1 + 2 + 3 + 4
    p_cell = {1.5: 1 / total, 4.5: 2 / total, 7.5: 3 / total, 8.0: 4 / total}
    p_head = {0.0: 0.25, 90.0: 0.75}
    for r in cells:
        assert r["passed"] == (r["hs_m"] <= THRESHOLD_M[r["heading_deg"]])
        assert r["probability"] == pytest.approx(p_cell[r["hs_m"]], abs=1e-15)
        assert r["heading_probability"] == p_head[r["heading_deg"]]
    assert sorted((r["hs_m"], r["heading_deg"], r["seed"]) for r in cells) == \
        sorted((h, d, s) for h in p_cell for d in p_head for s in spec.seeds)
    # every seed passes at 0 deg, and at 90 deg in the cells of 1.5 and 4.5 m
    expected = 0.25 + 0.75 * (1 + 2) / total
    assert result["operability"] == pytest.approx(expected, abs=1e-12)
    assert result["by_speed"]["5"]["per_seed"] == pytest.approx([expected, expected], abs=1e-12)
    assert json.loads((tmp_path / "out" / "operability.json").read_text()) == result


def test_a_bracket_a_rounding_hair_over_the_tolerance_is_narrow_enough(tmp_path, client, monkeypatch):
    """hs_max = 8 (1 + 1e-10) m with a tolerance of 1 m: bisection_steps allows a fifth step
    (log2 exceeds 3 by more than its 1e-12 slack), but the bracket after the fourth,
    1 + 1e-10 m, is within the loop's relative slack of 1e-9: no fifth step runs."""
    top = 8.0 * (1 + 1e-10)
    spec = _spec([1.5, top])
    assert spec.steps == 5
    result, phases, limits = _study(spec, tmp_path / "out", client, monkeypatch)
    line = next(r for r in limits if r["heading_deg"] == 90.0)
    assert line["upper_hs_m"] - line["limiting_hs_m"] == pytest.approx(top / 8, rel=1e-12)
    assert result["bisection_runs"] == (2 + 1 + 1 + 1) * len(spec.seeds)
    assert not (tmp_path / "out" / "bisect-04").exists()


def test_a_spec_that_is_not_an_object_and_a_design_that_is_not_one_are_named():
    """The spec's refusals name their field and say what is expected, word for word."""
    with pytest.raises(InputError) as e:
        ops.parse_spec([1, 2])
    assert (e.value.field, e.value.reason) == (
        "spec", "must be an object with design, criterion, climate, headings_deg, speeds_mps")
    with pytest.raises(InputError) as e:
        ops.parse_spec({"design": 3, "criterion": "p95_pointing_error_deg <= 0.2",
                        "climate": "iacs-north-atlantic", "headings_deg": [0], "speeds_mps": [5]})
    assert (e.value.field, e.value.reason) == ("design", "must be an object (a /simulate request)")
    with pytest.raises(InputError) as e:
        ops._number("hs_tolerance_m", float("nan"), 0.0, 30.0, lo_open=True)
    assert (e.value.field, e.value.reason) == ("hs_tolerance_m", "must be a finite number, got nan")


def test_a_studys_directory_records_its_spec_as_given_with_the_digest_a_resume_compares(tmp_path):
    """The spec file a study writes into its directory holds every setting under its own
    name, as the spec was given (the criterion's text as written, the climate as its
    table), and the digest of all but the name; a second study with another criterion is
    refused there."""
    spec = _spec([1.5, 7.5])
    out = tmp_path / "study"
    ops._prepare(out, spec)
    stored = json.loads((out / ops.SPEC_FILE).read_text(encoding="utf-8"))
    assert stored["criterion"] == "score <= 1"
    assert stored["name"] == "threshold" and stored["design"] == {"duration_s": 20.0}   # with the study's duration
    assert stored["headings_deg"] == [0.0, 90.0] and stored["heading_weights"] == [0.25, 0.75]
    assert stored["speeds_mps"] == [5.0] and stored["seeds"] == [0, 1]
    assert stored["duration_s"] == 20 and stored["hs_tolerance_m"] == 1.0 and stored["block_runs"] == 4
    assert stored["climate"]["hs_m"] == [1.5, 7.5]
    body = {k: v for k, v in stored.items() if k not in ("name", "digest")}
    assert stored["digest"] == hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
    ops._prepare(out, spec)                                   # the same study: resumed there
    other = _spec([1.5, 7.5], criterion="score <= 2")
    with pytest.raises(InputError) as e:
        ops._prepare(out, other)
    assert e.value.field == "out" and "holds another operability study" in e.value.reason
