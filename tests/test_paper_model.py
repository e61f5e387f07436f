"""The paper's printed model: its closed forms against the matrix form, its command angles
against the exact ones where both hold, and the case-1 figures of docs/paper.md."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from tacan_core import SCENARIOS, ShipState, solve
from tacan_core.kinematics import frames, paper
from tacan_core.study.reproduce import reproduction, section4_check

MAST = SCENARIOS["paper-case-1"].mast


@settings(max_examples=400, deadline=None)
@given(st.floats(-1.2, 1.2), st.floats(-1.2, 1.2), st.floats(-3, 3), st.floats(-3, 3),
       st.floats(-1.4, 1.4))
def test_closed_forms_13_to_15_equal_the_matrix_form(roll, pitch, yaw, az, el):
    """(13)-(15), with the readings of errata E2 and E8, against T = Ry(βk) Rz(Ψk) T1ᵀ
    decomposed numerically, wherever the printed ranges (|α|, |β| < 90°) hold."""
    t = frames.command_matrix(az, el) @ frames.attitude_matrix(roll, pitch, yaw).T
    gamma = math.asin(t[1, 2])
    alpha = math.atan2(-t[1, 0], t[1, 1])
    beta = math.atan2(-t[0, 2], t[2, 2])
    assume(abs(alpha) < 1.5 and abs(beta) < 1.5 and abs(math.cos(gamma)) > 1e-3)
    a, g, b = paper.gimbal_angles(np.array(az), np.array(el), np.array(roll),
                                  np.array(pitch), np.array(yaw))
    assert a == pytest.approx(alpha, abs=1e-9)
    assert g == pytest.approx(gamma, abs=1e-9)
    assert b == pytest.approx(beta, abs=1e-9)


@settings(max_examples=300, deadline=None)
@given(st.floats(-3, 3), st.floats(-5000, 5000), st.floats(-5000, 5000), st.floats(-2000, -40))
def test_printed_commands_equal_exact_where_the_triangle_holds(heading, ax, ay, az):
    """(1), (3) repaired equal atan2 for targets above the platform with C to starboard of
    h→f' (errata E4-E7 name the limits)."""
    ship = ShipState((0.0, 0.0, 0.0), heading)
    ex = solve(MAST, ship, (ax, ay, az), lever_arm=False)
    # C to starboard of h -> f' seen from h: azimuth of hc minus that of hf' in (0, π).
    rel = frames.wrap_angle(math.atan2(ay, ax) - heading + MAST.bearing)
    assume(0.05 < rel < math.pi - 0.05 and math.hypot(ax, ay) > 200)
    pp = solve(MAST, ship, (ax, ay, az), lever_arm=False, model="paper")
    assert pp.azimuth == pytest.approx(ex.azimuth, abs=1e-9)
    assert pp.elevation == pytest.approx(ex.elevation, abs=1e-9)
    # The printed angles realised with the reference matrices of frames.py, against the
    # true line of sight (ship level, f at the section-3 centre: the exact command).
    t1 = frames.attitude_matrix(0.0, 0.0, 0.0)
    axis = t1.T @ frames.gimbal_matrix(pp.alpha, pp.gamma, pp.beta).T @ np.array([1.0, 0.0, 0.0])
    los = frames.command_matrix(ex.azimuth, ex.elevation).T @ np.array([1.0, 0.0, 0.0])
    miss = math.atan2(np.linalg.norm(np.cross(axis, los)), axis @ los)
    assert pp.pointing_error == pytest.approx(miss, rel=1e-6, abs=1e-12)
    if abs(ex.alpha) < math.pi / 2 - 1e-6:      # inside (13)'s range (errata E9)
        assert pp.pointing_error < 1e-8
    elif abs(ex.alpha) > math.pi / 2 + 1e-6:    # α off by π: the antenna misses
        assert pp.alpha == pytest.approx(frames.wrap_angle(ex.alpha + math.pi), abs=1e-9)


def test_eq24_equals_eq3():
    rng = np.random.default_rng(3)
    h = (rng.uniform(-500, 500, 200), rng.uniform(-500, 500, 200), np.zeros(200))
    k = rng.uniform(-3, 3, 200)
    a = (np.full(200, 3000.0), np.full(200, 2000.0), np.full(200, -100.0))
    az3, _, _, _ = paper.command_angles(h, k, a, MAST)
    az24 = paper.translated_azimuth(h, k, a, MAST)
    np.testing.assert_allclose(frames.wrap_angle(az24 - az3), 0.0, atol=1e-9)


