"""What the second mutation sample of server.study.compare and server.study.report found
untested: the report's figures (what each draws, its legend, limit lines, layout and title
size), the machine summary's warnings, the exceedance table, the operability report's
title, tables and output directory, the designs a saved report or answer gives (its
samples as floats), the unit refusal's words, the table's alignment and the comparison
overlay's styles and labels. Every figure is inspected as a matplotlib Figure (its lines,
labels and sizes), not as pixels."""

from __future__ import annotations

import csv
import html
import io
import json
import re
from html.parser import HTMLParser

import numpy as np
import pytest

from server.study import compare as cmp
from server.study import report

pytest.importorskip("matplotlib")

RED = (1.0, 0.0, 0.0, 1.0)


def _answer(n: int = 40, warnings: list | None = None) -> dict:
    """A /simulate answer's shape, made here: an inhibited run with an exceedance summary,
    achieved angles for alpha only (the others as commanded)."""
    rng = np.random.default_rng(3)
    t = np.arange(n) * 0.1 + 0.05 * rng.random(n)            # uneven steps: the gradient's weights matter
    t.sort()
    cols = {"t_s": t, "pointing_error_deg": rng.rayleigh(0.1, n),
            "alpha_deg": np.sin(t), "achieved_alpha_deg": np.sin(t) + 0.01 * np.cos(3 * t),
            "gamma_deg": t ** 2 / 10, "beta_deg": np.cos(2 * t)}
    return {"scenario": "frigate-ss5", "samples": n, "warnings": warnings or [],
            "parameters": {"duration_s": n / 10, "rate_hz": 10.0,
                           "inhibit": {"off_above_deg": 0.5, "on_below_deg": 0.2, "max_delay_ms": 100.0}},
            "summary": {"max_pointing_error_deg": float(cols["pointing_error_deg"].max()),
                        "exceedance": [{"error_deg": 0.25, "probability": 0.1},
                                       {"error_deg": 0.35, "probability": 0.01}]},
            "columns": {k: v.tolist() for k, v in cols.items()}}


@pytest.fixture()
def drawn(monkeypatch):
    """report._figures's figures by name (the PNG encoding replaced by the Figure itself)."""
    import matplotlib.pyplot as plt

    monkeypatch.setattr(report, "_png", lambda fig: fig)
    answer = _answer()
    figs = dict(report._figures(answer, "a run", 0.3))
    yield answer, figs
    for fig in figs.values():
        plt.close(fig)


# -- the report's figures ---------------------------------------------------------------

def test_the_exceedance_figure_draws_the_samples_the_summary_and_red_limit_lines(drawn):
    answer, figs = drawn
    fig = figs["exceedance"]
    assert tuple(fig.get_size_inches()) == (6.5, 4.0)
    ax = fig.axes[0]
    samples, summary, *limits = ax.get_lines()
    e = np.asarray(answer["columns"]["pointing_error_deg"])
    x = np.sort(e)
    p = np.array([np.mean(e > v) for v in x])                        # the fraction above, counted
    np.testing.assert_array_equal(samples.get_xdata(), x[p > 0])
    np.testing.assert_allclose(samples.get_ydata(), p[p > 0], rtol=1e-15)
    assert samples.get_linewidth() == 1.0
    assert summary.get_xdata().tolist() == [0.25, 0.35] and summary.get_ydata().tolist() == [0.1, 0.01]
    assert summary.get_marker() == "o"
    # the criterion and the inhibit's two levels, vertical, red, each in its own style
    assert [tuple(ln.get_xdata()) for ln in limits] == [(0.3, 0.3), (0.5, 0.5), (0.2, 0.2)]
    assert [ln.get_linestyle() for ln in limits] == ["--", ":", "-."]
    from matplotlib.colors import to_rgba
    assert all(to_rgba(ln.get_color()) == RED and ln.get_linewidth() == 1.0 for ln in limits)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "samples of this run", "summary exceedance", "criterion 0.3 deg", "inhibit: off above 0.5 deg",
        "inhibit: on below 0.2 deg"]
    assert ax.get_xlabel() == "pointing error x [deg]" and ax.get_ylabel() == "P(error > x)"
    assert ax.get_yscale() == "log" and ax.get_title() == "Exceedance: a run"


