"""/solve contract tests against the ASGI app: fields, units, batches, flags, errors."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

import tacan_core as core
from server_support import ATOL_DEG, PAPER_SOLVE, assert_deg, client, core_solve

C = client()


def post(body, c=C, **kw):
    return c.post("/solve", json=body, **kw)


def body(**changes):
    b = copy.deepcopy(PAPER_SOLVE)
    for k, v in changes.items():
        if "." in k:
            outer, inner = k.split(".")
            b[outer][inner] = v
        else:
            b[k] = v
    return b


def check_against_core(b, out):
    sol = core_solve(b)
    assert_deg(out["command"]["azimuth_deg"], sol.azimuth)
    assert_deg(out["command"]["elevation_deg"], sol.elevation)
    assert_deg(out["gimbal"]["alpha_deg"], sol.alpha)
    assert_deg(out["gimbal"]["gamma_deg"], sol.gamma)
    assert_deg(out["gimbal"]["beta_deg"], sol.beta)
    assert_deg(out["pointing_error_deg"], sol.pointing_error)
    n = out["samples"]
    shape = () if n is None else (n,)
    for key, ref in [("platform_centre_m", sol.platform_centre), ("true_platform_centre_m", sol.true_platform_centre),
                     ("boresight", sol.boresight), ("line_of_sight", sol.line_of_sight)]:
        np.testing.assert_allclose(out[key], np.broadcast_to(ref, shape + (3,)), rtol=0, atol=1e-9)
    np.testing.assert_allclose(out["range_m"], np.broadcast_to(sol.range, shape), rtol=0, atol=1e-9)
    assert out["flags"]["zenith"] == np.broadcast_to(sol.flags.zenith, shape).tolist()
    assert out["flags"]["gimbal_lock"] == np.broadcast_to(sol.flags.gimbal_lock, shape).tolist()


def test_scalar_request_gives_scalars_equal_to_core():
    r = post(PAPER_SOLVE)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["samples"] is None
    for v in (*out["command"].values(), *out["gimbal"].values(), out["range_m"], out["pointing_error_deg"]):
        assert isinstance(v, float)
    assert len(out["platform_centre_m"]) == 3 and isinstance(out["platform_centre_m"][0], float)
    assert out["flags"] == {"zenith": False, "gimbal_lock": False}
    check_against_core(PAPER_SOLVE, out)


def test_defaults_are_lever_arm_and_exact():
    out = post(PAPER_SOLVE).json()
    explicit = post(body(lever_arm=True, model="exact")).json()
    assert out == explicit
    assert post(body(lever_arm=False)).json() != out


@pytest.mark.parametrize("lever_arm", [True, False])
@pytest.mark.parametrize("model", list(core.MODELS))
def test_models_and_lever_arm_match_core(lever_arm, model):
    b = body(lever_arm=lever_arm, model=model)
    r = post(b)
    assert r.status_code == 200, r.text
    check_against_core(b, r.json())


def test_attitude_defaults_to_zero():
    b = {"mast": PAPER_SOLVE["mast"], "ship": {"position_m": [0, 0, 0]}, "target_m": [1000, 200, -100]}
    r = post(b)
    assert r.status_code == 200, r.text
    check_against_core(b, r.json())


def test_batch_broadcasts_like_numpy():
    rng = np.random.default_rng(3)
    n = 7
    b = body(**{"ship.roll_deg": rng.uniform(-30, 30, n).tolist(), "ship.pitch_deg": rng.uniform(-5, 5, n).tolist(),
                "ship.position_m": rng.uniform(-100, 100, (n, 3)).tolist(), "ship.heading_deg": [45.0],
                "target_m": [[2000, 300, -500]]})
    r = post(b)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["samples"] == n
    assert len(out["command"]["azimuth_deg"]) == n and len(out["platform_centre_m"]) == n
    assert len(out["flags"]["zenith"]) == n
    check_against_core(b, out)


def test_batch_of_one_gives_lists():
    out = post(body(**{"ship.roll_deg": [10]})).json()
    assert out["samples"] == 1
    assert isinstance(out["gimbal"]["alpha_deg"], list) and len(out["gimbal"]["alpha_deg"]) == 1
    assert out["gimbal"]["alpha_deg"][0] == pytest.approx(post(PAPER_SOLVE).json()["gimbal"]["alpha_deg"], abs=ATOL_DEG)


def test_batch_of_targets_only():
    targets = [[1000, 500, -150], [5000, -3000, -800], [-200, 10, -20]]
    b = body(target_m=targets)
    out = post(b).json()
    assert out["samples"] == 3
    check_against_core(b, out)


def test_zenith_flag():
    # f when the ship is level: h + (S cos(P - K), -S sin(P - K), -H); aim straight up from it
    b = {"mast": {"offset_m": 0, "bearing_deg": 0, "height_m": 30}, "ship": {"position_m": [0, 0, 0]},
         "target_m": [[0, 0, -1000], [1000, 0, -1000]]}
    out = post(b).json()
    assert out["flags"]["zenith"] == [True, False]
    check_against_core(b, out)


def test_large_batch_goes_through_threadpool_path():
    n = 5000
    rng = np.random.default_rng(0)
    b = body(**{"ship.roll_deg": rng.uniform(-20, 20, n).tolist()})
    out = post(b).json()
    assert out["samples"] == n
    check_against_core(b, out)


# ------------------------------------------------------------------ errors
def assert_422(r, loc, fragment=None):
    assert r.status_code == 422, r.text
    detail = r.json()["detail"]
    assert isinstance(detail, list) and detail
    locs = [tuple(d["loc"]) for d in detail]
    assert tuple(loc) in locs, locs
    for d in detail:
        assert set(d) >= {"loc", "msg", "type"}
    if fragment:
        assert any(fragment in d["msg"] for d in detail), detail


@pytest.mark.parametrize("field,value,loc", [
    ("mast.offset_m", -1, ("body", "mast", "offset_m")),
    ("mast.height_m", -0.5, ("body", "mast", "height_m")),
    ("mast.bearing_deg", "60", ("body", "mast", "bearing_deg")),
    ("mast.offset_m", True, ("body", "mast", "offset_m")),
    ("mast.height_m", 1e300, ("body", "mast", "height_m")),
    ("ship.position_m", [1, 2], ("body", "ship", "position_m")),
    ("ship.position_m", [[1, 2, 3], [1, 2]], ("body", "ship", "position_m")),
    ("ship.position_m", [], ("body", "ship", "position_m")),
    ("ship.position_m", [1, "a", 3], ("body", "ship", "position_m")),
    ("ship.position_m", [1, True, 3], ("body", "ship", "position_m")),
    ("ship.roll_deg", [1, [2]], ("body", "ship", "roll_deg")),
    ("ship.roll_deg", None, ("body", "ship", "roll_deg")),
    ("ship.roll_deg", [1, True], ("body", "ship", "roll_deg")),
    ("ship.heading_deg", 1e7, ("body", "ship", "heading_deg")),
    ("target_m", [[1, 2, 3, 4]], ("body", "target_m")),
    ("target_m", [1e9, 0, 0], ("body", "target_m")),
    ("model", "fast", ("body", "model")),
    ("lever_arm", "yes", ("body", "lever_arm")),
])
def test_schema_errors_name_the_field(field, value, loc):
    assert_422(post(body(**{field: value})), loc)


HUGE_INT = "2" + "0" * 308  # an integer literal >= 2**1024: no float holds it


@pytest.mark.parametrize("field, literal, kind, msg", [
    # batch numbers (NumberOrList): ship.roll_deg, bound 1e6 deg
    ("roll_deg", "NaN", "finite_number", "must be a finite number"),
    ("roll_deg", "[1, [2, 3]]", "number_type", "expected a flat list of numbers"),      # ragged
    ("roll_deg", "[[1, 2], [3, 4]]", "number_type", "expected a flat list of numbers"),  # 2-D
    ("roll_deg", "[0, 3, -2e6]", "less_than_equal", "must be within ±1e+06 deg; out of range at index [2]"),
    ("roll_deg", f"[1, {2**70}]", "less_than_equal", "must be within ±1e+06 deg; out of range at index [1]"),
    ("roll_deg", f"[1.0, {HUGE_INT}]", "less_than_equal", "must be within ±1e+06 deg"),
    ("roll_deg", "[1, null]", "number_type", "expected numbers"),
    ("roll_deg", '[1, "a"]', "number_type", "expected numbers"),
    # vectors (VectorOrBatch): ship.position_m, bound 1e8 m
    ("position_m", "[1, NaN, 3]", "finite_number", "must be finite numbers"),
    ("position_m", "[1, true, 3]", "number_type", "expected numbers, got a boolean"),
    ("position_m", '[1, "a", 3]', "number_type", "expected numbers"),
    ("position_m", "[1, 2]", "vector_type", "expected [x, y, z] or a list of [x, y, z], got shape [2]"),
    ("position_m", "[[1, 2, 3], [4, 5, -2e8]]", "less_than_equal",
     "must be within ±1e+08 m; out of range at index [1, 2]"),
])
def test_batch_field_errors_have_their_type_and_message(field, literal, kind, msg):
    """docs/api.md: a 422 entry is {"type", "loc", "msg"}; the batch fields' own validators
    give pydantic's type names (finite_number, number_type, less_than_equal) or vector_type,
    and a message with the bound and unit and, for a list, the first bad index."""
    old = '"roll_deg": 10' if field == "roll_deg" else '"position_m": [200, 100, -2]'
    text = json.dumps(PAPER_SOLVE).replace(old, f'"{field}": {literal}')
    assert literal in text
    r = C.post("/solve", content=text, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    (d,) = r.json()["detail"]
    assert (d["type"], d["loc"], d["msg"]) == (kind, ["body", "ship", field], msg)


def test_missing_fields_are_named():
    r = post({"ship": {"position_m": [0, 0, 0]}})
    assert_422(r, ("body", "mast"), "required")
    b = body()
    del b["target_m"]                      # target_m or target: named once the rest is valid
    assert_422(post(b), ("body", "target_m"), "target")
    b = body()
    del b["mast"]["height_m"]
    assert_422(post(b), ("body", "mast", "height_m"), "required")


def test_unknown_field_is_refused():
    assert_422(post(body(extra=1)), ("body", "extra"))
    b = body()
    b["ship"]["rol_deg"] = 3
    assert_422(post(b), ("body", "ship", "rol_deg"))


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_numbers_are_refused(literal):
    text = json.dumps(PAPER_SOLVE).replace('"roll_deg": 10', f'"roll_deg": {literal}')
    assert literal in text
    r = C.post("/solve", content=text, headers={"content-type": "application/json"})
    assert_422(r, ("body", "ship", "roll_deg"), "finite")
    text = json.dumps(body(target_m=[[1, 2, 3], [4, 5, 6]])).replace("6]]", f"{literal}]]")
    r = C.post("/solve", content=text, headers={"content-type": "application/json"})
    assert_422(r, ("body", "target_m"), "finite")


def test_target_at_platform_centre_is_a_domain_422():
    centre = post(PAPER_SOLVE).json()["true_platform_centre_m"]
    r = post(body(target_m=centre))
    assert_422(r, ("body", "target_m"), "platform centre")
    r = post(body(target_m=[[1000, 500, -150], centre]))
    assert_422(r, ("body", "target_m"), "platform centre")


def test_batch_lengths_that_do_not_broadcast():
    r = post(body(**{"ship.roll_deg": [1, 2, 3], "ship.pitch_deg": [1, 2]}))
    assert_422(r, ("body", "ship", "pitch_deg"), "broadcast")  # the first list that disagrees
    msg = r.json()["detail"][0]["msg"]
    assert "ship.roll_deg has 3" in msg and "ship.pitch_deg has 2" in msg


def test_too_many_samples():
    small = client(max_solve_samples=4)
    assert post(body(**{"ship.roll_deg": [1, 2, 3, 4]}), c=small).status_code == 200
    assert_422(post(body(**{"ship.roll_deg": [1, 2, 3, 4, 5]}), c=small), ("body", "ship", "roll_deg"),
               "too many samples")


def test_malformed_json_is_422_and_deep_nesting_is_not_500():
    r = C.post("/solve", content=b'{"mast": ', headers={"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["detail"][0]["type"] == "json_invalid"
    deep = b"[" * 200_000 + b"]" * 200_000
    r = C.post("/solve", content=deep, headers={"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["detail"][0]["type"] == "json_invalid", r.text
    assert C.get("/health").status_code == 200


def test_wrong_content_and_method():
    assert C.post("/solve", content=b"hello", headers={"content-type": "text/plain"}).status_code == 422
    assert C.get("/solve").status_code == 405


# ------------------------------------------------------------------ the earth model and the sight
def test_wgs84_with_a_ned_ship_is_a_422_that_says_why_word_for_word():
    """docs/api.md (``earth``): "``"wgs84"`` with a NED ship is a 422". NED metres carry no
    place on the ellipsoid, so the message names the fields a geodetic ship needs and says
    that NED input is the flat model; the whole detail is checked, word for word."""
    r = post(body(earth="wgs84"))
    assert r.status_code == 422, r.text
    assert r.json()["detail"] == [{"type": "value_error", "loc": ["body", "earth"],
                                   "msg": "earth 'wgs84' needs a geodetic ship (ship.lat_deg, ship.lon_deg); "
                                          "NED metres are the flat model"}]


def test_a_ned_ship_s_sight_heights_are_minus_z():
    """docs/api.md: ``sight.antenna_alt_m`` and ``sight.target_alt_m`` are the heights of f
    and of the target; for a NED ship the frame's origin is at height 0 and z is down, so
    they are −f_z and −target_m[2] (a target below the plane has a negative height), and on
    the flat Earth the ray's clearance is the lower of the two. Scalar and batch."""
    out = post(PAPER_SOLVE).json()
    assert out["earth"] == "flat"
    f_z = out["true_platform_centre_m"][2]
    assert out["sight"]["target_alt_m"] == 150.0
    assert out["sight"]["antenna_alt_m"] == pytest.approx(-f_z, rel=1e-12)
    assert out["sight"]["clearance_m"] == pytest.approx(min(-f_z, 150.0), rel=1e-12)
    assert out["sight"]["refraction_deg"] == 0.0 and out["sight"]["below_horizon"] is False
    targets = [[1000, 500, -150], [5000, -3000, -800], [-200, 10, 20]]
    out = post(body(target_m=targets)).json()
    assert out["samples"] == 3
    assert out["sight"]["target_alt_m"] == [150.0, 800.0, -20.0]
    f_z = np.array(out["true_platform_centre_m"])[:, 2]
    np.testing.assert_allclose(out["sight"]["antenna_alt_m"], -f_z, rtol=1e-12)
    np.testing.assert_allclose(out["sight"]["clearance_m"], np.minimum(-f_z, [150.0, 800.0, -20.0]), rtol=1e-12)