def test_printed_lever_arm_displacement_is_as_printed():
    """ΔX_f, ΔY_f, ΔZ_f before (18), term by term as printed (with (10)'s first row as the
    displacement prints it), against the module's T1 r* − r*."""
    phi, th, psi = 0.4, -0.2, 0.3
    s, p, h = MAST.offset, MAST.bearing, MAST.height
    x, y, z = s * math.cos(p), -s * math.sin(p), h
    c, sn = math.cos, math.sin
    dx = c(psi) * c(th) * x + sn(psi) * c(th) * y - sn(th) * z - x
    dy = ((c(psi) * sn(th) * sn(phi) - sn(psi) * c(phi)) * x
          + (sn(psi) * sn(th) * sn(phi) + c(psi) * c(phi)) * y + c(th) * sn(phi) * z - y)
    dz = ((c(psi) * sn(th) * c(phi) + sn(psi) * sn(phi)) * x
          + (sn(psi) * sn(th) * c(phi) - c(psi) * sn(phi)) * y + c(th) * c(phi) * z - z)
    from tacan_core.kinematics import exact
    from tacan_core.kinematics._xp import SCALAR
    got = paper.printed_displacement(exact.attitude_elements(exact.attitude_trig(SCALAR, phi, th, psi)), MAST)
    np.testing.assert_allclose(got, (dx, dy, dz), atol=1e-12)
    ship = ShipState((200.0, 100.0, -2.0), math.pi / 6, phi, th, psi)
    sol = solve(MAST, ship, (1000.0, 500.0, -150.0), model="paper")
    # Section 3's f = h + (S cos(P-K), -S sin(P-K), -H) with P - K = π/6, written out.
    f0 = (200.0 + 50.0 * math.cos(math.pi / 6), 100.0 - 50.0 * math.sin(math.pi / 6), -2.0 - 30.0)
    np.testing.assert_allclose(paper.section3_centre((200.0, 100.0, -2.0), math.pi / 6, MAST), f0,
                               rtol=1e-15)
    np.testing.assert_allclose(sol.platform_centre, np.add(f0, (dx, dy, dz)), atol=1e-9)


def test_paper_undefined_raises_clear_error():
    with pytest.raises(ValueError, match=r"target: model='paper' is undefined"):
        solve(MAST, ShipState((0.0, 0.0, 0.0)), (0.0, 0.0, -500.0), model="paper")


@pytest.fixture(scope="module")
def reports():
    return {r.name: r for r in reproduction()}


def test_section4_round_trip_is_zero(reports):
    for r in reports.values():
        assert r.section4["dPsi_k"].max_deg < 1e-11
        assert r.section4["dbeta_k"].max_deg < 1e-11


def test_reproduction_matches_the_pinned_case1_figures(reports):
    """docs/paper.md: case 1, about 4.0° without lever-arm compensation, about 6.4° with the
    printed one, about 1e-14° with all three corrections."""
    p = reports["paper-case-1"].pointing
    assert p["none (lever arm off)"].max_deg == pytest.approx(4.0, abs=0.05)
    assert p["printed lever-arm compensation"].max_deg == pytest.approx(6.4, abs=0.1)
    assert p["exact lever-arm compensation"].max_deg < 1e-12
    assert p["moving 10 m/s, translation compensated"].max_deg < 1e-12
    assert p["moving 10 m/s, translation uncompensated"].max_deg > 1.0


def test_reproduction_distance_trends(reports):
    """Section 5's claim holds (Δ shrinks with distance); section 6's does not (E21)."""
    near, far = reports["paper-case-1"], reports["paper-case-2"]
    for attr in ("lever_arm", "translation"):
        for key in ("dalpha", "dbeta", "dgamma"):
            assert getattr(far, attr)["exact"][key].max_deg < getattr(near, attr)["exact"][key].max_deg
    # The printed compensation is worse than none, in both cases.
    for r in (near, far):
        assert (r.pointing["printed lever-arm compensation"].max_deg
                > r.pointing["none (lever arm off)"].max_deg)


def test_section4_check_detects_a_wrong_gimbal_angle():
    res = SCENARIOS["paper-case-1"].run()
    bad = dataclasses.replace(res, solution=dataclasses.replace(
        res.solution, beta=res.solution.beta + 0.01))
    d_psi, d_beta = section4_check(bad)
    assert np.abs(d_beta).max() > 1e-3 or np.abs(d_psi).max() > 1e-3


def test_errata_demonstrations_run_and_show_the_printed_cost():
    from tacan_core.study.errata import ERRATA, run_demo
    assert len({e.id for e in ERRATA}) == len(ERRATA) >= 20
    text = run_demo("E10")
    assert "as printed: 6.36" in text and "all three corrected" in text
    with pytest.raises(ValueError, match="erratum: unknown id"):
        run_demo("E999")
    assert "E21" in run_demo()