def test_the_gimbal_figure_shares_one_time_axis_and_draws_finite_difference_rates(drawn):
    answer, figs = drawn
    fig = figs["gimbal"]
    axes = fig.axes
    assert len(axes) == 6
    shared = axes[0].get_shared_x_axes()
    assert all(shared.joined(axes[0], ax) for ax in axes[1:])
    cols = {k: np.asarray(v) for k, v in answer["columns"].items()}
    t = cols["t_s"]
    for row, (axis, name) in enumerate((("alpha", "achieved_alpha_deg"), ("gamma", "gamma_deg"),
                                        ("beta", "beta_deg"))):
        y = cols[name]
        (angle,), (rate,) = axes[2 * row].get_lines(), axes[2 * row + 1].get_lines()
        np.testing.assert_array_equal(angle.get_ydata(), y)
        # second-order differences on the uneven grid, one-sided at the ends, written out
        h0, h1 = t[1:-1] - t[:-2], t[2:] - t[1:-1]
        inner = (h0 ** 2 * y[2:] + (h1 ** 2 - h0 ** 2) * y[1:-1] - h1 ** 2 * y[:-2]) / (h0 * h1 * (h0 + h1))
        want = np.concatenate([[(y[1] - y[0]) / (t[1] - t[0])], inner, [(y[-1] - y[-2]) / (t[-1] - t[-2])]])
        np.testing.assert_allclose(rate.get_ydata(), want, rtol=1e-9, atol=1e-12)
        assert axes[2 * row].get_ylabel() == f"{axis} [deg]"
        assert axes[2 * row + 1].get_ylabel() == f"d{axis}/dt [deg/s]"


def test_the_pointing_error_figure_draws_the_error_over_time_and_horizontal_red_limit_lines(drawn):
    answer, figs = drawn
    fig = figs["pointing-error"]
    assert tuple(fig.get_size_inches()) == (9.0, 3.2)
    ax = fig.axes[0]
    error, *limits = ax.get_lines()
    np.testing.assert_array_equal(error.get_xdata(), answer["columns"]["t_s"])
    np.testing.assert_array_equal(error.get_ydata(), answer["columns"]["pointing_error_deg"])
    # the criterion and the inhibit's two levels, horizontal, red, each in its own style
    assert [tuple(ln.get_ydata()) for ln in limits] == [(0.3, 0.3), (0.5, 0.5), (0.2, 0.2)]
    assert [ln.get_linestyle() for ln in limits] == ["--", ":", "-."]
    from matplotlib.colors import to_rgba
    assert all(to_rgba(ln.get_color()) == RED for ln in limits)
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "pointing error", "criterion 0.3 deg", "inhibit: off above 0.5 deg", "inhibit: on below 0.2 deg"]
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "pointing error [deg]"
    assert ax.get_title() == "Pointing error: a run"


def test_the_titles_naming_a_run_or_designs_are_set_below_the_axis_labels_size(drawn):
    """A title names the run (or every design compared), so it is set at 9 pt, a point
    below the axis labels (matplotlib's default, 10 pt), for it to fit the figure."""
    import matplotlib as mpl
    import matplotlib.pyplot as plt
    from matplotlib.font_manager import FontProperties

    label_pt = FontProperties(size=mpl.rcParams["axes.labelsize"]).get_size_in_points()
    assert label_pt == 10.0
    _, figs = drawn
    for name in ("pointing-error", "exceedance"):
        ax = figs[name].axes[0]
        assert ax.title.get_fontsize() == 9 and ax.xaxis.label.get_fontsize() == label_pt
    assert figs["gimbal"]._suptitle.get_fontsize() == 9
    run = cmp.Design("run", {}, {}, error_deg=np.random.default_rng(1).rayleigh(0.1, 50))
    saved = cmp.Design("saved", {"exceedance": [{"error_deg": 0.2, "probability": 0.1}]}, {})
    fig = cmp.exceedance_figure([run, saved])
    try:
        ax = fig.axes[0]
        assert ax.title.get_fontsize() == 9 and ax.xaxis.label.get_fontsize() == label_pt
    finally:
        plt.close(fig)


# -- the report's page ------------------------------------------------------------------

