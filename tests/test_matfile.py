"""The MAT-file reader against scipy.io.loadmat (the independent implementation)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

scipy_io = pytest.importorskip("scipy.io")

from tacan_core import InputError  # noqa: E402
from tacan_core.matfile import MatStruct, read_mat  # noqa: E402

DATA = Path(__file__).parent / "data"


def _same(ours, theirs, path="") -> None:
    """Recursive comparison of our value with scipy's (squeeze_me, struct_as_record=False)."""
    if hasattr(theirs, "_fieldnames"):
        assert isinstance(ours, MatStruct), path
        assert list(ours) == list(theirs._fieldnames), path
        for k in ours:
            _same(ours[k], getattr(theirs, k), f"{path}.{k}")
    elif isinstance(theirs, str):
        assert ours == theirs, path
    elif isinstance(theirs, np.ndarray) and theirs.dtype == object:
        assert isinstance(ours, np.ndarray) and ours.shape == theirs.shape, path
        for i, (a, b) in enumerate(zip(ours.reshape(-1), theirs.reshape(-1))):
            _same(a, b, f"{path}[{i}]")
    else:
        a, b = np.asarray(ours), np.asarray(theirs)
        assert a.shape == b.shape, (path, a.shape, b.shape)
        np.testing.assert_array_equal(a, b, err_msg=path)


def test_mss_supply_file_reads_as_scipy_reads_it():
    ours = read_mat(DATA / "supply.mat")
    theirs = scipy_io.loadmat(DATA / "supply.mat", squeeze_me=True, struct_as_record=False)
    assert "vessel" in ours
    _same(ours["vessel"], theirs["vessel"], "vessel")


@pytest.mark.parametrize("compress", [False, True])
def test_synthetic_file_of_every_supported_kind(tmp_path, compress):
    rng = np.random.default_rng(3)
    contents = {
        "a": rng.normal(size=(3, 4)),
        "b": rng.normal(size=(2, 3, 4)) + 1j * rng.normal(size=(2, 3, 4)),
        "c": np.arange(12, dtype=np.int16).reshape(3, 4),
        "d": np.array([1, 2, 3], dtype=np.uint32),
        "e": np.float32(2.5),
        "f": "hello MSS",
        "g": np.array([True, False, True]),
        "s": {"x": 1.0, "y": np.arange(5.0), "name": "supply", "inner": {"z": np.eye(2)}},
        "cell": np.array([np.arange(3.0), "text", np.array([[1, 2], [3, 4]], dtype=np.int8)],
                         dtype=object),
        "big": np.arange(100_000, dtype=np.float64).reshape(100, 1000),
        "i64": np.array([-(2 ** 40), 2 ** 40], dtype=np.int64),
    }
    path = tmp_path / "x.mat"
    scipy_io.savemat(path, contents, do_compression=compress)
    ours = read_mat(path)
    theirs = scipy_io.loadmat(path, squeeze_me=True, struct_as_record=False)
    for k in contents:
        _same(ours[k], theirs[k], k)
    assert ours["b"].dtype == np.complex128 and ours["c"].dtype == np.int16
    assert ours["s"].inner.z.shape == (2, 2)


def test_struct_array_and_unsqueezed(tmp_path):
    arr = np.zeros((2,), dtype=[("p", object), ("q", object)])
    arr[0] = (1.0, "one")
    arr[1] = (np.arange(3.0), "two")
    path = tmp_path / "s.mat"
    scipy_io.savemat(path, {"arr": arr, "m": np.ones((1, 3))})
    ours = read_mat(path)
    theirs = scipy_io.loadmat(path, squeeze_me=True, struct_as_record=False)
    _same(ours["arr"], theirs["arr"], "arr")
    raw = read_mat(path, squeeze=False)
    assert raw["m"].shape == (1, 3)


def test_bad_files_name_the_field(tmp_path):
    p = tmp_path / "short.mat"
    p.write_bytes(b"MATLAB 5.0")
    with pytest.raises(InputError, match="too short") as err:
        read_mat(p, field="vessel")
    assert err.value.field == "vessel"
    p.write_bytes(b"x" * 200)
    with pytest.raises(InputError, match="endian"):
        read_mat(p)
    good = tmp_path / "g.mat"
    scipy_io.savemat(good, {"a": np.arange(1000.0)})
    data = good.read_bytes()
    (tmp_path / "cut.mat").write_bytes(data[:-500])
    with pytest.raises(InputError, match="past the end|truncated"):
        read_mat(tmp_path / "cut.mat")
    with pytest.raises(InputError, match="cannot read"):
        read_mat(tmp_path / "missing.mat")


def test_a_char_matrix_of_several_rows_reads_as_scipy_reads_it(tmp_path):
    path = tmp_path / "c.mat"
    scipy_io.savemat(path, {"names": np.array(["supply", "frigat"])})
    theirs = scipy_io.loadmat(path, squeeze_me=True)["names"]
    assert read_mat(path)["names"] == [str(x) for x in theirs] == ["supply", "frigat"]