# ------------------------------------------------ closed forms of the reproduction (docs/reproduction.md)
# Written out here with their own matrices (passive, eq. 11), independent of tacan_core:
# T1 = Rx(φ) Ry(θ) Rz(ψ); heading to geographic Rz(K)ᵀ; the platform centre f = h + Rz(K)ᵀ r
# without the lever arm, h + Rz(K)ᵀ T1ᵀ r with it, r = (S cos P, −S sin P, −H) in ship axes;
# the command (Ψk, βk) the azimuth and elevation of a − f in heading axes; the gimbal of
# T = Ry(βk) Rz(Ψk) T1ᵀ = Ry(β) Rx(γ) Rz(α): α = atan2(−T10, T11), γ = asin T12,
# β = atan2(−T02, T22). An exact gimbal realises its command's direction, so its pointing
# error is the angle between a − f_command and a − f_true.

def _rot(axis, a):
    a = np.asarray(a, float)
    c, s, o, z = np.cos(a), np.sin(a), np.ones_like(a), np.zeros_like(a)
    m = {"x": [[o, z, z], [z, c, s], [z, -s, c]], "y": [[c, z, -s], [z, o, z], [s, z, c]],
         "z": [[c, s, z], [-s, c, z], [z, z, o]]}[axis]
    return np.moveaxis(np.array(m), (0, 1), (-2, -1))


def _wrap(x):
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi


def _angle(u, v):
    return np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.sum(u * v, axis=-1))


class _Case:
    """A paper case (S = 50 m, P = π/3, H = 30 m, K = π/6, section 4's motion, 20 s at
    100 Hz) in closed form; ``speed`` [m/s] sails the ship on its heading."""

    S, P, H, K = 50.0, math.pi / 3, 30.0, math.pi / 6

    def __init__(self, h0, a, speed=0.0):
        self.t = np.arange(2000) / 100.0
        t = self.t
        self.roll, self.pitch = np.sin(2 * np.pi * t / 6.5), 0.5 * np.sin(2 * np.pi * t / 3.5)
        self.yaw = 0.5 * np.sin(2 * np.pi * t / 10.0)
        self.t1 = _rot("x", self.roll) @ _rot("y", self.pitch) @ _rot("z", self.yaw)
        self.h0, self.a = np.array(h0, float), np.array(a, float)
        self.h = self.h0 + speed * t[:, None] * np.array([math.cos(self.K), math.sin(self.K), 0.0])
        self.r = np.array([self.S * math.cos(self.P), -self.S * math.sin(self.P), -self.H])
        self.ck = _rot("z", self.K)

    def centre(self, lever_arm, h=None):
        h = self.h if h is None else h
        off = np.einsum("nji,j->ni", self.t1, self.r) if lever_arm else self.r
        return np.broadcast_to(h + off @ self.ck, self.h.shape)    # off @ Rz(K) = Rz(K)ᵀ off

    def gimbal(self, f):
        v = (self.a - f) @ self.ck.T
        az, el = np.arctan2(v[:, 1], v[:, 0]), np.arctan2(-v[:, 2], np.hypot(v[:, 0], v[:, 1]))
        t = _rot("y", el) @ _rot("z", az) @ np.swapaxes(self.t1, -1, -2)
        return {"dalpha": np.arctan2(-t[:, 1, 0], t[:, 1, 1]), "dbeta": np.arctan2(-t[:, 0, 2], t[:, 2, 2]),
                "dgamma": np.arcsin(t[:, 1, 2])}

    def deltas(self, f_on, f_off):
        on, off = self.gimbal(f_on), self.gimbal(f_off)
        return {k: _wrap(on[k] - off[k]) for k in on}

    def miss(self, f_command, f_true):
        return _angle(self.a - f_command, self.a - f_true)


CASE1_CF = dict(h0=(200.0, 100.0, -2.0), a=(1000.0, 500.0, -150.0))
CASE2_CF = dict(h0=(800.0, 800.0, -3.0), a=(10000.0, 6000.0, -250.0))


def _max_rms_deg(x):
    d = np.degrees(x)
    return np.abs(d).max(), math.sqrt(np.mean(d * d))