class _Tables(HTMLParser):
    """Each table's rows (the row's ``data-name`` or None, and its cells' texts), and the
    tacan-summary script's text."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tables: dict[str, list[tuple[str | None, list[str]]]] = {}
        self.script = ""
        self._table = self._cells = None
        self._cell = self._in_script = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._table = a.get("id")
            self.tables[self._table] = []
        elif tag == "tr" and self._table is not None:
            self._cells = []
            self.tables[self._table].append((a.get("data-name"), self._cells))
        elif tag in ("td", "th") and self._cells is not None:
            self._cells.append("")
            self._cell = True
        self._in_script = tag == "script" and a.get("id") == report.SUMMARY_SCRIPT_ID

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self._cell = False
        elif tag == "table":
            self._table = self._cells = None
        elif tag == "script":
            self._in_script = False

    def handle_data(self, data):
        if self._cell:
            self._cells[-1] += data
        if self._in_script:
            self.script += data


def test_the_machine_summary_carries_the_answers_warnings(monkeypatch):
    monkeypatch.setattr(report, "_png", lambda fig: "data:image/png;base64,")
    warned = [{"loc": ["servo"], "msg": "the servo saturates"}, {"loc": [], "msg": "short run"}]
    page = _Tables()
    page.feed(report.render_report(_answer(warnings=warned)))
    assert json.loads(page.script)["warnings"] == warned
    page = _Tables()
    page.feed(report.render_report(_answer()))
    assert json.loads(page.script)["warnings"] == []


def test_the_summary_exceedance_is_tabled_as_given(monkeypatch):
    """The summary's exceedance points, one row each in the table ``exceedance``: the
    probability named, the level x as its value."""
    monkeypatch.setattr(report, "_png", lambda fig: "data:image/png;base64,")
    answer = _answer()
    page = _Tables()
    page.feed(report.render_report(answer))
    # _answer's summary: P(error > 0.25 deg) = 0.1, P(error > 0.35 deg) = 0.01
    assert page.tables["exceedance"] == [
        (None, ["probability", "x [deg]"]),
        ("P(error > x) = 0.1", ["P(error > x) = 0.1", "0.25"]),
        ("P(error > x) = 0.01", ["P(error > x) = 0.01", "0.35"])]


def _operability_dir(tmp_path, limits_csv: bytes):
    result = {"operability": 0.8125, "by_speed": {"5.0": {"operability": 0.75}},
              "climate": "iacs-north-atlantic", "criterion": "p95_pointing_error_deg <= 0.2",
              "headings_deg": [0.0, 90.0], "hs_tolerance_m": 0.25, "solver": {"tz_s": [6.5, 8.5]}}
    (tmp_path / "operability.json").write_text(json.dumps(result))
    (tmp_path / "limits.csv").write_bytes(limits_csv)
    return result


def test_the_operability_study_table_holds_every_setting_and_no_result(tmp_path):
    result = _operability_dir(tmp_path, b"heading_deg,limiting_hs_m\r\n0,4.25\r\n")
    page = _Tables()
    page.feed(report.render_operability_report(tmp_path))
    settings = {name: cells[-1] for name, cells in page.tables["inputs"] if name is not None}
    # the result's keys less the results (operability and by_speed, shown above), dotted
    assert settings == {"climate": json.dumps(result["climate"]), "criterion": json.dumps(result["criterion"]),
                        "headings_deg": "[0.0, 90.0]", "hs_tolerance_m": "0.25", "solver.tz_s": "[6.5, 8.5]"}
    assert {name for name, _ in page.tables["summary"]} == {None, "operability", "by_speed.5.0.operability"}


def test_the_limits_table_shows_the_csv_cells_as_the_csv_module_reads_them(tmp_path):
    """A quoted cell may hold a line break; the file is read as the csv module asks
    (``newline=""``), so the cell keeps it as written."""
    raw = b'heading_deg,"limiting Hs\r\n[m]"\r\n0,4.25\r\n90,"2.75\r"\r\n'
    _operability_dir(tmp_path, raw)
    want = list(csv.reader(io.StringIO(raw.decode("utf-8"), newline="")))
    assert want[0][1] == "limiting Hs\r\n[m]" and want[2][1] == "2.75\r"
    page = _Tables()
    page.feed(report.render_operability_report(tmp_path))
    assert [cells for _, cells in page.tables["limits"]] == want


def test_an_operability_report_makes_its_output_directories(tmp_path):
    _operability_dir(tmp_path, b"heading_deg\r\n0\r\n")
    out = tmp_path / "a" / "b" / "r.html"
    assert report.write_operability_report(tmp_path, out) == out
    assert out.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")


def test_the_operability_report_names_its_climate_and_criterion_and_heads_its_table(tmp_path):
    """The page's title and its first line say which climate and criterion the study had
    (``a climate`` when the result does not name it); the results table is headed
    figure, value."""
    result = _operability_dir(tmp_path, b"heading_deg\r\n0\r\n")
    text = report.render_operability_report(tmp_path)
    what = f"operability over {result['climate']}: {result['criterion']}"
    assert what == "operability over iacs-north-atlantic: p95_pointing_error_deg <= 0.2"
    assert [html.unescape(s) for s in re.findall(r"<p id='what'>(.*?)</p>", text)] == [what]
    assert [html.unescape(s) for s in re.findall(r"<title>(.*?)</title>", text)] == [f"tacan report: {what}"]
    page = _Tables()
    page.feed(text)
    assert page.tables["summary"][0] == (None, ["figure", "value"])
    del result["climate"]
    (tmp_path / "operability.json").write_text(json.dumps(result))
    text = report.render_operability_report(tmp_path)
    assert re.findall(r"<p id='what'>(.*?)</p>", text) == [
        "operability over a climate: p95_pointing_error_deg &lt;= 0.2"]


def _headings(text: str) -> list[str]:
    """The page's second-level headings, as a reader sees them (html.parser)."""
    class Headings(HTMLParser):
        def __init__(self):
            super().__init__()
            self.inside, self.found = False, []

        def handle_starttag(self, tag, attrs):
            if tag == "h2":
                self.inside = True
                self.found.append("")

        def handle_endtag(self, tag):
            if tag == "h2":
                self.inside = False

        def handle_data(self, data):
            if self.inside:
                self.found[-1] += data

    h = Headings()
    h.feed(text)
    return h.found


