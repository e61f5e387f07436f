"""Design sweeps: every combination of a grid of parameters, run on dask.distributed,
kept as Parquet blocks on disk, resumable.

A sweep *spec* is a ``base`` request (a nested dict, in whatever field names the run
function understands) and a ``grid``: dotted field paths mapped to lists of values. Every
combination of the grid is one run; combination ``i`` is ``itertools.product`` order over
the grid's paths as written (the last path varies fastest). Its request is ``base`` with
each path set to its value; its row is ``run`` (the index ``i``), the grid values in
columns named by their paths, then what the run function returned (flat scalars).

Runs are grouped in *blocks* of ``block_runs`` consecutive runs; each completed block is
written once, atomically (temporary file, then rename), as ``block-NNNNNN.parquet`` in
the output directory, with the spec's digest and the package version in its metadata
(the spec itself is stored once, in ``_spec.json``, however many blocks). Running the
same spec on the same directory again skips the blocks already there, so a sweep
interrupted at any point (Ctrl-C, kill -9 of the client, a lost worker) resumes; the
table read back is the same as that of an uninterrupted run.

What this module cannot do: it knows nothing of the web or of the request's meaning.
The caller supplies a picklable ``run`` (request -> flat dict of scalars) and ``check``
(request -> None, raising :class:`~tacan_core.errors.InputError` with the request's
dotted field). It is not a scheduler: dask.distributed places, retries and balances the
runs; this module only feeds it a bounded window of runs and collects rows into blocks.
Rows are bit-for-bit reproducible only when the run itself is (fixed seeds) and every
worker runs the same build of numpy on the same kind of CPU.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import os
import sys
import threading
import time
import traceback
import tomllib
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = ["SweepSpec", "SweepSpecError", "load_spec", "parse_spec", "check_spec", "run_sweep",
           "read_results", "read_spec", "sweep_state", "interrupt_runs", "completed_blocks", "prepare_dir",
           "local_cluster", "close_cluster", "flatten", "set_path", "Progress", "DEFAULT_BLOCK_RUNS", "SPEC_FILE", "SPEC_KEYS",
           "tune_worker_malloc", "WORKER_MMAP_THRESHOLD"]

#: Runs per block (per Parquet file) unless the spec says otherwise.
DEFAULT_BLOCK_RUNS = 64
#: The spec as the engine saw it, written first into the output directory.
SPEC_FILE = "_spec.json"
#: Top-level keys a spec may have.
SPEC_KEYS = ("name", "base", "grid", "block_runs")
_BLOCK_PREFIX = "block-"
_META_SPEC = b"tacan.sweep.spec"
_META_DIGEST = b"tacan.sweep.digest"
_META_VERSION = b"tacan.version"
_META_BLOCK = b"tacan.sweep.block"


class SweepSpecError(InputError):
    """A bad sweep spec.

    ``field`` names the offending part: ``base.<path>``, ``grid["<path>"]`` or
    ``grid["<path>"][k]``; ``combination`` is the index of the first offending
    combination (None for an error of the spec's structure) and ``values`` that
    combination's grid values.
    """

    def __init__(self, field: str, reason: str, combination: int | None = None,
                 values: Mapping[str, Any] | None = None) -> None:
        self.combination = combination
        self.values = dict(values or {})
        if combination is not None:
            shown = ", ".join(f"{k}={json.dumps(v)}" for k, v in self.values.items())
            reason = f"{reason} (first in combination {combination}: {shown or 'no grid'})"
        super().__init__(field, reason)


# ------------------------------------------------------------------ spec
def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep spec (see the module docstring).

    Attributes
    ----------
    name : str
        Names the sweep in titles and listings.
    base : dict
        The request every run starts from.
    grid : dict
        Dotted path -> non-empty list of values, in the spec's order.
    block_runs : int
        Runs per block file.
    """

    name: str
    base: dict[str, Any]
    grid: dict[str, list[Any]]
    block_runs: int = DEFAULT_BLOCK_RUNS
    _digest: str = field(default="", init=False, compare=False, repr=False)

    @property
    def runs(self) -> int:
        """Number of combinations (product of the grid's lengths; 1 for an empty grid)."""
        return math.prod(len(v) for v in self.grid.values())

    @property
    def blocks(self) -> int:
        return -(-self.runs // self.block_runs)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "base": self.base, "grid": self.grid, "block_runs": self.block_runs}

    @property
    def digest(self) -> str:
        """SHA-256 of what decides the rows (base, grid, block size; not the name); computed
        once (a base with a recorded motion of megabytes takes a tenth of a second)."""
        if not self._digest:
            object.__setattr__(self, "_digest", hashlib.sha256(_canonical(
                {"base": self.base, "grid": self.grid, "block_runs": self.block_runs}).encode()).hexdigest())
        return self._digest

    def values(self, i: int) -> dict[str, Any]:
        """The grid values of combination ``i`` (0 <= i < runs), path -> value."""
        if not 0 <= i < self.runs:
            raise IndexError(f"combination {i} out of range(0, {self.runs})")
        out: dict[str, Any] = {}
        for path in reversed(list(self.grid)):
            vals = self.grid[path]
            i, k = divmod(i, len(vals))
            out[path] = vals[k]
        return dict(reversed(list(out.items())))

    def request(self, i: int) -> dict[str, Any]:
        """The request of combination ``i``: ``base`` with every grid path set."""
        return _request(self.base, self.values(i))

    def iter_values(self) -> Iterator[dict[str, Any]]:
        """Every combination's grid values, in run order."""
        paths = list(self.grid)
        for combo in itertools.product(*self.grid.values()):
            yield dict(zip(paths, combo))


def set_path(obj: dict[str, Any], path: str, value: Any) -> None:
    """Set ``obj[a][b][c] = value`` for ``path = "a.b.c"``, creating missing objects.

    Raises
    ------
    SweepSpecError
        A part of the path exists and is not an object.
    """
    parts = path.split(".")
    cur = obj
    for depth, key in enumerate(parts[:-1]):
        nxt = cur.get(key)
        if nxt is None:
            nxt = cur[key] = {}
        elif not isinstance(nxt, dict):
            where = ".".join(parts[:depth + 1])
            raise SweepSpecError(f'grid["{path}"]', f"base.{where} is {json.dumps(nxt)}, not an object")
        else:
            nxt = cur[key] = dict(nxt)
        cur = nxt
    cur[parts[-1]] = value


def _request(base: dict[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    req = json.loads(json.dumps(base))  # a deep copy of plain JSON data
    for path, value in values.items():
        set_path(req, path, json.loads(json.dumps(value)))
    return req


def _plain(where: str, value: Any) -> Any:
    """Refuse what is not JSON data (TOML dates, NaN), so every spec has one canonical form."""
    if isinstance(value, dict):
        return {str(k): _plain(f"{where}.{k}", v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(f"{where}[{i}]", v) for i, v in enumerate(value)]
    if isinstance(value, float) and not math.isfinite(value):
        raise SweepSpecError(where, "must be a finite number")
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise SweepSpecError(where, f"must be JSON data (number, string, bool, list, object), "
                                f"got {type(value).__name__}")


def _as_floats(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _as_floats(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_as_floats(x) for x in v]
    return float(v) if isinstance(v, int) and not isinstance(v, bool) else v


def parse_spec(obj: Any, name: str = "sweep", max_runs: int | None = None) -> SweepSpec:
    """Check a spec's structure and build a :class:`SweepSpec`.

    Parameters
    ----------
    obj : dict
        ``{"name"?, "base", "grid", "block_runs"?}``.
    name : str
        The name when ``obj`` has none.
    max_runs : int, optional
        Refuse grids with more combinations.

    Raises
    ------
    SweepSpecError
        Naming the offending key: unknown top-level key, a grid path that is not a
        dotted name, an empty or non-list value list, overlapping paths, too many runs.
        (The values themselves are checked by :func:`check_spec`.)
    """
    if not isinstance(obj, dict):
        raise SweepSpecError("spec", "must be an object with base and grid")
    unknown = [k for k in obj if k not in SPEC_KEYS]
    if unknown:
        raise SweepSpecError(str(unknown[0]), f"unknown key; a spec has {', '.join(SPEC_KEYS)}")
    base = obj.get("base", {})
    if not isinstance(base, dict):
        raise SweepSpecError("base", "must be an object (a /simulate request)")
    base = _plain("base", base)
    grid_in = obj.get("grid", {})
    if not isinstance(grid_in, dict):
        raise SweepSpecError("grid", "must be an object: dotted field path -> list of values")
    grid: dict[str, list[Any]] = {}
    for path, vals in grid_in.items():
        where = f'grid["{path}"]'
        if not isinstance(path, str) or not path or any(not p.strip() or p != p.strip()
                                                        for p in path.split(".")):
            raise SweepSpecError(where, "must be a dotted field path such as mast.height_m")
        if not isinstance(vals, list) or not vals:
            raise SweepSpecError(where, "must be a non-empty list of values")
        vals = _plain(where, vals)
        seen: set[str] = set()
        for k, v in enumerate(vals):
            c = _canonical(_as_floats(v))  # 20 and 20.0 are the same run
            if c in seen:
                raise SweepSpecError(f"{where}[{k}]", f"repeats the value {c}")
            seen.add(c)
        grid[path] = vals
    paths = sorted(grid)
    for a, b in zip(paths, paths[1:]):
        if b.startswith(a + "."):
            raise SweepSpecError(f'grid["{b}"]', f'overlaps grid["{a}"]; give one or the other')
    spec_name = obj.get("name", name)
    if not isinstance(spec_name, str) or not spec_name.strip():
        raise SweepSpecError("name", "must be a non-empty string")
    block_runs = obj.get("block_runs", DEFAULT_BLOCK_RUNS)
    if isinstance(block_runs, bool) or not isinstance(block_runs, int) or not 1 <= block_runs <= 1_000_000:
        raise SweepSpecError("block_runs", f"must be an integer in [1, 1000000], got {block_runs!r}")
    spec = SweepSpec(name=spec_name.strip(), base=base, grid=grid, block_runs=block_runs)
    if max_runs is not None and spec.runs > max_runs:
        sizes = " x ".join(f"{len(v)} ({k})" for k, v in grid.items())
        raise SweepSpecError("grid", f"{spec.runs} runs = {sizes} exceeds the limit of {max_runs}")
    return spec


def load_spec(path: str | os.PathLike[str], max_runs: int | None = None) -> SweepSpec:
    """Read a spec from a ``.toml`` or ``.json`` file (by suffix; TOML otherwise).

    Raises
    ------
    SweepSpecError
        The file cannot be read or parsed (field ``spec``), or its structure is bad.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SweepSpecError("spec", f"cannot read {p}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise SweepSpecError("spec", f"{p} is not UTF-8 text (byte {exc.object[exc.start]:#04x} at offset "
                                     f"{exc.start})") from None
    try:
        obj = json.loads(text) if p.suffix.lower() == ".json" else tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        raise SweepSpecError("spec", f"{p} is not valid {'JSON' if p.suffix.lower() == '.json' else 'TOML'}: {exc}") \
            from None
    return parse_spec(obj, name=p.stem, max_runs=max_runs)


def _grid_field(spec: SweepSpec, wire_field: str) -> str:
    """The spec's name for a request field: the grid path it lies under, or base.<field>."""
    for path in spec.grid:
        if wire_field == path or wire_field.startswith(path + ".") or path.startswith(wire_field + "."):
            return f'grid["{path}"]'
    return f"base.{wire_field}" if wire_field else "base"


def check_spec(spec: SweepSpec, check: Callable[[dict[str, Any]], Any], time_limit_s: float | None = None) -> None:
    """Run ``check`` on every combination's request, stopping at the first bad one.

    Parameters
    ----------
    spec : SweepSpec
    check : callable
        Request -> None, raising ``InputError`` with the request's dotted field.
    time_limit_s : float, optional
        Give up once checking has taken longer than this [s] (measured between
        combinations, so one combination's check is the overshoot).

    Raises
    ------
    SweepSpecError
        Naming the grid path (or base field) of the offending request field, the reason,
        and the first offending combination; or ``grid`` when the check ran out of time.
    """
    t0 = time.monotonic()
    for i, values in enumerate(spec.iter_values()):
        if time_limit_s is not None and i and time.monotonic() - t0 > time_limit_s:
            raise SweepSpecError("grid", f"checking every combination takes more than {time_limit_s:g} s "
                                         f"({i} of {spec.runs} checked); give fewer combinations or a "
                                         "smaller base")
        try:
            check(_request(spec.base, values))
        except SweepSpecError as exc:
            raise SweepSpecError(exc.field, exc.reason, i, values) from None
        except InputError as exc:
            where = _grid_field(spec, exc.field)
            named = not exc.field or where in (f'grid["{exc.field}"]', f"base.{exc.field}")
            raise SweepSpecError(where, exc.reason if named else f"{exc.field}: {exc.reason}", i, values) from None


# ------------------------------------------------------------------ rows and blocks
def flatten(obj: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested objects as one level, keys joined with dots: ``{"a": {"b": 1}} -> {"a.b": 1}``."""
    out: dict[str, Any] = {}
    for k, v in obj.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _grid_type(values: Sequence[Any]):
    """One Arrow type for a grid column, from all its values (so every block agrees)."""
    import pyarrow as pa

    if all(isinstance(v, bool) for v in values):
        return pa.bool_(), lambda v: v
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return pa.int64(), lambda v: v
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return pa.float64(), float
    if all(isinstance(v, str) for v in values):
        return pa.string(), lambda v: v
    return pa.string(), _canonical  # objects, lists, mixtures: canonical JSON text


def _block_table(spec: SweepSpec, block: int, rows: Mapping[int, Mapping[str, Any]]):
    """The Arrow table of one block: run, grid columns, then the run's outputs."""
    import pyarrow as pa

    runs = sorted(rows)
    cols: dict[str, Any] = {"run": pa.array(runs, pa.int64())}
    for path, vals in spec.grid.items():
        typ, conv = _grid_type(vals)
        cols[path] = pa.array([conv(spec.values(i)[path]) for i in runs], typ)
    names: list[str] = []
    for i in runs:
        for k in rows[i]:
            if k not in names and k not in cols:
                names.append(k)
    for k in names:
        vals = [rows[i].get(k) for i in runs]
        if all(v is None for v in vals):
            cols[k] = pa.array(vals, pa.null())  # promoted to the other blocks' type on reading
        elif all(v is None or type(v) is float for v in vals):
            cols[k] = pa.array(vals, pa.float64())
        else:
            cols[k] = pa.array(vals)
    meta = {_META_DIGEST: spec.digest.encode(), _META_VERSION: _version().encode(),
            _META_BLOCK: str(block).encode()}  # the spec itself is in SPEC_FILE, once
    return pa.table(cols).replace_schema_metadata(meta)


def _version() -> str:
    from .._version import __version__

    return __version__


def _block_path(out: Path, block: int) -> Path:
    return out / f"{_BLOCK_PREFIX}{block:06d}.parquet"


def _write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    try:
        write(tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _write_block(out: Path, spec: SweepSpec, block: int, rows: Mapping[int, Mapping[str, Any]]) -> Path:
    import pyarrow.parquet as pq

    table = _block_table(spec, block, rows)
    path = _block_path(out, block)
    _write_atomic(path, lambda tmp: pq.write_table(table, tmp))
    return path


def claim_dir(out: Path, spec_file: str, text: str, holds: Callable[[Any], bool],
              refusal: Callable[[Path], InputError]) -> None:
    """Create the results directory ``out`` with a study's spec in it, or check that it
    holds this very study (a sweep's, an operability study's).

    Parameters
    ----------
    out : Path
        The directory (created with its parents when missing).
    spec_file : str
        The spec file's name in ``out``.
    text : str
        What that file holds, written atomically when it is not there yet.
    holds : callable
        The JSON of a file already there -> whether it is this study's spec (an
        unreadable or malformed file is not).
    refusal : callable
        The file's path -> the :class:`InputError` raised when it is another study's.
    """
    out.mkdir(parents=True, exist_ok=True)
    path = out / spec_file
    if path.exists():
        try:
            same = holds(json.loads(path.read_text(encoding="utf-8")))
        except (OSError, ValueError, InputError):
            same = False
        if not same:
            raise refusal(path)
    else:
        _write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def prepare_dir(out: Path, spec: SweepSpec) -> None:
    """Create ``out`` with the spec in it, or check that it holds this very spec."""
    claim_dir(out, SPEC_FILE, json.dumps(spec.as_dict(), allow_nan=False) + "\n",  # one line: a large base is not inflated
              lambda old: parse_spec(old).digest == spec.digest,
              lambda path: SweepSpecError("out", f"{out} holds another sweep ({path} differs in base, grid or "
                                                 "block_runs); choose another directory or remove it"))


def completed_blocks(out: str | os.PathLike[str], spec: SweepSpec) -> set[int]:
    """Indices of the block files in ``out`` that belong to ``spec`` (by digest)."""
    import pyarrow.parquet as pq

    done: set[int] = set()
    digest = spec.digest.encode()
    for p in Path(out).glob(f"{_BLOCK_PREFIX}*.parquet"):
        try:
            block = int(p.stem[len(_BLOCK_PREFIX):])
            meta = pq.read_schema(p).metadata or {}
        except (ValueError, OSError):
            continue
        if meta.get(_META_DIGEST) == digest and 0 <= block < spec.blocks:
            done.add(block)
    return done


def read_spec(out: str | os.PathLike[str]) -> SweepSpec:
    """The spec of the sweep in ``out`` (its ``_spec.json``)."""
    return parse_spec(json.loads((Path(out) / SPEC_FILE).read_text(encoding="utf-8")))


def read_results(out: str | os.PathLike[str], spec: SweepSpec | None = None):
    """The sweep's table so far: every completed block of ``out``, in run order.

    Parameters
    ----------
    out : path
        The sweep's directory.
    spec : SweepSpec, optional
        Its spec, when the caller has it already (otherwise read from ``_spec.json``).

    Returns
    -------
    pyarrow.Table
        Columns ``run``, the grid paths, then the run outputs; the spec (from
        ``_spec.json``), its digest and the version in the schema metadata. Empty (no
        rows) when no block is complete. Blocks written by earlier versions, which
        carried the whole spec in their own metadata, read the same.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    out = Path(out)
    spec = read_spec(out) if spec is None else spec
    tables = [pq.read_table(_block_path(out, b)) for b in sorted(completed_blocks(out, spec))]
    meta = {_META_SPEC: _canonical(spec.as_dict()).encode(), _META_DIGEST: spec.digest.encode(),
            _META_VERSION: (tables[0].schema.metadata or {}).get(_META_VERSION, _version().encode())
            if tables else _version().encode()}
    if not tables:
        return pa.table({"run": pa.array([], pa.int64()),
                         **{p: pa.array([], _grid_type(v)[0]) for p, v in spec.grid.items()}}
                        ).replace_schema_metadata(meta)
    table = pa.concat_tables([t.replace_schema_metadata(None) for t in tables], promote_options="permissive")
    return table.replace_schema_metadata(meta)


def sweep_state(out: str | os.PathLike[str], spec: SweepSpec | None = None) -> dict[str, Any]:
    """Runs and blocks done in ``out`` (from the files alone; ``spec`` as in :func:`read_results`)."""
    out = Path(out)
    spec = read_spec(out) if spec is None else spec
    done = completed_blocks(out, spec)
    runs_done = sum(min(spec.block_runs, spec.runs - b * spec.block_runs) for b in done)
    return {"name": spec.name, "runs": spec.runs, "runs_done": runs_done, "blocks": spec.blocks,
            "blocks_done": len(done)}


# ------------------------------------------------------------------ progress
class Progress:
    """A one-line progress bar on a stream: runs done, runs/s and time left.

    On a terminal the line is redrawn in place; otherwise a line is printed every
    ``every_s`` seconds and at the end. The rate counts only the runs of this session.
    """

    def __init__(self, total: int, done: int = 0, stream: Any = None, every_s: float = 5.0,
                 label: str = "sweep") -> None:
        self.total, self.done, self.start_done = total, done, done
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every_s = 0.2 if self.tty else every_s
        self.label = label
        self.t0 = time.monotonic()
        self.last = -math.inf

    @staticmethod
    def _clock(s: float) -> str:
        if not math.isfinite(s):
            return "?"
        s = int(round(s))
        return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"

    def line(self) -> str:
        elapsed = time.monotonic() - self.t0
        new = self.done - self.start_done
        rate = new / elapsed if elapsed > 0 and new else 0.0
        left = (self.total - self.done) / rate if rate else math.inf
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(24 * frac) + "." * (24 - int(24 * frac))
        return (f"{self.label} [{bar}] {self.done}/{self.total} runs ({100 * frac:.0f}%), "
                f"{rate:.2f} runs/s, {self._clock(left)} left, {self._clock(elapsed)} elapsed")

    def update(self, done: int, force: bool = False) -> None:
        self.done = done
        now = time.monotonic()
        if force or now - self.last >= self.every_s:
            self.last = now
            if self.tty:
                self.stream.write("\r" + self.line() + "\x1b[K")
            else:
                self.stream.write(self.line() + "\n")
            self.stream.flush()

    def close(self) -> None:
        self.update(self.done, force=True)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


# ------------------------------------------------------------------ running
def local_cluster(workers: int | None = None):
    """A ``distributed.LocalCluster`` of ``workers`` processes (default: every core), one
    thread each (numpy runs single-threaded here; a process per core avoids the GIL), on
    loopback only, without the dashboard (its HTTP port is any free one).

    Its processes log only critical messages: a run's failure comes back to the client as
    its exception, a lost worker's runs are redone elsewhere, and the heartbeat errors a
    worker may log while the cluster closes are noise."""
    import logging

    from distributed import LocalCluster

    return LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                        host="127.0.0.1", dashboard_address=None, silence_logs=logging.CRITICAL,
                        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})


def close_cluster(cluster: Any) -> None:
    """Close a :func:`local_cluster`, riding over one race of distributed's own.

    ``SpecCluster._update_worker_status`` looks a removed worker up by its address in the
    cluster's copy of the scheduler's worker table; a worker that registered while the
    cluster was subscribing to those updates is not in that copy, so when it is removed (a
    sweep's cancel kills a busy worker) the cluster's watcher fails with a ``KeyError``
    that ``close`` raises, after the scheduler and the workers have been closed
    (https://github.com/dask/distributed/issues/5407). That ``KeyError`` is dropped; any
    other error is raised.
    """
    try:
        cluster.close()
    except KeyError as exc:
        frames = traceback.extract_tb(exc.__traceback__)
        if not frames or frames[-1].name != "_update_worker_status":
            raise


@contextlib.contextmanager
def dask_client(client: Any = None, scheduler: str | None = None, workers: int | None = None):
    """``client`` itself when given; otherwise a ``distributed.Client`` of ``scheduler`` (an
    address), else of a :func:`local_cluster` of ``workers`` processes, closed on leaving
    the block (and the local cluster with it)."""
    if client is not None:
        yield client
        return
    from distributed import Client

    own = Client(scheduler) if scheduler else Client(local_cluster(workers))
    try:
        yield own
    finally:
        cluster = own.cluster
        own.close()
        if cluster is not None and not scheduler:
            close_cluster(cluster)


class VersionMismatch(RuntimeError):
    """A worker runs another version of the package than the client (rows would differ)."""


#: glibc's ``mallopt`` parameters M_TRIM_THRESHOLD, M_TOP_PAD and M_MMAP_THRESHOLD (malloc.h).
_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3
#: Blocks up to this size [bytes] come from the heap in a worker: glibc's largest mmap
#: threshold on 64-bit (HEAP_MAX_SIZE / 2), a 10^6-sample column (8 MB) well inside it.
WORKER_MMAP_THRESHOLD = 32 * 2 ** 20
#: Free memory [bytes] at the top of a worker's heap that it keeps for its next run
#: instead of giving it back (glibc's M_TRIM_THRESHOLD): a design run's heap peaks near
#: 60 MB above what the worker holds between runs.
WORKER_TRIM_THRESHOLD = 256 * 2 ** 20
#: glibc's M_TOP_PAD in a worker [bytes]: a thread's arena keeps its free heaps (of at most
#: 64 MiB each) instead of unmapping them (glibc's heap_trim keeps a heap while its free
#: space is below this pad), and the main heap grows this much at a time.
WORKER_TOP_PAD = 64 * 2 ** 20
#: The value dask's nanny gives MALLOC_TRIM_THRESHOLD_ (``distributed.nanny.pre-spawn-environ``).
_NANNY_TRIM_THRESHOLD = "65536"
_malloc_tuned: list[bool] = []


def tune_worker_malloc() -> bool:
    """Give this process back glibc's large-block reuse that dask's nanny takes away.

    dask's nanny starts every worker with ``MALLOC_TRIM_THRESHOLD_=65536`` (its
    ``distributed.nanny.pre-spawn-environ``), and glibc turns off its dynamic mmap
    threshold when that variable is set (mallopt(3), M_MMAP_THRESHOLD: "setting any of
    M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_THRESHOLD, M_MMAP_MAX disables the dynamic
    adjustment"). Every array above the static 128 KiB is then a fresh ``mmap``, faulted
    in page by page and unmapped when freed: a 30 000-sample run allocates hundreds of
    such arrays, and ran about 1.5-2x slower in a worker than in a plain process. This
    sets M_MMAP_THRESHOLD to :data:`WORKER_MMAP_THRESHOLD` (what the dynamic rule would
    reach), once per process, where ``MALLOC_TRIM_THRESHOLD_`` is set (a process without
    it keeps glibc's dynamic threshold) and ``MALLOC_MMAP_THRESHOLD_`` is not (the
    user's choice wins), on glibc only.

    Where ``MALLOC_TRIM_THRESHOLD_`` is the nanny's own 65536 it also sets M_TRIM_THRESHOLD
    to :data:`WORKER_TRIM_THRESHOLD` and M_TOP_PAD to :data:`WORKER_TOP_PAD`: with the
    nanny's, the heap's free top was given back after every run and faulted in again by
    the next, and so were the heaps of the arena of the thread a task runs in (dask runs
    tasks in a thread pool; glibc unmaps such a heap once it is free): about 7 000 page
    faults and 15 % of a design run's CPU. A worker now keeps up to 256 MiB of free main
    heap and its threads' free heaps for its next run, so it holds about its largest
    run's peak between runs. Another value of the variable (the user's) is left alone.

    Returns True when the mmap threshold was set (now or by an earlier call).
    """
    if _malloc_tuned:
        return _malloc_tuned[0]
    done = False
    trim = os.environ.get("MALLOC_TRIM_THRESHOLD_")
    if trim is not None and "MALLOC_MMAP_THRESHOLD_" not in os.environ:
        try:
            if os.confstr("CS_GNU_LIBC_VERSION"):
                import ctypes
                libc = ctypes.CDLL(None)
                done = libc.mallopt(_M_MMAP_THRESHOLD, WORKER_MMAP_THRESHOLD) == 1
                if done and trim.strip() == _NANNY_TRIM_THRESHOLD:
                    libc.mallopt(_M_TRIM_THRESHOLD, WORKER_TRIM_THRESHOLD)
                    libc.mallopt(_M_TOP_PAD, WORKER_TOP_PAD)
        except (AttributeError, OSError, ValueError):
            done = False
    _malloc_tuned.append(done)
    return done


def _run_block(run: Callable[[dict[str, Any]], dict[str, Any]], base: dict[str, Any],
               items: list[tuple[int, dict[str, Any]]], version: str) -> list[tuple[int, dict[str, Any]]]:
    """A dask task: the rows of some runs (index, grid values) of one sweep (in a worker
    whose malloc :func:`tune_worker_malloc` has set)."""
    tune_worker_malloc()
    if _version() != version:
        raise VersionMismatch(f"a worker has tacan-platform {_version()}, the client {version}; install the "
                              "same version on every worker")
    return [(i, dict(run(_request(base, values)))) for i, values in items]


def run_sweep(spec: SweepSpec, run: Callable[[dict[str, Any]], Mapping[str, Any]], out: str | os.PathLike[str],
              *, check: Callable[[dict[str, Any]], Any] | None = None, client: Any = None,
              scheduler: str | None = None, workers: int | None = None, runs_per_task: int = 1,
              progress: Progress | bool | None = None, stop: threading.Event | None = None,
              on_block: Callable[[int, int], None] | None = None, interrupt: bool = False):
    """Run every combination of ``spec`` not already in ``out``; return the whole table.

    Parameters
    ----------
    spec : SweepSpec
    run : callable
        Picklable: request dict -> flat mapping of scalars (the row's outputs). A pure
        function of the request (fixed seeds) for reproducible rows.
    out : path
        Output directory: ``_spec.json`` and one ``block-NNNNNN.parquet`` per block.
    check : callable, optional
        Request -> None, raising ``InputError``; run on every combination before anything
        runs (see :func:`check_spec`).
    client : distributed.Client, optional
        Use this client (and its cluster). Otherwise ``scheduler`` (an address such as
        ``tcp://host:8786``) is connected to, or, when neither is given, a
        ``LocalCluster`` of ``workers`` processes (default: every core), one thread each,
        is started and closed again.
    runs_per_task : int
        Runs per dask task (more amortise the scheduler's overhead on very short runs).
    progress : Progress or bool, optional
        A progress bar (True: on stderr).
    stop : threading.Event, optional
        Set it to stop early: pending runs are cancelled, completed blocks stay.
    on_block : callable, optional
        Called as ``on_block(block, runs_done)`` after each block file is written.
    interrupt : bool
        When ``stop`` is set, also stop the runs already executing (dask cannot cancel a
        running task): the worker processes are killed and their nanny starts them
        again (:func:`interrupt_runs`). Off by default, since on a shared cluster this
        also redoes other clients' tasks of those workers.

    Returns
    -------
    pyarrow.Table
        :func:`read_results` of ``out`` (partial if stopped).

    Raises
    ------
    SweepSpecError
        The spec is bad (before anything runs), or ``out`` holds another sweep.
    """
    out = Path(out)
    if check is not None:
        check_spec(spec, check)
    prepare_dir(out, spec)
    done_blocks = completed_blocks(out, spec)
    todo = [b for b in range(spec.blocks) if b not in done_blocks]
    runs_done = spec.runs - sum(min(spec.block_runs, spec.runs - b * spec.block_runs) for b in todo)
    bar = Progress(spec.runs, runs_done) if progress is True else (progress or None)
    if bar is not None:
        bar.total, bar.done, bar.start_done = spec.runs, runs_done, runs_done
    if todo and not (stop is not None and stop.is_set()):
        with dask_client(client, scheduler, workers) as client:
            _feed(client, spec, run, out, todo, runs_per_task, bar, stop, on_block, runs_done, interrupt=interrupt)
    if bar is not None:
        bar.close()
    return read_results(out)


def _feed(client, spec, run, out, todo, runs_per_task, bar, stop, on_block, runs_done, interrupt=False) -> None:
    """Submit the runs of the blocks ``todo`` in a bounded window; write blocks as they fill."""
    from distributed import as_completed

    runs_per_task = max(1, int(runs_per_task))
    nthreads = sum(client.nthreads().values()) or 1
    window = max(8, 4 * nthreads)  # tasks in flight: keeps every worker busy, bounds memory

    def tasks() -> Iterator[tuple[int, list[tuple[int, dict[str, Any]]]]]:
        for b in todo:
            lo, hi = b * spec.block_runs, min(spec.runs, (b + 1) * spec.block_runs)
            for start in range(lo, hi, runs_per_task):
                yield b, [(i, spec.values(i)) for i in range(start, min(hi, start + runs_per_task))]

    if bar is not None:
        bar.t0 = time.monotonic()  # the rate counts from the first submitted run, not the cluster's start
    source = tasks()
    pending: dict[int, dict[int, dict[str, Any]]] = {}
    need = {b: min(spec.block_runs, spec.runs - b * spec.block_runs) for b in todo}
    block_of: dict[Any, int] = {}
    ac = as_completed(loop=client.loop)
    in_flight = 0

    def submit_more() -> None:
        nonlocal in_flight
        while in_flight < window:
            nxt = next(source, None)
            if nxt is None:
                return
            b, items = nxt
            fut = client.submit(_run_block, run, spec.base, items, _version(), pure=False)
            block_of[fut.key] = b
            ac.add(fut)
            in_flight += 1

    finished = threading.Event()

    def watch_stop() -> None:  # wakes the loop below when ``stop`` is set (it blocks on results)
        while not finished.is_set():
            if stop.wait(0.05):
                with ac.lock:
                    futures = list(ac.futures)
                if interrupt:
                    interrupt_runs(client, futures)
                else:
                    _cancel(client, futures)
                return

    watcher = None
    if stop is not None:
        watcher = threading.Thread(target=watch_stop, name="tacan-sweep-stop", daemon=True)
        watcher.start()
    submit_more()
    try:
        for fut in ac:
            in_flight -= 1
            if stop is not None and stop.is_set():
                break
            b = block_of.pop(fut.key)
            rows = fut.result()
            fut.release()
            slot = pending.setdefault(b, {})
            for i, row in rows:
                slot[i] = row
            runs_done += len(rows)
            if len(slot) == need[b]:
                _write_block(out, spec, b, pending.pop(b))
                if on_block is not None:
                    on_block(b, runs_done)
            if bar is not None:
                bar.update(runs_done)
            submit_more()
    finally:
        finished.set()
        if watcher is not None and stop.is_set():
            watcher.join(30)  # the interrupted runs are stopped when this returns
        _cancel(client, list(ac.futures))
        ac.clear()


def _process_gone(pid: int) -> bool:
    """Whether process ``pid`` has exited: absent, or a zombie its parent has not reaped."""
    if not os.path.isdir("/proc"):  # no procfs: ask the kernel (a zombie counts as alive)
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        except OSError:
            return False
        return False
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            data = f.read()
    except OSError:
        return True
    return data.rsplit(b")", 1)[-1].split()[:1] in ([b"Z"], [b"X"])


def _cancel(client: Any, futures: Sequence[Any]) -> None:
    """Cancel ``futures`` in one request to the scheduler (``Future.cancel`` makes one
    round trip each, seconds for a window of them on a loaded machine); nothing when the
    client is closed or its scheduler lost (then nothing runs for it any more)."""
    if not futures:
        return
    try:
        client.cancel(list(futures))
    except Exception:
        pass


def interrupt_runs(client: Any, futures: Sequence[Any], timeout_s: float = 10.0) -> list[str]:
    """Cancel ``futures`` and stop those of them already running.

    Dask cancels a pending task but lets a running one finish. On this client's own
    ``LocalCluster`` every worker process is killed outright (SIGKILL), first, so that the
    runs stop at once, and its nanny starts a fresh one, as after any lost worker: all of
    them, since a worker that finished a run between a look at the scheduler and the kill
    may have started another one (the cluster is the sweep's while it runs); the futures
    are then cancelled in one request, long before a fresh worker (a new process) has
    registered with the scheduler. The workers of another
    cluster (a scheduler address) that are running one of ``futures`` are restarted
    through their nanny instead (``Client.restart_workers``: a grace period of about
    ``timeout_s`` before their process is killed); one without a nanny finishes its task.

    Returns
    -------
    list of str
        The addresses of the workers stopped.
    """
    import signal

    nannies = {getattr(n, "worker_address", None): n for n in getattr(client.cluster, "workers", {}).values()}
    keys = {f.key for f in futures}
    busy: list[str] = []
    if not nannies:
        try:
            busy = [addr for addr, running in client.processing().items() if keys.intersection(running)]
        except Exception:  # a lost scheduler: nothing is running for us any more
            busy = []
    killed, pids = [], []
    for addr, nanny in nannies.items():
        pid = getattr(nanny, "pid", None)
        if addr and pid:
            try:
                os.kill(pid, signal.SIGKILL)  # our own child: the nanny restarts it
                killed.append(addr)
                pids.append(pid)
            except OSError:
                pass
    _cancel(client, futures)
    # SIGKILL is delivered at once, but a large process takes a moment to leave: return
    # only once every killed process has exited (a zombie or gone), at most timeout_s.
    deadline = time.monotonic() + timeout_s
    while pids and time.monotonic() < deadline:
        pids = [p for p in pids if not _process_gone(p)]
        if pids:
            time.sleep(0.01)
    if busy:
        try:
            client.restart_workers(busy, timeout=timeout_s, raise_for_error=False)
        except Exception:  # no nanny: the task runs to its end
            pass
    return killed + busy