def test_reproduce_case_series_and_tables_equal_the_closed_forms():
    """reproduce_case's series, its figure-6/7 tables and its pointing errors against the
    closed forms above; the printed lever arm's (6.36°, docs/reproduction.md) against
    f = h + Rz(K)ᵀ r + (T1 r* − r*), r* = (S cos P, −S sin P, +H) (errata E10)."""
    from tacan_core.study.reproduce import reproduce_case
    rep = reproduce_case("paper-case-1")
    s = rep.series
    still, moving = _Case(**CASE1_CF), _Case(**CASE1_CF, speed=10.0)
    assert set(s) == {"t", "roll", "pitch", "yaw", "dPsi_k", "dbeta_k",
                      *(f"{w}_{m}_d{k}" for w in ("lever", "trans") for m in ("paper", "exact")
                        for k in ("alpha", "beta", "gamma")),
                      *(f"err_{i}" for i in range(5))}
    np.testing.assert_array_equal(s["t"], still.t)
    for k in ("roll", "pitch", "yaw"):
        np.testing.assert_allclose(s[k], getattr(still, k), rtol=0, atol=1e-14)
    assert np.abs(s["dPsi_k"]).max() < 1e-14 and np.abs(s["dbeta_k"]).max() < 1e-14
    assert rep.section4["dPsi_k"].max_deg < 1e-12 and rep.section4["dbeta_k"].max_deg < 1e-12
    lever = still.deltas(still.centre(True), still.centre(False))
    trans = moving.deltas(moving.centre(False), moving.centre(False, h=moving.h0))
    for k, v in lever.items():
        np.testing.assert_allclose(s[f"lever_exact_{k}"], v, rtol=0, atol=1e-13)
        assert (rep.lever_arm["exact"][k].max_deg, rep.lever_arm["exact"][k].rms_deg) == \
            pytest.approx(_max_rms_deg(v), rel=1e-9)
    for k, v in trans.items():
        np.testing.assert_allclose(s[f"trans_exact_{k}"], v, rtol=0, atol=1e-13)
        for m in ("exact", "paper"):   # lever arm off, target to starboard: (1), (3) are exact
            assert (rep.translation[m][k].max_deg, rep.translation[m][k].rms_deg) == \
                pytest.approx(_max_rms_deg(v), rel=1e-9)
    r_star = still.r * (1, 1, -1)
    printed_f = still.centre(False) + np.einsum("nij,j->ni", still.t1, r_star) - r_star
    misses = {"none (lever arm off)": still.miss(still.centre(False), still.centre(True)),
              "printed lever-arm compensation": still.miss(printed_f, still.centre(True)),
              "moving 10 m/s, translation uncompensated":
                  moving.miss(moving.centre(True, h=moving.h0), moving.centre(True))}
    assert list(rep.pointing) == ["none (lever arm off)", "printed lever-arm compensation",
                                  "exact lever-arm compensation",
                                  "moving 10 m/s, translation uncompensated",
                                  "moving 10 m/s, translation compensated"]
    for i, (key, stat) in enumerate(rep.pointing.items()):
        if key in misses:
            np.testing.assert_allclose(s[f"err_{i}"], misses[key], rtol=0, atol=1e-13)
            assert (stat.max_deg, stat.rms_deg) == pytest.approx(_max_rms_deg(misses[key]), rel=1e-9)
        else:                                      # the two exact compensations: rounding
            assert np.abs(s[f"err_{i}"]).max() < 1e-14 and stat.max_deg < 1e-12
    assert rep.pointing["none (lever arm off)"].max_deg == pytest.approx(3.98, abs=0.005)


def test_reproduce_case_compensates_the_translation_of_a_sailing_ship(monkeypatch):
    """reproduce_case takes any scenario by name: on case 1 with the ship under way at 4 m/s
    its figure-5/6 runs keep the command on the ship (translation compensated), so the exact
    lever-arm row stays at rounding and the no-compensation row is the lever arm's alone."""
    from tacan_core.study import reproduce
    case1 = SCENARIOS["paper-case-1"]
    sailing = dataclasses.replace(case1, name="case-1-sailing",
                                  track=dataclasses.replace(case1.track, speed=4.0))
    monkeypatch.setitem(reproduce.SCENARIOS, "case-1-sailing", sailing)
    rep = reproduce.reproduce_case("case-1-sailing")
    cf = _Case(**CASE1_CF, speed=4.0)
    assert rep.pointing["exact lever-arm compensation"].max_deg < 1e-12
    assert rep.pointing["none (lever arm off)"].max_deg == pytest.approx(
        np.degrees(cf.miss(cf.centre(False), cf.centre(True)).max()), rel=1e-9)


def _doc_table(path):
    rows = [ln for ln in path.read_text().splitlines() if ln.startswith("| ")]
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in rows]