def test_an_operability_report_without_figures_says_how_to_get_one_and_with_one_embeds_it(tmp_path):
    """Under the heading Figures: without a PNG in the directory, a sentence saying to draw
    the limiting-Hs polar into it; with one, the image itself, embedded as base64 data
    (the report loads nothing from elsewhere)."""
    import base64

    _operability_dir(tmp_path, b"heading_deg\r\n0\r\n")
    text = report.render_operability_report(tmp_path)
    assert _headings(text) == ["Operability", "Limiting Hs", "Figures", "Study (every setting explicit)"]
    after = text.split("<h2>Figures</h2>", 1)[1]
    assert after.startswith("<p>No figure in the directory (draw the limiting-Hs polar into it first).</p>")
    png = b"\x89PNG\r\n\x1a\n" + bytes(range(40))          # any bytes: the report embeds, never decodes
    (tmp_path / "polar.png").write_bytes(png)
    text = report.render_operability_report(tmp_path)
    assert _headings(text)[2] == "Figures"
    src = re.findall(r"<img id='fig-polar' alt='polar' src='data:image/png;base64,([^']*)'>", text)
    assert [base64.b64decode(s) for s in src] == [png]
    assert "No figure in the directory" not in text


def test_an_operability_result_that_is_not_json_is_refused_naming_the_file(tmp_path):
    """The refusal names the file as it is on disk (its path, spelled as given) and the
    JSON parser's reason."""
    (tmp_path / "operability.json").write_text("{not json")
    with pytest.raises(report.ReportError) as err:
        report.render_operability_report(tmp_path)
    try:
        json.loads("{not json")
    except json.JSONDecodeError as exc:
        reason = exc.msg
    assert str(err.value) == f"{tmp_path / 'operability.json'}: not JSON: {reason}"


# -- the designs ------------------------------------------------------------------------

def _save(tmp_path, name, data):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(data))
    return path


def test_a_reports_machine_summary_is_a_design_with_its_inputs_and_version(tmp_path):
    inputs = {"duration_s": 60.0, "rate_hz": 10.0, "mast": {"height_m": 30.0}}
    summary = {"max_pointing_error_deg": 0.25}
    saved = {"version": "0.1.0", "request": {"scenario": "frigate-ss5"}, "scenario": "frigate-ss5",
             "samples": 600, "inputs": inputs, "summary": summary, "warnings": []}
    d = cmp.load_design(_save(tmp_path, "rep", saved))
    assert (d.name, d.summary, d.inputs, d.version, d.error_deg) == ("rep", summary, inputs, "0.1.0", None)


def test_a_saved_answer_is_a_design_with_its_parameters_and_no_version(tmp_path):
    parameters = {"duration_s": 60.0, "rate_hz": 10.0}
    d = cmp.load_design(_save(tmp_path, "ans", {"parameters": parameters, "summary": {"availability": 1.0}}))
    assert (d.name, d.inputs, d.version, d.error_deg) == ("ans", parameters, None, None)


