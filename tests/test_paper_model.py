"""The paper's printed model: its closed forms against the matrix form, its command angles
against the exact ones where both hold, and the case-1 figures of docs/paper.md."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from tacan_core import SCENARIOS, ShipState, frames, paper, solve
from tacan_core.reproduce import reproduction, section4_check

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
    from tacan_core import exact
    from tacan_core._xp import SCALAR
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
    from tacan_core.errata import ERRATA, run_demo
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
    from tacan_core.reproduce import reproduce_case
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
    from tacan_core import reproduce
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
    from tacan_core.reproduce import format_markdown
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
    from tacan_core import reproduce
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
                assert [ln.get_label() for ln in got] == [label for label, _ in lines]
                assert [ln.get_linestyle() for ln in got][:4] == styles[:len(got)]
                for ln, (_, y) in zip(got, lines):
                    np.testing.assert_array_equal(ln.get_xdata(), cf.t)
                    if y is not None:
                        np.testing.assert_allclose(ln.get_ydata(), y, rtol=0, atol=1e-11)
                    if log:
                        assert np.min(ln.get_ydata()) >= 1e-17
                legend = ax.get_legend()
                assert [tx.get_text() for tx in legend.get_texts()] == [label for label, _ in lines]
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