def test_format_markdown_is_the_table_of_docs_reproduction():
    """The table of docs/reproduction.md: the same header, rows and order; each figure to
    its three significant digits, the rounding-level ones (< 1e-12°) as rounding."""
    from pathlib import Path
    from tacan_core.study.reproduce import format_markdown
    md = format_markdown(reproduction())
    lines = md.splitlines()
    assert md.endswith("\n") and lines[1] == "|---|---:|---:|---:|---:|"
    doc = _doc_table(Path(__file__).resolve().parents[1] / "docs" / "reproduction.md")
    got = [[c.strip() for c in ln.strip("|").split("|")] for ln in lines if ln.startswith("| ")]
    assert len(got) == len(doc) == 20 and got[0] == doc[0]
    assert doc[0] == ["quantity", "paper-case-1 max", "paper-case-1 RMS", "paper-case-2 max",
                      "paper-case-2 RMS"]
    for g, d in zip(got[1:], doc[1:]):
        assert g[0] == d[0]
        for gv, dv in zip(g[1:], d[1:]):
            if float(dv) < 1e-12:
                assert float(gv) < 1e-12, (g[0], gv, dv)
            else:
                assert gv == dv, (g[0], gv, dv)
    assert got[5][0] == "fig. 6 lever arm, paper: Δγ" and got[12][0] == "fig. 7 translation, exact: Δα"


def _rounding_peak(label):
    """A legend label with a peak that is rounding noise (below 1e-12°: the compensated
    lines, whose last digit depends on how the arithmetic was compiled) written as
    "(max rounding°)"."""
    head, sep, peak = label.rpartition("(max ")
    if sep and peak.endswith("°)") and float(peak[:-2]) < 1e-12:
        return f"{head}(max rounding°)"
    return label


def _png_size(path):
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def test_write_plots_panels_hold_the_series(tmp_path, monkeypatch):
    """write_plots on case 1 into an existing directory: four PNGs (10 in × 3 in per panel at
    90 dpi), each panel titled, labelled and holding the series it names (the attitude of
    section 4 and the lever arm's Δα, Δβ, Δγ against the closed forms above), lines in
    distinct styles, the legend outside the axes to their right and inside the figure, the
    pointing error also on a log scale."""
    from tacan_core.study import reproduce
    plt = reproduce.plotting()
    figures, close = [], plt.close
    monkeypatch.setattr(plt, "close", figures.append)      # keep them open to read them
    rep = reproduce.reproduce_case("paper-case-1")
    written = reproduce.write_plots([rep], tmp_path)
    names = ["fig5", "fig6", "fig7", "pointing"]
    assert written == [str(tmp_path / f"paper-case-1-{n}.png") for n in names]
    try:
        assert [_png_size(tmp_path / f"paper-case-1-{n}.png") for n in names] == [(900, 540)] * 4
        cf = _Case(**CASE1_CF)
        lever = cf.deltas(cf.centre(True), cf.centre(False))
        deltas = [("Δα", "dalpha"), ("Δβ", "dbeta"), ("Δγ", "dgamma")]
        expected = {   # figure -> [(title, ylabel, log, [(label, closed form or None)])]
            "fig5": [("attitude", "angle [rad]", False,
                      [("φ roll", cf.roll), ("θ pitch", cf.pitch), ("ψ yaw", cf.yaw)]),
                     ("section-4 check", "ΔΨk, Δβk [deg]", False, [("ΔΨk", None), ("Δβk", None)])],
            "fig6": [("lever arm, paper model", "Δα, Δβ, Δγ [deg]", False,
                      [(sym, None) for sym, _ in deltas]),
                     ("lever arm, exact model", "Δα, Δβ, Δγ [deg]", False,
                      [(sym, np.degrees(lever[k])) for sym, k in deltas])],
            "fig7": [(f"translation, {m} model", "Δα, Δβ, Δγ [deg]", False,
                      [(sym, None) for sym, _ in deltas]) for m in ("paper", "exact")],
        }
        peaks = ["none (lever arm off) (max 4°)", "printed lever-arm compensation (max 6.4°)",
                 "exact lever-arm compensation (max 2e-14°)",
                 "moving 10 m/s, translation uncompensated (max 2.5°)",
                 "moving 10 m/s, translation compensated (max 2e-14°)"]
        expected["pointing"] = [
            ("pointing error", "pointing error [deg]", False, [(p, None) for p in peaks]),
            ("pointing error, log scale (the near-zero lines apart)", "pointing error [deg]", True,
             [(p, None) for p in peaks])]
        styles = ["-", "--", "-.", ":"]
        assert len(figures) == 4
        for fig, name in zip(figures, names):
            assert len(fig.axes) == len(expected[name])
            fig.canvas.draw()
            width = fig.bbox.width
            for ax, (title, ylabel, log, lines) in zip(fig.axes, expected[name]):
                assert ax.get_title() == f"paper-case-1: {title}"
                assert (ax.get_xlabel(), ax.get_ylabel()) == ("t [s]", ylabel)
                assert ax.get_yscale() == ("log" if log else "linear")
                got = ax.get_lines()
                assert [_rounding_peak(ln.get_label()) for ln in got] == \
                    [_rounding_peak(label) for label, _ in lines]
                assert [ln.get_linestyle() for ln in got][:4] == styles[:len(got)]
                for ln, (_, y) in zip(got, lines):
                    np.testing.assert_array_equal(ln.get_xdata(), cf.t)
                    if y is not None:
                        np.testing.assert_allclose(ln.get_ydata(), y, rtol=0, atol=1e-11)
                    if log:
                        assert np.min(ln.get_ydata()) >= 1e-17
                legend = ax.get_legend()
                assert [_rounding_peak(tx.get_text()) for tx in legend.get_texts()] == \
                    [_rounding_peak(label) for label, _ in lines]
                box, axbox = legend.get_window_extent(), ax.get_window_extent()
                assert axbox.x1 < box.x0 < axbox.x1 + 0.02 * width and box.x1 <= width
                assert box.y1 == pytest.approx(axbox.y1, abs=1.0)
        # the log panel's compensated lines sit at rounding, the uncompensated at their peak
        log_lines = figures[3].axes[1].get_lines()
        assert np.max(log_lines[2].get_ydata()) < 1e-12
        assert np.max(log_lines[0].get_ydata()) == pytest.approx(3.98, abs=0.005)
    finally:
        for fig in figures:
            close(fig)


