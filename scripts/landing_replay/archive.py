"""Reading a landing-fsi run archive.

The archive is streamed record by record (`mcap_read`, which trusts no
length in the file), never through its index, so a file cut short by a
killed run yields every whole chunk before the cut; chunks are decompressed
on a small thread pool.
Per-step topics are decoded column-wise with Arrow's JSON reader under the
JSON Schemas embedded in the file; of /free_surface only η near the platform
is decoded (φ and φ̇ are most of the file and are not shown).
"""

from __future__ import annotations

import io
import json
import os
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.json as pj
from . import FORMAT_VERSIONS, mcap_read, readable_versions
from .reader import ArchiveError
from .mcap_read import Attachment, Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema

MAGIC = b"\x89MCAP0\r\n"
PROFILE = "landing-fsi"
METADATA_NAME = "landing-fsi"
CONFIG_ATTACHMENT = "config.json"
MESH = "/mesh"
SUMMARY = "/summary"
FREE_SURFACE = "/free_surface"
EVENTS = "/events"


@dataclass
class Series:
    """One per-step topic: a row per replayed step, a column per field."""

    topic: str
    log_time: np.ndarray  # int64 ns (= step × Δt)
    step: np.ndarray  # int64
    fields: dict[str, np.ndarray]  # scalars (n,), fixed-length arrays (n, m)

    def __len__(self) -> int:
        return len(self.step)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.fields[name]

    def __contains__(self, name: str) -> bool:
        return name in self.fields


@dataclass
class Surface:
    """The free-surface elements kept: those within `reach` of the platform's ends."""

    reach: float
    index: np.ndarray  # positions in the /free_surface arrays
    x: np.ndarray  # element centres [m]
    count: int  # free-surface elements in all


@dataclass
class Run:
    """What one archive holds, within the replay window."""

    path: str
    profile: str
    metadata: dict[str, str]
    config: dict | None
    mesh: dict
    summary: dict | None
    topics: dict[str, Series]
    surface: Surface | None
    complete: bool  # the file ends with its MCAP footer
    damage: str | None  # why reading stopped before the footer, if it did
    held_steps: int  # distinct archived steps in the file (before the window)
    held_range: tuple[float, float]  # their first and last t [s]
    every: int = 1
    window: tuple[float | None, float | None] = (None, None)
    notes: list[str] = field(default_factory=list)
    #: /events messages within the window (format 2, unilateral gear): dicts
    #: with t, step, unit, unit_index, event, t_crossing.
    events: list[dict] = field(default_factory=list)

    @property
    def gear_units(self) -> list[dict]:
        """The gear units from /mesh (format 2); format 1: the one unit at the centre."""
        units = self.mesh.get("gear_units")
        if units is not None:
            return list(units)
        gear = (self.config or {}).get("gear") or {}
        if "free_length" not in gear:
            return []
        return [{"name": "gear", "position": 0.0, "stiffness": gear.get("stiffness"),
                 "damping": gear.get("damping"), "free_length": gear["free_length"]}]

    @property
    def steps(self) -> np.ndarray:
        """Every replayed step number, over all topics, sorted."""
        parts = [s.step for s in self.topics.values()]
        return np.unique(np.concatenate(parts)) if parts else np.zeros(0, np.int64)

    @property
    def truncated(self) -> bool:
        return not self.complete

    @property
    def scales(self) -> dict:
        return self.mesh["scales"]


def read(
    path: str,
    *,
    every: int = 1,
    t_from: float | None = None,
    t_to: float | None = None,
    reach: float | None = None,
    threads: int | None = None,
) -> Run:
    """Read `path`; raise ArchiveError (one line) when it cannot be replayed.

    `every`: keep every N-th archived step; `t_from`/`t_to`: the window [s],
    inclusive; `reach`: metres of free surface shown beyond each end of the
    platform (default: half its length).
    """
    raw = _stream(path, threads)
    return _decode(path, raw, every=every, t_from=t_from, t_to=t_to, reach=reach)


# --------------------------------------------------------------------------
# Streaming the records


@dataclass
class _Raw:
    profile: str | None = None
    metadata: dict[str, str] | None = None
    config: bytes | None = None
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: dict[str, tuple[list[int], list[bytes]]] = field(default_factory=dict)
    complete: bool = False
    damage: str | None = None