def test_refraction_applies_to_a_ned_target_of_a_geodetic_ship():
    """docs/api.md: ``refraction: "4/3"`` aims at the apparent elevation, and ``target_m``
    with a geodetic ship is the target in the NED frame at the ship. The same targets given
    as ``target_m`` or, converted by pymap3d, as ``target`` lat/lon/alt must see the same
    non-zero refraction and give the same command; without refraction it is 0."""
    import pymap3d

    ship = {"lat_deg": 56.0, "lon_deg": 3.0, "alt_m": 0.0, "heading_deg": 20.0, "roll_deg": 8.0}
    mast = {"offset_m": 12, "bearing_deg": 180, "height_m": 25}
    ned = [[120000.0, 40000.0, -6000.0], [30000.0, -50000.0, -2000.0]]
    lat, lon, alt = pymap3d.ned2geodetic(*np.array(ned).T, 56.0, 3.0, 0.0)
    geo = {"lat_deg": lat.tolist(), "lon_deg": lon.tolist(), "alt_m": alt.tolist()}
    by_ned = post({"mast": mast, "ship": ship, "target_m": ned, "refraction": "4/3"})
    by_geo = post({"mast": mast, "ship": ship, "target": geo, "refraction": "4/3"})
    assert by_ned.status_code == 200 and by_geo.status_code == 200, (by_ned.text, by_geo.text)
    a, b = by_ned.json(), by_geo.json()
    assert a["earth"] == "wgs84"
    refr = np.array(a["sight"]["refraction_deg"])
    assert (refr > 0.01).all(), refr  # about 0.14 and 0.07 deg at these ranges and heights
    np.testing.assert_allclose(refr, b["sight"]["refraction_deg"], rtol=1e-9)
    np.testing.assert_allclose(a["command"]["elevation_deg"], b["command"]["elevation_deg"], rtol=1e-9)
    plain = post({"mast": mast, "ship": ship, "target_m": ned}).json()
    assert plain["sight"]["refraction_deg"] == [0.0, 0.0]
    np.testing.assert_allclose(np.array(a["command"]["elevation_deg"]) - plain["command"]["elevation_deg"],
                               refr, rtol=1e-3)  # f is 25 m from h, the targets 50 km+ away