# ------------------------------------------------------------ the errata demonstrations
# Each demo's whole sentence, with its figures against docs/errata.md's (to the digits it
# prints) or against a closed form written out here.

_NUM = r"(-?\d+(?:\.\d+)?(?:e[-+]\d+)?)"


def _demo(eid, template):
    """The figures of ``run_demo(eid)``'s demo line, which must read ``template`` with
    each ``{}`` a number; checks the entry's layout too."""
    import re
    from tacan_core.study.errata import run_demo
    head, printed, corrected, demo = run_demo(eid).split("\n")
    assert head.startswith(f"{eid}  ") and printed.startswith("  printed:   ")
    assert corrected.startswith("  corrected: ") and demo.startswith("  demo:      ")
    pattern = re.escape(template).replace(re.escape("{}"), _NUM)
    m = re.fullmatch(pattern, demo.removeprefix("  demo:      "))
    assert m, (template, demo)
    return [float(g) for g in m.groups()]


def _as_doc(value, printed):
    """``value`` rounds to docs/errata.md's ``printed`` figure (half a unit of its last digit)."""
    digits = len(printed.split(".")[1]) if "." in printed else 0
    assert abs(value - float(printed)) <= 0.5 * 10.0 ** -digits * (1 + 1e-9), (value, printed)


def _level_command(h, heading, a, offset=50.0, bearing=math.pi / 3, height=30.0):
    """(Ψk, βk) [rad] of a − f for a level ship, f the section-3 centre (closed form)."""
    pk = bearing - heading
    f = np.array(h) + (offset * math.cos(pk), -offset * math.sin(pk), -height)
    d = np.array(a) - f
    return (float(_wrap(math.atan2(d[1], d[0]) - heading)),
            math.atan2(-d[2], math.hypot(d[0], d[1])))


def test_errata_e1_e15_e16_figures():
    phi, th, psi = 0.8, 0.4, 0.3
    printed, right, orth, corr = _demo("E1", (
        "at φ, θ, ψ = 0.8, 0.4, 0.3 rad: printed (10) has T1[0,1] = {}, Rx Ry Rz gives {}; "
        "printed T1 is not orthogonal (max |T1 T1ᵀ − I| = {}); corrected: {}"))
    assert printed == pytest.approx(math.sin(psi) * math.sin(th), abs=5e-7)
    assert right == pytest.approx(math.sin(psi) * math.cos(th), abs=5e-7)
    _as_doc(orth, "0.118")
    assert corr < 1e-14
    t1 = _rot("x", phi) @ _rot("y", th) @ _rot("z", psi)
    (diff,) = _demo("E15", "at φ, θ, ψ = 0.8, 0.4, 0.3 rad: max |T1 − T1⁻¹| = {}, so (8)'s T T1⁻¹ "
                           "contradicts (7)'s T T1; (9) follows from (7)")
    assert diff == pytest.approx(np.abs(t1 - t1.T).max(), abs=5e-4)
    _as_doc(diff, "1.27")
    px, py, rx_, ry_, apart = _demo("E16", "case 1: f' with X_a, Y_a is at ({}, {}), with X_h, Y_h "
                                           "at ({}, {}) (f's foot), {} m apart")
    pk = math.pi / 3 - math.pi / 6
    assert (px, py) == pytest.approx((1000 + 50 * math.cos(pk), 500 - 50 * math.sin(pk)), abs=0.005)
    assert (rx_, ry_) == pytest.approx((200 + 50 * math.cos(pk), 100 - 50 * math.sin(pk)), abs=0.005)
    assert apart == pytest.approx(math.hypot(800.0, 400.0), abs=0.05)
    _as_doc(apart, "894")