def _open(path: str):
    try:
        f = open(path, "rb")
    except FileNotFoundError:
        raise ArchiveError(path, "no such file") from None
    except IsADirectoryError:
        raise ArchiveError(path, "is a directory, not an archive") from None
    except PermissionError:
        raise ArchiveError(path, "cannot be read (permission denied)") from None
    except OSError as e:
        raise ArchiveError(path, f"cannot be opened ({e.strerror or e})") from None
    head = f.read(len(MAGIC))
    if len(head) == 0:
        f.close()
        raise ArchiveError(path, "empty file, not an MCAP archive")
    if head != MAGIC[: len(head)] or len(head) < len(MAGIC):
        f.close()
        if head == MAGIC[: len(head)]:
            raise ArchiveError(path, "truncated inside the MCAP magic: nothing to replay")
        raise ArchiveError(path, "not an MCAP file (no MCAP magic at its start)")
    f.seek(0)
    return f


def _stream(path: str, threads: int | None) -> _Raw:
    raw = _Raw()
    workers = max(1, min(threads or os.cpu_count() or 1, 8))
    f = _open(path)
    with f, ThreadPoolExecutor(max_workers=workers) as pool:
        f.seek(len(MAGIC))
        records = mcap_read.records(f)
        pending: deque = deque()

        def drain(limit: int) -> None:
            while len(pending) > limit and raw.damage is None:
                try:
                    inner = pending.popleft().result()
                except mcap_read.Damage as e:
                    raw.damage = f"{e} (damaged)"
                    pending.clear()
                    return
                except Exception as e:  # noqa: BLE001 - a chunk we cannot open ends the readable part
                    raw.damage = f"a chunk cannot be read: {type(e).__name__} (damaged)"
                    pending.clear()
                    return
                for r in inner:
                    _take(path, raw, r)

        while raw.damage is None:
            try:
                record = next(records)
            except StopIteration:
                break
            except Exception as e:  # noqa: BLE001 - whatever the cut looks like, what precedes it stands
                cut = _describe_cut(e, mcap_read.has_footer(f))
                drain(0)  # the whole chunks before the cut stand
                if raw.damage is None:
                    raw.damage = cut
                break
            if isinstance(record, Chunk):
                pending.append(pool.submit(mcap_read.chunk_records, record))
                drain(2 * workers)
                continue
            drain(0)
            if raw.damage is not None:
                break
            if isinstance(record, Header):
                raw.profile = record.profile
                if record.profile != PROFILE:
                    shown = f"'{record.profile}'" if record.profile else "none"
                    raise ArchiveError(path, f"not a landing-fsi archive (MCAP profile {shown})")
            elif isinstance(record, (Footer, DataEnd)):
                # Data end: the summary repeats what the data section said.
                raw.complete = mcap_read.has_footer(f)
                if not raw.complete:
                    raw.damage = "the file ends before its MCAP footer (truncated)"
            else:
                _take(path, raw, record)
        drain(0)
    if raw.complete:
        raw.damage = None
    elif raw.damage is None:
        raw.damage = "the file ends before its MCAP footer (truncated)"
    return raw


def _describe_cut(e: BaseException, footer: bool) -> str:
    if isinstance(e, mcap_read.Cut) and not footer:
        return "the file ends inside a record (truncated)"
    if isinstance(e, mcap_read.Damage):
        return f"a record cannot be read ({e})"
    return f"a record cannot be read ({type(e).__name__}: {e})"


def _take(path: str, raw: _Raw, r) -> None:
    if isinstance(r, Message):
        channel = raw.channels.get(r.channel_id)
        if channel is None:
            return
        times, datas = raw.messages.setdefault(channel.topic, ([], []))
        times.append(r.log_time)
        datas.append(r.data)
    elif isinstance(r, Schema):
        raw.schemas[r.id] = r
    elif isinstance(r, Channel):
        raw.channels[r.id] = r
    elif isinstance(r, Metadata):
        if r.name == METADATA_NAME:
            raw.metadata = dict(r.metadata)
            _check_version(path, raw.metadata)
    elif isinstance(r, Attachment):
        if r.name == CONFIG_ATTACHMENT:
            raw.config = bytes(r.data)


def _check_version(path: str, metadata: dict[str, str]) -> None:
    version = metadata.get("format_version")
    if version is None:
        raise ArchiveError(path, "no format_version in its landing-fsi metadata")
    if version.strip() not in {str(v) for v in FORMAT_VERSIONS}:
        raise ArchiveError(
            path,
            f"archive format version {version}; this replay reads versions {readable_versions()}",
        )


# --------------------------------------------------------------------------
# Decoding the messages