def test_a_saved_answers_samples_are_floats_with_null_as_nan(tmp_path):
    """JSON writes whole numbers without a point and has no NaN (null): a saved answer's
    pointing-error samples are float samples all the same, null read as NaN."""
    answer = {"parameters": {"duration_s": 0.3}, "summary": {"availability": 1.0},
              "columns": {"t_s": [0.0, 0.1, 0.2], "pointing_error_deg": [0, 0.25, None]}}
    d = cmp.load_design(_save(tmp_path, "ans", answer))
    assert d.error_deg.dtype == np.float64
    np.testing.assert_array_equal(d.error_deg, [0.0, 0.25, np.nan])


def test_a_design_run_here_is_of_this_version(tmp_path):
    from tacan_core import __version__

    body = {"scenario": "frigate-ss5", "duration_s": 2.0, "rate_hz": 10.0}
    d = cmp.load_design(_save(tmp_path, "run", body))
    assert d.version == __version__ and d.inputs["duration_s"] == 2.0 and d.error_deg.shape == (20,)
    other = cmp.Design("old", {"max_pointing_error_deg": 0.2}, {}, version=__version__ + ".old")
    with pytest.raises(cmp.CompareError, match=re.escape(
            f"version: run is from {__version__}, old from {__version__}.old; compare designs of one version")):
        cmp.compare([d, other])


@pytest.mark.parametrize("first, second, message", [
    ("max_pointing_error_deg", "max_pointing_error",
     "summary.max_pointing_error: B gives it in no unit, A as summary.max_pointing_error_deg in deg"),
    ("max_pointing_error", "max_pointing_error_rad",
     "summary.max_pointing_error_rad: B gives it in rad, A as summary.max_pointing_error in no unit"),
])
def test_a_figure_without_a_unit_is_refused_against_one_with_a_unit(first, second, message):
    a, b = cmp.Design("A", {first: 0.2}, {}), cmp.Design("B", {second: 0.2}, {})
    with pytest.raises(cmp.CompareError, match="^" + re.escape(message) + "$"):
        cmp.compare([a, b])


def test_the_table_aligns_names_left_and_numbers_right():
    a = cmp.Design("A", {"max_pointing_error_deg": 0.25, "interruptions": 3}, {})
    b = cmp.Design("long_name_B", {"max_pointing_error_deg": 0.5, "interruptions": 1}, {})
    lines = cmp.format_table([a, b], cmp.compare([a, b])).splitlines()
    assert [ln.split()[0] for ln in lines] == ["figure", "max_pointing_error_deg", "interruptions"]
    spans = [[m.span() for m in re.finditer(r"\S+", ln)] for ln in lines]
    assert all(s[0][0] == 0 for s in spans)                              # each name from the left edge
    ends = [[e for _, e in s[1:]] for s in spans]
    assert ends[1] == ends[0] and ends[2] == ends[0]                     # each number under its head's end
    assert len({len(ln) for ln in lines}) == 1 and all(ln == ln.rstrip() for ln in lines)


def test_the_overlay_draws_runs_as_lines_and_summaries_as_joined_points():
    import matplotlib.pyplot as plt

    run = cmp.Design("run", {}, {}, error_deg=np.random.default_rng(1).rayleigh(0.1, 50))
    saved = cmp.Design("saved", {"exceedance": [{"error_deg": 0.2, "probability": 0.1}]}, {})
    fig = cmp.exceedance_figure([run, saved])
    try:
        ax = fig.axes[0]
        line, points = ax.get_lines()
        assert line.get_linewidth() == 1.2 and line.get_marker() in ("None", None, "")
        assert points.get_marker() == "o" and points.get_linestyle() == "-"
        assert ax.get_xlabel() == "pointing error x [deg]" and ax.get_ylabel() == "P(error > x)"
        assert ax.get_title() == "Pointing-error exceedance: run vs saved"
    finally:
        plt.close(fig)


def test_a_run_title_names_the_scenario_the_vessel_and_the_platform():
    """``scenario S, vessel V, platform P``: the irregular sea's vessel, a custom run
    without a scenario, and a staged platform."""
    answer = {"scenario": "frigate-ss5",
              "parameters": {"motion": {"kind": "irregular", "vessel": "frigate"}, "servo": {}}}
    assert report.run_title(answer) == "scenario frigate-ss5, vessel frigate, platform as given"
    assert report.run_title({"parameters": {}}) == "scenario custom, vessel harmonic motion, platform ideal"


def test_an_ensemble_without_per_seed_values_has_none_for_a_figure():
    """A summary whose ensemble has no per-seed table gives no per-seed values (None), not
    an error."""
    d = cmp.Design(name="a", summary={"ensemble": {"seeds": [1, 2]}}, version="x", inputs={})
    assert cmp._per_seed(d, "p95_pointing_error_deg") is None