def test_errata_e2_e3_printed_gimbal_cost():
    tail = "max pointing error over case 1 (exact commands, lever arm on): "
    printed, right = _demo("E2", tail + "(15) as printed {}°, with the minus {}°")
    _as_doc(printed, "79.0")
    assert right < 1e-12
    printed, right = _demo("E3", tail + "(22) as printed {}°, with cosθ cosφ {}°")
    _as_doc(printed, "26.6")
    assert right < 1e-12


def test_errata_e4_e5_e6_azimuth_figures():
    h, k = (200.0, 100.0, -2.0), math.pi / 6
    los = math.degrees(_level_command(h, k, (1000.0, 500.0, -150.0))[0])
    printed, right, exact = _demo("E4", (
        "case 1, ship level: (3) with x_a − x_b gives {}°, with x_h − x_a {}°; the line of "
        "sight's azimuth is {}° (same magnitude, see E5 for the sign)"))
    _as_doc(printed, "-19.93")
    assert right == pytest.approx(-los, rel=1e-5) and exact == pytest.approx(los, rel=1e-5)
    _as_doc(right, "0.679")
    port, starboard, worst, none = _demo("E5", (
        "case 1: (3) evaluates to {}° (positive toward port, like P); the starboard-positive "
        "azimuth that (4) needs is {}°. Fed unturned into (13)-(15), the max pointing error over "
        "case 1 (lever arm off) is {}° instead of {}°"))
    assert port == pytest.approx(-los, rel=1e-5) and starboard == pytest.approx(los, rel=1e-5)
    _as_doc(worst, "5.29")
    cf = _Case(**CASE1_CF)
    assert none == pytest.approx(np.degrees(cf.miss(cf.centre(False), cf.centre(True)).max()), rel=1e-5)
    targets = ((1000.0, 500.0, -150.0), (-600.0, -300.0, -150.0), (200.0, 1100.0, -150.0))
    fig = _demo("E6", "ship level at case 1's h, K: " + "; ".join(
        f"target {t}: paper Ψk {{}}°, exact {{}}°, paper pointing error {{}}°" for t in targets))
    for i, t in enumerate(targets):
        paper_az, exact_az, miss = fig[3 * i: 3 * i + 3]
        az, el = _level_command(h, k, t)
        assert exact_az == pytest.approx(math.degrees(az), rel=1e-5)
        if i != 1:
            assert paper_az == pytest.approx(exact_az, rel=1e-6) and miss < 1e-9
        else:     # level ship, target above: the same elevation, azimuths apart by δ
            d = math.radians(paper_az) - az
            assert miss == pytest.approx(math.degrees(math.acos(
                math.cos(el) ** 2 * math.cos(d) + math.sin(el) ** 2)), rel=1e-5)
    _as_doc(fig[3], "66.0")
    _as_doc(fig[4], "174.0")
    _as_doc(fig[5], "106.7")


def test_errata_e7_e9_elevation_and_alpha_range():
    _, el = _level_command((200.0, 100.0, -2.0), math.pi / 6, (1000.0, 500.0, 40.0))
    printed, right, miss = _demo("E7", (
        "target (1000.0, 500.0, 40.0) below the platform: (1) gives βk = {}°, the line of sight "
        "is at {}°; paper pointing error {}°"))
    assert right == pytest.approx(math.degrees(el), rel=1e-5) and printed == pytest.approx(-right, rel=1e-9)
    assert miss == pytest.approx(-2 * math.degrees(el), rel=1e-5)     # the same azimuth
    _as_doc(printed, "4.74")
    _as_doc(miss, "9.48")
    exact_alpha, printed_alpha, miss = _demo("E9", (
        "target abaft the beam (-1000.0, 300.0, -200.0): exact α = {}°, (13) gives {}°; "
        "pointing error {}°"))
    # ship at the origin, heading 0, roll 0.1; mast straight up 10 m: f = (0, 0, −10)
    d = np.array([-1000.0, 300.0, -190.0])
    az, el = math.atan2(d[1], d[0]), math.atan2(-d[2], math.hypot(d[0], d[1]))
    t = _rot("y", el) @ _rot("z", az) @ _rot("x", 0.1).T
    alpha = math.degrees(math.atan2(-t[1, 0], t[1, 1]))
    assert exact_alpha == pytest.approx(alpha, rel=1e-5)
    assert printed_alpha == pytest.approx(alpha - 180.0, rel=1e-5)
    _as_doc(exact_alpha, "163.2")
    _as_doc(printed_alpha, "-16.8")
    _as_doc(miss, "156.2")