def _decode(path, raw: _Raw, *, every, t_from, t_to, reach) -> Run:
    if raw.metadata is None:
        if raw.damage is not None and not raw.messages:
            raise ArchiveError(path, f"{raw.damage} before the run's metadata: nothing to replay")
        raise ArchiveError(path, f"not a landing-fsi archive (no '{METADATA_NAME}' metadata record)")
    if MESH not in raw.messages:
        if raw.damage is not None:
            raise ArchiveError(path, f"{raw.damage} before /mesh: nothing to replay")
        raise ArchiveError(path, "holds no /mesh message: not a whole landing-fsi archive")
    try:
        mesh = json.loads(raw.messages[MESH][1][0])
    except (ValueError, RecursionError):
        raise ArchiveError(path, "its /mesh message is not JSON") from None
    if str(mesh.get("format_version")) != raw.metadata.get("format_version", "").strip():
        raise ArchiveError(
            path,
            f"/mesh says format version {mesh.get('format_version')}, "
            f"its metadata {raw.metadata.get('format_version')}",
        )
    summary = None
    if SUMMARY in raw.messages:
        try:
            summary = json.loads(raw.messages[SUMMARY][1][-1])
        except (ValueError, RecursionError):
            summary = None
    # The two messages shown as they are: they must be what their schemas say.
    for topic, doc in ((MESH, mesh), (SUMMARY, summary)):
        wrong = _mismatch(doc, _schema_of(raw, topic)) if doc is not None else None
        if wrong:
            raise ArchiveError(path, f"its {topic} message does not match its schema ({wrong}); "
                                     f"`landing-fsi verify {path}` checks every message")
    config = None
    if raw.config is not None:
        try:
            config = json.loads(raw.config)
        except (ValueError, RecursionError):
            config = None

    per_step = {t: v for t, v in raw.messages.items() if t not in (MESH, SUMMARY, EVENTS)}
    all_times = np.unique(np.concatenate([np.asarray(v[0], np.int64) for v in per_step.values()])) if per_step else np.zeros(0, np.int64)
    if len(all_times) == 0:
        problem = "holds no steps"
        if raw.damage is not None:
            problem = f"{raw.damage} before its first step: nothing to replay"
        raise ArchiveError(path, problem)
    held = (len(all_times), (all_times[0] / 1e9, all_times[-1] / 1e9))

    lo = -np.inf if t_from is None else round(t_from * 1e9)
    hi = np.inf if t_to is None else round(t_to * 1e9)
    kept = all_times[(all_times >= lo) & (all_times <= hi)][:: max(1, every)]
    if len(kept) == 0:
        raise ArchiveError(
            path,
            f"no archived step in the window t = {_fmt_t(t_from)} … {_fmt_t(t_to)} s "
            f"(it holds t = {held[1][0]:g} … {held[1][1]:g} s)",
        )

    surface = _surface(mesh, reach)
    topics: dict[str, Series] = {}
    for topic, (times, datas) in per_step.items():
        times = np.asarray(times, np.int64)
        mask = np.isin(times, kept)
        if not mask.any():
            continue
        sel = [d for d, m in zip(datas, mask) if m]
        schema = _schema_of(raw, topic)
        if topic == FREE_SURFACE:
            series = _decode_free_surface(path, topic, times[mask], sel, surface)
        else:
            series = _decode_topic(path, topic, times[mask], sel, schema)
        # A message repeated at one time (it should not be) keeps the last copy.
        topics[topic] = series

    events = []
    lo_t, hi_t = (-np.inf if t_from is None else t_from), (np.inf if t_to is None else t_to)
    for d in raw.messages.get(EVENTS, ([], []))[1]:
        try:
            e = json.loads(d)
        except (ValueError, RecursionError):
            raise ArchiveError(path, "an /events message is not JSON") from None
        if isinstance(e, dict) and isinstance(e.get("t"), (int, float)) and lo_t <= e["t"] <= hi_t:
            events.append(e)

    return Run(
        events=events,
        path=path,
        profile=raw.profile or "",
        metadata=raw.metadata,
        config=config,
        mesh=mesh,
        summary=summary,
        topics=topics,
        surface=surface if FREE_SURFACE in topics else None,
        complete=raw.complete,
        damage=raw.damage,
        held_steps=held[0],
        held_range=held[1],
        every=max(1, every),
        window=(t_from, t_to),
    )


_TYPES = {"object": dict, "array": list, "string": str, "boolean": bool, "null": type(None),
          "number": (int, float), "integer": int}