@pytest.mark.parametrize("earth, target", [
    ("flat", {"target_m": [20000.0, 5000.0, -3000.0]}),
    ("flat", {"target": {"lat_deg": 56.3, "lon_deg": 3.2, "alt_m": 3000.0}}),
    ("wgs84", {"target": {"lat_deg": 56.3, "lon_deg": 3.2, "alt_m": 3000.0}}),
])
@pytest.mark.parametrize("field, values", [("lon_deg", [3.0, 3.1, 2.8]), ("alt_m", [12.0, 30.0, 0.0])])
def test_a_batch_in_one_ship_coordinate_is_each_ship_alone(earth, target, field, values):
    """A batch of geodetic ships that differ only in longitude, or only in height, against
    one target: a 200 whose every output equals the answer for that ship alone (once a
    422: the batch's shape came from the latitude alone)."""
    ship = {"lat_deg": 56.0, "lon_deg": 3.0, "alt_m": 12.0, "heading_deg": 30.0, "roll_deg": 4.0}
    body = {"mast": {"offset_m": 10, "bearing_deg": 180, "height_m": 25}, "earth": earth, **target}
    r = C.post("/solve", json={**body, "ship": {**ship, field: values}})
    assert r.status_code == 200, r.text[:400]
    out = r.json()
    for i, v in enumerate(values):
        alone = C.post("/solve", json={**body, "ship": {**ship, field: v}}).json()
        for group in ("command", "sight", "aircraft"):
            for k, want in alone[group].items():
                assert out[group][k][i] == pytest.approx(want, rel=1e-12, abs=1e-9), (group, k)
        assert out["range_m"][i] == pytest.approx(alone["range_m"], rel=1e-12)