def test_errata_e8_arccot_range():
    right, wrong = _demo("E8", (
        "section-4 check over case 1: arccot as arctan(1/x) max |ΔΨk| = {}°; arccot with range "
        "(0, π) max |ΔΨk| = {}° (it fails whenever α < 0)"))
    assert right < 1e-12 and wrong == pytest.approx(180.0, rel=1e-9)


def test_errata_e10_displacement_variants():
    labels = ("as printed", "T1ᵀ only", "−H only", "turned by K only", "T1ᵀ and −H",
              "all three corrected")
    fig = _demo("E10", "max pointing error over case 1 (no compensation: {}°): "
                + "; ".join(f"{label}: {{}}°" for label in labels))
    for value, doc in zip(fig, ("3.98", "6.36", "4.23", "6.54", "6.49", "1.20")):
        _as_doc(value, doc)
    assert fig[-1] < 1e-11
    cf = _Case(**CASE1_CF)
    assert fig[0] == pytest.approx(np.degrees(cf.miss(cf.centre(False), cf.centre(True)).max()), rel=1e-5)


def test_errata_e11_e12_e13_displaced_and_translated_commands():
    (diff,) = _demo("E11", "case 1: βk from (16) with −H differs from (1)'s +H by up to {}°")
    _as_doc(diff, "4.03")
    product, ratio, beta = _demo("E12", (
        "case 1 at t = 0: the printed product horiz × dist = {} m² has no arc-cosine; the ratio "
        "{} gives βk = {}°, equal to (1)"))
    f = np.array([200 + 50 * math.cos(math.pi / 6), 100 - 50 * math.sin(math.pi / 6), -32.0])
    d = np.array([1000.0, 500.0, -150.0]) - f
    horiz, dist = math.hypot(d[0], d[1]), float(np.linalg.norm(d))
    assert product == pytest.approx(horiz * dist, rel=5e-4)
    assert ratio == pytest.approx(horiz / dist, abs=5e-7)
    assert beta == pytest.approx(math.degrees(math.acos(horiz / dist)), rel=1e-5)
    _as_doc(beta, "7.74")
    (diff,) = _demo("E13", "ship moving at 10 m/s turning 0.01 rad/s, 20 s of case 1: "
                           "max |Ψk'(24) − Ψk(3)| = {}°")
    assert diff < 1e-10


def test_errata_e21_translation_deltas_shrink_with_distance():
    fig = _demo("E21", (
        "max |Δα|, |Δβ|, |Δγ| of the translation compensation (exact, 10 m/s): case 1 (target "
        "~0.9 km): {}°, {}°, {}°; case 2 (~10 km): {}°, {}°, {}°: they shrink with distance"))
    for value, doc in zip(fig, ("0.234", "2.21", "0.135", "0.0067", "0.024", "0.0038")):
        _as_doc(value, doc)
    for i, geometry in enumerate((CASE1_CF, CASE2_CF)):
        cf = _Case(**geometry, speed=10.0)
        d = cf.deltas(cf.centre(False), cf.centre(False, h=cf.h0))
        assert fig[3 * i: 3 * i + 3] == pytest.approx(
            [np.degrees(np.abs(d[k]).max()) for k in ("dalpha", "dbeta", "dgamma")], rel=5e-3)


def test_errata_text_entries_and_unknown_id():
    from tacan_core.study.errata import ERRATA, run_demo
    texts = {"E14": "algebra: Ψk + (Ψk' − Ψk − K1 + K) + K1 − K = Ψk'; tacan_core evaluates "
                    "(13)-(15) at the command for h1, K1",
             "E19": "two axes cannot both be parallel to Eξ in a right-handed frame."}
    for eid, text in texts.items():
        assert _demo(eid, text) == []
    for e in ERRATA:
        assert isinstance(e.demo(), str) and e.demo()
    with pytest.raises(ValueError) as exc:
        run_demo("E0")
    assert str(exc.value) == ("erratum: unknown id 'E0'; known: "
                              + ", ".join(f"E{i}" for i in range(1, 22)))