def _mismatch(value, schema, where="") -> str | None:
    """Where `value` breaks `schema`'s type, required, properties and items
    (the parts of JSON Schema the replay relies on), or None."""
    if not isinstance(schema, dict):
        return None
    kinds = schema.get("type")
    if kinds is not None:
        kinds = kinds if isinstance(kinds, list) else [kinds]
        ok = any(isinstance(value, _TYPES.get(k, object)) and not (k in ("number", "integer") and isinstance(value, bool))
                 for k in kinds)
        if not ok:
            return f"{where or 'the message'}: not {' or '.join(map(str, kinds))}"
    if isinstance(value, dict):
        for k in schema.get("required", []):
            if k not in value:
                return f"{where or 'the message'}: no {k!r}"
        for k, sub in (schema.get("properties") or {}).items():
            if k in value:
                wrong = _mismatch(value[k], sub, f"{where}.{k}" if where else k)
                if wrong:
                    return wrong
    if isinstance(value, list) and isinstance(schema.get("items"), dict):
        for i, x in enumerate(value):
            wrong = _mismatch(x, schema["items"], f"{where}[{i}]")
            if wrong:
                return wrong
    return None


def _fmt_t(t):
    return "…" if t is None else f"{t:g}"


def _schema_of(raw: _Raw, topic: str) -> dict | None:
    for ch in raw.channels.values():
        if ch.topic == topic:
            s = raw.schemas.get(ch.schema_id)
            if s is not None and s.encoding == "jsonschema":
                try:
                    return json.loads(s.data)
                except (ValueError, RecursionError):
                    return None
    return None


def _arrow_fields(schema: dict | None) -> list[pa.Field] | None:
    if not schema or "properties" not in schema:
        return None
    fields = []
    for name, spec in schema["properties"].items():
        kind = spec.get("type")
        if kind == "number":
            fields.append(pa.field(name, pa.float64()))
        elif kind == "integer":
            fields.append(pa.field(name, pa.int64()))
        elif kind == "array" and (spec.get("items") or {}).get("type") == "number":
            fields.append(pa.field(name, pa.list_(pa.float64())))
        elif kind == "array" and (spec.get("items") or {}).get("type") == "boolean":
            fields.append(pa.field(name, pa.list_(pa.bool_())))
    return fields


def _decode_topic(path, topic, times, datas, schema) -> Series:
    fields = _arrow_fields(schema)
    try:
        cols = _decode_arrow(datas, fields)
    except (pa.ArrowInvalid, pa.ArrowTypeError, ValueError, TypeError, KeyError):
        cols = _decode_json(path, topic, datas)
    if "step" not in cols:
        raise ArchiveError(path, f"{topic} messages carry no step")
    step = np.asarray(cols.pop("step")).astype(np.int64)
    cols.pop("t", None)
    return Series(topic, times, step, cols)


def _decode_arrow(datas, fields) -> dict[str, np.ndarray]:
    blob = b"\n".join(datas)
    if b"\n" in datas[0] or b"\r" in datas[0]:
        raise ValueError("multi-line JSON")
    longest = max(len(d) for d in datas)
    parse = pj.ParseOptions(
        explicit_schema=pa.schema(fields) if fields else None,
        unexpected_field_behavior="ignore" if fields else "infer",
    )
    read = pj.ReadOptions(block_size=max(1 << 22, 2 * longest + 1))
    table = pj.read_json(io.BytesIO(blob), read_options=read, parse_options=parse)
    if table.num_rows != len(datas):
        raise ValueError("row count")
    out = {}
    for name in table.column_names:
        col = table.column(name).combine_chunks()
        if pa.types.is_list(col.type) or pa.types.is_large_list(col.type):
            if col.null_count:
                raise ValueError(f"missing {name}")
            lengths = pc.list_value_length(col).to_numpy(zero_copy_only=False)
            if len(lengths) and (lengths != lengths[0]).any():
                raise ValueError(f"ragged {name}")
            values = pc.fill_null(col.flatten(), float("nan")).to_numpy(zero_copy_only=False)
            out[name] = values.astype(np.float64).reshape(len(col), int(lengths[0]) if len(lengths) else 0)
        elif pa.types.is_floating(col.type):
            out[name] = pc.fill_null(col, float("nan")).to_numpy(zero_copy_only=False).astype(np.float64)
        elif pa.types.is_integer(col.type):
            if col.null_count:
                raise ValueError(f"missing {name}")
            out[name] = col.to_numpy(zero_copy_only=False).astype(np.int64)
        # other types (strings, nulls) are not shown
    return out


