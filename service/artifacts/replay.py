"""Reading and verifying plan recordings (the MCAP files of :mod:`service.recording`).

* :func:`read_run` -- the summary of a recording (request, result, per-leg figures, logs).
* :func:`verify_run` -- re-run the plan from the file alone (meshes from the attachments)
  and compare the result with the recorded one.

The reader walks every record of the file and checks the framing, the chunk, attachment,
data-section and summary CRCs and the JSON of every message; a damaged or truncated file
raises :class:`service.errors.UserError` naming what is wrong and which record.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import struct
import time
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    Channel,
    Chunk,
    DataEnd,
    Footer,
    Header,
    Message,
    Metadata,
    Schema,
    Statistics,
)
from mcap.stream_reader import breakup_chunk

from antpath.geometry.budget import DEFAULT_MAX_MEMORY
from antpath.service.artifacts.recording import FORMAT, METADATA_NAME, OUTCOME_NAME
from antpath.service.errors import UserError

__all__ = ["McapContents", "RunSummary", "VerifyReport", "compare_results", "read_mcap",
           "is_timing_key", "read_run", "rebuild", "recorded_plot_document", "strip_timings",
           "verify_run", "write_plots"]

MAGIC = b"\x89MCAP0\r\n"
_OPNAMES = {int(op): op.name.title().replace("_", "") for op in Opcode}
#: Wall-clock fields of a result document: they differ from run to run of the same plan, so a
#: re-run is compared without them (:func:`strip_timings`). Any other key ending in
#: ``_seconds`` is a wall-clock figure too (``stage_seconds``, ``taut_seconds``, ...).
TIMING_KEYS = frozenset({"seconds", "elapsed", "timings", "stage_seconds"})


def is_timing_key(key: object) -> bool:
    """True for a wall-clock field of a result document (see :data:`TIMING_KEYS`)."""
    return isinstance(key, str) and (key in TIMING_KEYS or key.endswith("_seconds"))


# ----------------------------------------------------------------------------- MCAP


@dataclass
class McapMessage:
    topic: str
    schema: str
    log_time: int
    sequence: int
    data: Any                          # the decoded JSON


@dataclass
class McapContents:
    """Everything in a recording, decoded."""

    header: Header | None = None
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, Attachment] = field(default_factory=dict)
    messages: list[McapMessage] = field(default_factory=list)
    channels: dict[int, Channel] = field(default_factory=dict)
    schemas: dict[int, Schema] = field(default_factory=dict)
    statistics: Statistics | None = None
    size: int = 0

    def topic(self, name: str) -> list[Any]:
        """The decoded messages of one topic, in log-time order."""
        return [m.data for m in self.messages if m.topic == name]


class _Damaged(Exception):
    pass


def _load_bytes(file: str | Path | bytes | bytearray | IO[bytes]) -> tuple[bytes, str]:
    if isinstance(file, (bytes, bytearray, memoryview)):
        return bytes(file), "recording"
    if isinstance(file, (str, Path)):
        p = Path(file)
        try:
            return p.read_bytes(), str(p)
        except OSError as exc:
            raise UserError(f"cannot read recording: {exc.strerror or exc}",
                            field=str(p)) from exc
    data = file.read()
    return bytes(data), str(getattr(file, "name", "recording"))


def read_mcap(file: str | Path | bytes | IO[bytes], *, name: str | None = None
              ) -> McapContents:
    """Read and check a whole MCAP file.

    Raises
    ------
    UserError
        The file is not MCAP, is truncated, or a record is damaged; the message says what
        and which record (number, type, byte offset).
    """
    data, source = _load_bytes(file)
    try:
        return _scan(data)
    except _Damaged as exc:
        raise UserError(f"damaged recording: {exc}", field=name or source) from None


def _scan(data: bytes) -> McapContents:
    out = McapContents(size=len(data))
    if len(data) < 8 or data[:8] != MAGIC:
        raise _Damaged("not an MCAP file (bad magic at byte 0)")
    pos, n = 8, 0
    footer: Footer | None = None
    data_end_at: int | None = None
    pending: list[Message] = []
    while footer is None:
        n += 1
        where = f"record #{n} at byte {pos}"
        if pos + 9 > len(data):
            raise _Damaged(f"truncated: the file ends at byte {len(data)} before {where} "
                           "(no footer; the recording was cut off)")
        opcode = data[pos]
        (length,) = struct.unpack_from("<Q", data, pos + 1)
        kind = _OPNAMES.get(opcode, f"opcode 0x{opcode:02x}")
        where = f"record #{n} ({kind}) at byte {pos}"
        body_at = pos + 9
        if body_at + length > len(data):
            raise _Damaged(f"truncated: {where} declares {length} bytes but only "
                           f"{len(data) - body_at} remain")
        body = data[body_at:body_at + length]
        try:
            rec = _parse(opcode, body)
        except (McapError, struct.error, UnicodeDecodeError, ValueError, IndexError) as exc:
            raise _Damaged(f"{where} is malformed: {exc or type(exc).__name__}") from None
        if isinstance(rec, DataEnd):
            data_end_at = pos
            crc = zlib.crc32(data[:pos])
            if rec.data_section_crc not in (0, crc):
                raise _Damaged(f"{where}: data section CRC mismatch (stored "
                               f"{rec.data_section_crc:#010x}, computed {crc:#010x})")
        elif isinstance(rec, Attachment):
            (stored,) = struct.unpack_from("<I", body, len(body) - 4)
            crc = zlib.crc32(body[:-4])
            if stored not in (0, crc):
                raise _Damaged(f"{where} ({rec.name!r}): CRC mismatch")
            if data_end_at is None:
                out.attachments[rec.name] = rec
        elif isinstance(rec, Chunk):
            try:
                inner = breakup_chunk(rec, validate_crc=True)
            except Exception as exc:  # zstd, CRC and framing errors inside the chunk
                raise _Damaged(f"{where}: chunk content is damaged: {exc}") from None
            for r in inner:
                _collect(out, r, pending)
        elif isinstance(rec, Footer):
            footer = rec
            if rec.summary_crc and rec.summary_start:
                end = pos + 9 + 16  # opcode, length, summary_start, summary_offset_start
                crc = zlib.crc32(data[rec.summary_start:end])
                if crc != rec.summary_crc:
                    raise _Damaged(f"{where}: summary CRC mismatch")
        elif isinstance(rec, Header):
            out.header = rec
        elif isinstance(rec, Metadata):
            if data_end_at is None:
                out.metadata[rec.name] = dict(rec.metadata)
        elif isinstance(rec, Statistics):
            out.statistics = rec
        elif rec is not None and data_end_at is None:
            _collect(out, rec, pending)
        pos = body_at + length
    if data[pos:pos + 8] != MAGIC:
        raise _Damaged(f"truncated or damaged: no closing magic after the footer (byte {pos})")
    if data_end_at is None:
        raise _Damaged("no DataEnd record before the footer")
    for i, m in enumerate(pending):
        ch = out.channels.get(m.channel_id)
        if ch is None:
            raise _Damaged(f"message {i} refers to unknown channel {m.channel_id}")
        sc = out.schemas.get(ch.schema_id)
        try:
            doc = json.loads(m.data)
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise _Damaged(f"message {i} on {ch.topic} is not valid JSON: {exc}") from None
        out.messages.append(McapMessage(ch.topic, sc.name if sc else "", m.log_time,
                                        m.sequence, doc))
    out.messages.sort(key=lambda mm: mm.log_time)  # stable: file order within one time
    return out


def _parse(opcode: int, body: bytes) -> Any:
    s = ReadDataStream(io.BytesIO(body))
    readers = {Opcode.HEADER: Header.read, Opcode.FOOTER: Footer.read,
               Opcode.SCHEMA: Schema.read, Opcode.CHANNEL: Channel.read,
               Opcode.CHUNK: Chunk.read, Opcode.ATTACHMENT: Attachment.read,
               Opcode.METADATA: Metadata.read, Opcode.DATA_END: DataEnd.read,
               Opcode.STATISTICS: Statistics.read}
    if opcode == Opcode.MESSAGE:
        return Message.read(s, len(body))
    reader = readers.get(opcode)  # type: ignore[call-overload]
    return None if reader is None else reader(s)


def _collect(out: McapContents, rec: Any, pending: list[Message]) -> None:
    if isinstance(rec, Schema):
        out.schemas[rec.id] = rec
    elif isinstance(rec, Channel):
        out.channels[rec.id] = rec
    elif isinstance(rec, Message):
        pending.append(rec)


# ----------------------------------------------------------------------------- summary


@dataclass
class RunSummary:
    """What a recording holds, decoded (``to_doc()`` is the JSON form for the API)."""

    source: str
    format: str
    antpath_version: str
    start_time: str
    request: dict[str, Any]
    scene: dict[str, Any]
    scene_hash: str
    grid_hash: str
    grid_cells: list[int]
    meshes: list[dict[str, Any]]
    status: str
    status_message: str
    result: dict[str, Any] | None
    legs: list[dict[str, Any]]
    tsp: dict[str, Any] | None
    counts: dict[str, int]
    logs: list[dict[str, Any]]
    size: int
    contents: McapContents = field(repr=False, compare=False)

    def to_doc(self) -> dict[str, Any]:
        """The summary as a JSON-able dict (without the raw file contents)."""
        return {"source": self.source, "format": self.format,
                "antpath_version": self.antpath_version, "start_time": self.start_time,
                "request": self.request, "scene": self.scene, "scene_hash": self.scene_hash,
                "grid_hash": self.grid_hash, "grid_cells": self.grid_cells,
                "meshes": self.meshes, "status": self.status,
                "status_message": self.status_message, "result": self.result,
                "legs": self.legs, "tsp": self.tsp, "counts": self.counts, "logs": self.logs,
                "size": self.size}

    @property
    def convergence(self) -> list[dict[str, Any]]:
        """The /aco/convergence messages."""
        return self.contents.topic("/aco/convergence")


def _json_field(meta: Mapping[str, str], key: str, where: str) -> Any:
    if key not in meta:
        raise UserError(f"the metadata record {where!r} has no {key!r}; not an antpath "
                        "recording or a damaged one", field="metadata")
    try:
        return json.loads(meta[key])
    except json.JSONDecodeError as exc:
        raise UserError(f"metadata {where}.{key} is not valid JSON: {exc}",
                        field="metadata") from None


def read_run(file: str | Path | bytes | IO[bytes]) -> RunSummary:
    """Read a recording and summarise it.

    Parameters
    ----------
    file : path, bytes or binary file object

    Raises
    ------
    UserError
        Damaged or truncated file, or not an antpath recording.
    """
    data, name = _load_bytes(file)
    c = read_mcap(data, name=name)
    meta = c.metadata.get(METADATA_NAME)
    if meta is None:
        raise UserError(f"no {METADATA_NAME!r} metadata record: not an antpath recording",
                        field=name)
    if meta.get("format") != FORMAT:
        raise UserError(f"unsupported recording format {meta.get('format')!r} (this antpath "
                        f"reads {FORMAT!r})", field=name)
    request = _json_field(meta, "request", METADATA_NAME)
    scene = _json_field(meta, "scene", METADATA_NAME)
    meshes = _json_field(meta, "meshes", METADATA_NAME)
    outcome = c.metadata.get(OUTCOME_NAME, {})
    results = c.topic("/plan/result")
    legs: dict[tuple[int, ...], dict[str, Any]] = {}
    for m in c.topic("/aco/convergence"):
        key = tuple(m.get("leg") or ())
        leg = legs.setdefault(key, {"leg": list(key), "leg_index": m.get("leg_index"),
                                    "colonies": 0, "first_best": m.get("best_length"),
                                    "best_so_far": None, "elapsed": None})
        leg["colonies"] += 1
        leg["best_so_far"] = m.get("best_so_far")
        leg["elapsed"] = m.get("elapsed")
    result = results[-1] if results else None
    if result is not None:
        for r in result.get("legs") or []:
            key = (r.get("from"), r.get("to"))
            found = legs.get(key) or legs.get(tuple(reversed(key)))
            if found is not None:
                found.update(length=r.get("length"), optimum=r.get("optimum"),
                           gap=r.get("gap"))
    tsp_msgs = c.topic("/aco/tsp")
    tsp = None
    if tsp_msgs:
        last = tsp_msgs[-1]
        tsp = {"colonies": len(tsp_msgs), "best_so_far": last.get("best_so_far"),
               "order": last.get("order")}
    counts: dict[str, int] = {}
    for m in c.messages:
        counts[m.topic] = counts.get(m.topic, 0) + 1
    logs = [{"level": m.get("level"), "message": m.get("message")}
            for m in c.topic("/log")]
    return RunSummary(
        source=name, format=meta.get("format", ""),
        antpath_version=meta.get("antpath_version", ""),
        start_time=meta.get("start_time", ""), request=request, scene=scene,
        scene_hash=meta.get("scene_hash", ""), grid_hash=meta.get("grid_hash", ""),
        grid_cells=json.loads(meta.get("grid_cells", "[]")), meshes=meshes,
        status=outcome.get("status", "unknown"), status_message=outcome.get("message", ""),
        result=result, legs=list(legs.values()), tsp=tsp, counts=counts, logs=logs,
        size=c.size, contents=c)


# ----------------------------------------------------------------------------- verify


def attachment_loader(summary: RunSummary):
    """A ``load_mesh`` callback for ``parse_scene`` serving the recorded mesh files."""
    from antpath.geometry.scene import MeshSource

    by_index = {int(m["obstacle"]): m for m in summary.meshes}
    by_sha = {m["sha256"]: m for m in summary.meshes}
    by_name: dict[str, list[dict[str, Any]]] = {}
    for m in summary.meshes:
        by_name.setdefault(m["name"], []).append(m)

    def load(ob: Any, field_path: str) -> MeshSource:
        entry = None
        match = re.search(r"obstacles\[(\d+)\]", field_path or "")
        ref_id = ob.get("mesh_id") if isinstance(ob, Mapping) else None
        ref_name = ob.get("mesh") if isinstance(ob, Mapping) else None
        if ref_id in by_sha:
            entry = by_sha[ref_id]
        elif match and int(match.group(1)) in by_index:
            entry = by_index[int(match.group(1))]
        elif isinstance(ref_name, str) and len(by_name.get(Path(ref_name).name, [])) == 1:
            entry = by_name[Path(ref_name).name][0]
        if entry is None:
            raise UserError("the recording has no attachment for this mesh",
                            field=f"{field_path}.mesh")
        att = summary.contents.attachments.get(entry["attachment"])
        if att is None:
            raise UserError(f"attachment {entry['attachment']!r} is missing from the recording",
                            field=f"{field_path}.mesh")
        if hashlib.sha256(att.data).hexdigest() != entry["sha256"]:
            raise UserError(f"attachment {entry['attachment']!r} does not match its sha256",
                            field=f"{field_path}.mesh")
        return MeshSource(name=entry["name"], data=bytes(att.data),
                          file_type=entry["file_type"])

    return load


def rebuild(summary: RunSummary, *, max_cells: int | None = None,
            max_memory: int | None = DEFAULT_MAX_MEMORY) -> tuple[Any, Any, Any, Any]:
    """``(scene, grid, request, world)`` rebuilt from a recording alone."""
    from antpath.geometry.collision import World
    from antpath.geometry.grid import build_grid
    from antpath.geometry.scene import parse_scene
    from antpath.request import PlanRequest

    scene = parse_scene(summary.scene, load_mesh=attachment_loader(summary),
                        max_cells=max_cells, max_memory=max_memory)
    world = World(scene)
    grid = build_grid(scene, world=world)
    return scene, grid, PlanRequest.from_doc(summary.request), world


def strip_timings(obj: Any) -> Any:
    """A copy of a (result) document without its wall-clock fields, at every depth.

    The one definition of "the same plan": ``antpath replay --verify`` and
    ``POST /runs/replay?verify=true`` both compare ``strip_timings`` of the recorded and the
    re-run result (:func:`compare_results`). The input is not changed.
    """
    if isinstance(obj, Mapping):
        return {k: strip_timings(v) for k, v in obj.items() if not is_timing_key(k)}
    if isinstance(obj, (list, tuple)):
        return [strip_timings(v) for v in obj]
    return obj


def compare_results(recorded: Any, replayed: Any, *, limit: int = 10) -> list[str]:
    """Differences between two result documents, timing fields ignored (dotted paths)."""
    from antpath.service.artifacts.recording import clean_json

    diffs: list[str] = []

    def walk(a: Any, b: Any, path: str) -> None:
        if len(diffs) >= limit:
            return
        if isinstance(a, Mapping) and isinstance(b, Mapping):
            for k in sorted(set(a) | set(b)):
                if k not in a:
                    diffs.append(f"{path}{k}: only in the re-run")
                elif k not in b:
                    diffs.append(f"{path}{k}: only in the recording")
                else:
                    walk(a[k], b[k], f"{path}{k}.")
        elif isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                diffs.append(f"{path.rstrip('.')}: {len(a)} items recorded, {len(b)} re-run")
                return
            for i, (x, y) in enumerate(zip(a, b, strict=True)):
                walk(x, y, f"{path.rstrip('.')}[{i}].")
        elif a != b or isinstance(a, bool) != isinstance(b, bool):
            diffs.append(f"{path.rstrip('.')}: recorded {_short(a)}, re-run {_short(b)}")

    walk(strip_timings(clean_json(recorded)),
         strip_timings(clean_json(json.loads(json.dumps(clean_json(replayed))))), "")
    return diffs


def _short(v: Any) -> str:
    s = json.dumps(v)
    return s if len(s) <= 60 else s[:57] + "..."


@dataclass
class VerifyReport:
    """The outcome of :func:`verify_run`."""

    identical: bool
    differences: list[str]
    grid_hash_recorded: str
    grid_hash_replayed: str
    recorded: Mapping[str, Any] | None
    replayed: Mapping[str, Any] | None
    error: str | None = None
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        """True when the re-run matched the recording."""
        return self.identical

    def to_doc(self) -> dict[str, Any]:
        """The report as a JSON-able dict (the recorded result left out)."""
        return {"identical": self.identical, "differences": self.differences,
                "grid_hash_recorded": self.grid_hash_recorded,
                "grid_hash_replayed": self.grid_hash_replayed, "error": self.error,
                "seconds": self.seconds, "replayed": self.replayed}


def verify_run(file: str | Path | bytes | IO[bytes] | RunSummary, *,
               max_cells: int | None = None,
               max_memory: int | None = DEFAULT_MAX_MEMORY) -> VerifyReport:
    """Re-run the recorded plan from the file alone and compare the results.

    The scene is rebuilt from the recorded scene document and the attached meshes, the
    grid with ``build_grid`` and the plan with ``plan_report`` and the recorded request (seed
    included). ``identical`` is True when the result documents match, every wall-clock field
    (:func:`strip_timings`: ``seconds``, ``stage_seconds``, ...) aside.
    """
    from antpath.aco.errors import ACOError
    from antpath.geometry.errors import GeometryError
    from antpath.service.execution.planning import plan_report

    summary = file if isinstance(file, RunSummary) else read_run(file)
    t0 = time.perf_counter()
    if summary.result is None:
        return VerifyReport(False, [f"the recording has no result (status {summary.status}: "
                                    f"{summary.status_message})"], summary.grid_hash, "",
                            None, None, error="no recorded result")
    scene, grid, request, world = rebuild(summary, max_cells=max_cells, max_memory=max_memory)
    diffs: list[str] = []
    if grid.content_hash != summary.grid_hash:
        diffs.append(f"grid hash: recorded {summary.grid_hash[:12]}, rebuilt "
                     f"{grid.content_hash[:12]}")
    try:
        replayed = plan_report(scene, grid, request, world=world).to_doc()
    except (ACOError, GeometryError, UserError) as exc:
        return VerifyReport(False, diffs + [f"the re-run failed: {exc}"], summary.grid_hash,
                            grid.content_hash, summary.result, None, error=str(exc),
                            seconds=time.perf_counter() - t0)
    diffs += compare_results(summary.result, replayed)
    return VerifyReport(not diffs, diffs, summary.grid_hash, grid.content_hash,
                        summary.result, replayed, seconds=time.perf_counter() - t0)


# ----------------------------------------------------------------------------- plots


def recorded_plot_document(summary: RunSummary) -> dict[str, Any]:
    """A result-shaped document for the plots, built from the recorded channels.

    Each leg's ``history`` is the colony best of its ``/aco/convergence`` messages and
    ``tsp_history`` the ``/aco/tsp`` lengths, so a failed or cancelled run still plots; the
    figures of ``/plan/result`` (length, optimum, gap, order) are used when it is there.
    """
    res = dict(summary.result or {})
    by_leg: dict[tuple[int, ...], list[dict[str, Any]]] = {}
    for m in summary.convergence:
        by_leg.setdefault(tuple(m.get("leg") or ()), []).append(m)
    final: dict[tuple[Any, ...], dict[str, Any]] = {
        (r.get("from"), r.get("to")): r for r in res.get("legs") or []}
    legs = []
    keys: list[tuple[Any, ...]] = list(final) if final else list(by_leg)
    for key in keys:
        msgs = by_leg.get(tuple(key), [])
        leg = dict(final.get(key) or {"from": key[0], "to": key[1], "optimum": None,
                                      "gap": 0.0})
        if msgs:
            leg["history"] = [m.get("best_length") for m in msgs]
            leg.setdefault("length", msgs[-1].get("best_so_far"))
        legs.append(leg)
    res["legs"] = legs
    tsp = summary.contents.topic("/aco/tsp")
    if tsp:
        res["tsp_history"] = [m.get("length") for m in tsp]
    res.setdefault("mode", summary.request.get("mode"))
    res.setdefault("preset", summary.request.get("preset"))
    res.setdefault("order", (summary.tsp or {}).get("order") or [])
    return res


def write_plots(summary: RunSummary, directory: str | Path) -> list[Path]:
    """The same pictures as ``antpath plan --plot`` (3D view, Ddiag, tspDdiag).

    Drawn from the recorded data: the scene and grid are rebuilt from the file alone.
    """
    from antpath.service.artifacts import plots

    scene, grid, _, _ = rebuild(summary)
    return plots.plot_result(scene, grid, recorded_plot_document(summary), Path(directory))