def _decode_json(path, topic, datas) -> dict[str, np.ndarray]:
    """The slow path: one json.loads per message (used when Arrow refuses)."""
    rows = []
    for d in datas:
        try:
            rows.append(json.loads(d))
        except (ValueError, RecursionError):
            raise ArchiveError(path, f"a {topic} message is not JSON") from None
    out = {}
    for name, first in rows[0].items():
        try:
            if isinstance(first, (bool, str, dict)):
                continue
            if isinstance(first, (int, float)) or first is None:
                out[name] = np.array([np.nan if r.get(name) is None else r[name] for r in rows], dtype=np.float64)
            elif isinstance(first, list) and all(isinstance(x, (int, float)) or x is None for x in first):
                out[name] = np.array(
                    [[np.nan if x is None else x for x in r[name]] for r in rows], dtype=np.float64
                )
        except (KeyError, ValueError, TypeError):
            raise ArchiveError(path, f"{topic}.{name} differs in shape between messages") from None
    return out


def _surface(mesh: dict, reach: float | None) -> Surface:
    length = float(mesh["floating_length"])
    reach = 0.5 * length if reach is None else float(reach)
    fs = np.asarray(mesh["free_surface"], dtype=np.int64)
    if len(fs) == 0:
        return Surface(reach, np.zeros(0, np.int64), np.zeros(0), 0)
    sx, ex = np.asarray(mesh["start_x"]), np.asarray(mesh["end_x"])
    centres = 0.5 * (sx[fs] + ex[fs])
    keep = np.flatnonzero(np.abs(centres) <= 0.5 * length + reach)
    return Surface(reach, keep, centres[keep], len(fs))


def _decode_free_surface(path, topic, times, datas, surface: Surface) -> Series:
    n = len(datas)
    idx = surface.index
    steps = np.empty(n, np.int64)
    if len(idx) == 0:
        for i, d in enumerate(datas):
            steps[i] = _int_after(d, b'"step":')
        return Series(topic, times, steps, {"eta": np.zeros((n, 0))})
    a, b = int(idx[0]), int(idx[-1]) + 1
    n_all = surface.count
    rows = np.empty((n, b - a))
    # With incident waves (format 4) the surface shown is the total
    # elevation, incident plus disturbance.
    key = b'"eta_total":' if datas and b'"eta_total":' in datas[0] else b'"eta":'
    for i, d in enumerate(datas):
        try:
            steps[i] = _int_after(d, b'"step":')
            rows[i] = _array_slice(d, key, a, b, n_all)
        except (ValueError, IndexError):
            # Not the compact layout the writer uses: parse the message.
            try:
                m = json.loads(d)
                steps[i] = int(m["step"])
                rows[i] = np.array(
                    [np.nan if x is None else x for x in m[key.strip(b'":').decode()][a:b]], dtype=np.float64
                )
            except (ValueError, KeyError, TypeError, RecursionError):
                raise ArchiveError(path, f"a {topic} message has no usable η") from None
    return Series(topic, times, steps, {"eta": rows[:, idx - a]})


def _int_after(d: bytes, key: bytes) -> int:
    j = d.index(key) + len(key)
    k = j
    while d[k] in b" \t":
        k += 1
    e = k
    while d[e] in b"0123456789":
        e += 1
    return int(d[k:e])


def _array_slice(d: bytes, key: bytes, a: int, b: int, n: int) -> np.ndarray:
    """Elements a..b of the n-element JSON number array under `key`, without
    parsing (or even scanning for commas) the rest of it."""
    j = d.rindex(key)
    j = d.index(b"[", j) + 1
    k = d.index(b"]", j)
    if d.count(b",", j, k) != n - 1:
        raise IndexError("array length")
    # Start scanning a little before element a: guess from the mean width,
    # back off until at most a - 1 commas lie before the guess.
    g = j + int((k - j) * max(a - 2, 0) / n * 0.9)
    before = d.count(b",", j, g)
    while before > max(a - 1, 0):
        g = j + (g - j) // 2
        before = d.count(b",", j, g)
    need = b - 1 - before + 1 if b < n else a - before
    end = min(k, j + int((k - j) * (b + 2) / n * 1.1) + 64)
    commas = g + np.flatnonzero(np.frombuffer(d, np.uint8, count=end - g, offset=g) == 44)
    if len(commas) < need:
        commas = g + np.flatnonzero(np.frombuffer(d, np.uint8, count=k - g, offset=g) == 44)
    lo = j if a == 0 else int(commas[a - 1 - before]) + 1
    hi = k if b == n else int(commas[b - 1 - before])
    text = d[lo:hi]
    if b"n" in text:
        text = text.replace(b"null", b"nan")
    return np.array(text.split(b","), dtype=np.float64)
