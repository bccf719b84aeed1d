"""The MCAP writer and reader on synthetic events (no solver needed)."""

from __future__ import annotations

import base64
import io
import json
import math
import struct
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import trimesh
from mcap.reader import NonSeekingReader, make_reader
from mcap.records import Chunk, DataEnd
from mcap.stream_reader import StreamReader

from antpath.aco.result import ColonyEvent, TspEvent
from antpath.geometry.grid import grid_from_obs
from antpath.geometry.scene import MeshSource, parse_scene, scene_to_doc
from antpath.request import PlanRequest
from antpath.service.artifacts.recording import STEP_NS, TOPICS, PlanRecorder
from antpath.service.artifacts.replay import read_mcap, read_run, write_plots
from antpath.service.cli.main import main
from antpath.service.errors import UserError

SCHEMAS = Path(__file__).parent / "foxglove_schemas"
START = 1_700_000_000_123_456_789
COLONIES = 5
LEGS = ((0, 1), (1, 2))
TSP = 4


# the recorder takes the real events (one observer protocol, dispatched on their type)
Colony, Tsp = ColonyEvent, TspEvent


STL = trimesh.creation.box(extents=(0.5, 0.5, 0.5)).export(file_type="stl")
SCENE_DOC = {
    "workspace": {"min": [0, 0, 0], "max": [4, 3, 2]}, "cells": [4, 3, 2],
    "connectivity": "26", "tool": {"sphere": 0.1},
    "obstacles": [
        {"mesh": "cube.stl", "position": [1, 1, 1]},
        {"box": {"min": [2.5, 0, 0], "max": [3, 1, 1]}},
        {"sphere": {"center": [3.5, 2.5, 1.5], "radius": 0.2}},
        {"cylinder": {"center": [0.5, 2.5, 1], "radius": 0.2, "height": 1, "axis": "x"}},
        {"points": [5, 6]},
    ]}


def load_mesh(ob, where):
    return MeshSource(name="cube.stl", data=STL, file_type="stl")


@pytest.fixture(scope="module")
def scene():
    return parse_scene(SCENE_DOC, load_mesh=load_mesh)


@pytest.fixture(scope="module")
def grid(scene):
    obs = np.ones(scene.n_points, np.uint8)
    obs[[4, 5]] = 0
    return grid_from_obs(scene.workspace_min, scene.workspace_max, scene.cells, "26", obs,
                         content_hash="g" * 64)


REQUEST = PlanRequest(points=(1, 12, 24), mode="manual", seed=1234,
                      params={"colonies": COLONIES, "ants": 3})

RESULT = {"waypoints": [[0.5, 0.5, 0.5], [3.5, 2.5, 1.5]], "points": [1, 24], "order": [0, 1, 2],
          "length": 4.2, "grid_length": 4.5, "legs": [
              {"from": 0, "to": 1, "length": 2.0, "grid_length": 2.0, "optimum": 2.0,
               "gap": 0.0, "points": [1, 12], "history": [2.0] * COLONIES},
              {"from": 1, "to": 2, "length": 2.2, "grid_length": 2.5, "optimum": 2.5,
               "gap": 0.0, "points": [12, 24], "history": [2.5] * COLONIES}],
          "mode": "manual", "seed": 1234, "seconds": 0.01, "min_clearance": None}


def events():
    out = []
    for li, leg in enumerate(LEGS):
        for c in range(COLONIES):
            none = c == 0  # the first colony: no ant arrived
            out.append(Colony(leg, li, c, COLONIES, None if none else np.array([0, 7, 11]),
                              math.inf if none else 3.0 - 0.1 * c,
                              math.nan if none else 3.5, math.inf if none else 3.0 - 0.1 * c,
                              0.001 * c))
    for c in range(TSP):
        out.append(Tsp(c, TSP, (0, 2, 1), 9.0 - c, 9.0 - c))
    return out


def record(scene, grid, *, fail: BaseException | None = None) -> bytes:
    buf = io.BytesIO()
    try:
        with PlanRecorder(buf, scene=scene, request=REQUEST, grid=grid, start_ns=START) as rec:
            for ev in events():
                rec(ev)
            rec.log("warning", "a warning")
            if fail is not None:
                raise fail
            rec.result(RESULT)
    except BaseException as exc:
        if exc is not fail:
            raise
    return buf.getvalue()


@pytest.fixture(scope="module")
def data(scene, grid) -> bytes:
    return record(scene, grid)


def _official(name: str) -> jsonschema.Draft202012Validator:
    schema = json.loads((SCHEMAS / f"{name}.json").read_text())
    return jsonschema.Draft202012Validator(schema)


def test_round_trip_bytesio(data, scene, grid):
    run = read_run(io.BytesIO(data))
    assert run.request == REQUEST.to_doc()
    assert PlanRequest.from_doc(run.request) == REQUEST
    assert run.scene == scene_to_doc(scene)
    assert run.grid_hash == grid.content_hash and run.scene_hash == scene.content_hash
    assert run.antpath_version and run.start_time.startswith("2023-11-14T22:13:20")
    assert run.status == "ok"
    assert run.result == RESULT
    assert [leg["colonies"] for leg in run.legs] == [COLONIES] * len(LEGS)
    assert run.tsp == {"colonies": TSP, "best_so_far": 6.0, "order": [0, 2, 1]}
    # the recorder's own start and done lines, and the caller's warning
    assert [log["level"] for log in run.logs] == [2, 3, 2]
    assert run.logs[1] == {"level": 3, "message": "a warning"}
    assert run.logs[0]["message"].startswith("plan: manual mode")
    assert run.logs[2]["message"].startswith("done: length")
    json.dumps(run.to_doc(), allow_nan=False)
    # every input mesh, byte for byte
    assert len(run.meshes) == 1
    att = run.contents.attachments[run.meshes[0]["attachment"]]
    assert att.data == STL and att.media_type == "model/stl"


def test_independent_reader_counts(data):
    expected = {"/scene/obstacles": 1, "/grid/occupancy": 1, "/grid/safety": 1,
                "/aco/best_path": COLONIES * len(LEGS),
                "/aco/convergence": COLONIES * len(LEGS), "/aco/tsp": TSP,
                "/plan/path": 1, "/plan/result": 1, "/log": 3}
    assert set(expected) == set(TOPICS)
    reader = make_reader(io.BytesIO(data), validate_crcs=True)
    summary = reader.get_summary()
    assert summary is not None
    topics = {c.id: c.topic for c in summary.channels.values()}
    counts = {topics[k]: v for k, v in summary.statistics.channel_message_counts.items()}
    assert counts == expected
    seen: dict[str, int] = {}
    for schema, channel, _message in reader.iter_messages():
        assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
        assert schema.name == TOPICS[channel.topic]
        seen[channel.topic] = seen.get(channel.topic, 0) + 1
    assert seen == expected
    assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
    assert [m.name for m in reader.iter_metadata()] == ["antpath", "antpath.outcome"]
    assert [a.data for a in reader.iter_attachments()] == [STL]
    # the streaming reader with every CRC checked; data CRCs are on
    records = list(StreamReader(io.BytesIO(data), validate_crcs=True, emit_chunks=True).records)
    assert [r.data_section_crc for r in records if isinstance(r, DataEnd)][0] != 0
    assert all(r.uncompressed_crc != 0 for r in records if isinstance(r, Chunk))
    assert sum(1 for _ in NonSeekingReader(io.BytesIO(data),
                                           validate_crcs=True).iter_messages()) == sum(
        expected.values())


def test_messages_match_official_foxglove_schemas(data):
    validators = {n: _official(n) for n in ("foxglove.SceneUpdate", "foxglove.PointCloud",
                                            "foxglove.Log")}
    checked: dict[str, int] = {}
    reader = make_reader(io.BytesIO(data))
    for schema, _channel, message in reader.iter_messages():
        doc = json.loads(message.data, parse_constant=_no_constant)
        own = json.loads(schema.data)
        jsonschema.Draft202012Validator(own).validate(doc)  # the schema in the file
        if schema.name.startswith("foxglove."):
            validators[schema.name].validate(doc)
            checked[schema.name] = checked.get(schema.name, 0) + 1
            _check_frames(doc)
    assert checked == {"foxglove.SceneUpdate": 2 + COLONIES * len(LEGS),
                       "foxglove.PointCloud": 2, "foxglove.Log": 3}


def test_foxglove_schemas_embedded_verbatim(data):
    """The schema data of every foxglove.* channel is the official document, byte for byte."""
    from antpath.service.artifacts.recording import FOXGLOVE_SCHEMAS

    reader = make_reader(io.BytesIO(data))
    summary = reader.get_summary()
    assert summary is not None
    names = set()
    for schema in summary.schemas.values():
        if schema.name.startswith("foxglove."):
            official = (SCHEMAS / f"{schema.name}.json").read_bytes()
            assert schema.data == official, schema.name
            assert json.loads(schema.data)["title"] == schema.name
            names.add(schema.name)
    assert names == {"foxglove.SceneUpdate", "foxglove.PointCloud", "foxglove.Log"}
    # the product ships its own copy (package data), identical to the test fixtures
    for name in names:
        assert (FOXGLOVE_SCHEMAS / f"{name}.json").read_bytes() == \
            (SCHEMAS / f"{name}.json").read_bytes()


def test_log_channel_is_never_empty(scene, grid):
    for fail in (None, RuntimeError("boom")):
        run = read_run(record(scene, grid, fail=fail))
        assert run.counts["/log"] >= 2, fail
        assert all(isinstance(log["message"], str) and log["message"] for log in run.logs)


def _no_constant(name):
    raise AssertionError(f"{name} in a message")


def _check_frames(doc):
    for ent in doc.get("entities", []):
        assert ent["frame_id"] == "world"
    if "frame_id" in doc:
        assert doc["frame_id"] == "world"


def test_scene_and_grid_content(data, scene, grid):
    c = read_mcap(data)
    [update] = c.topic("/scene/obstacles")
    ents = {e["id"]: e for e in update["entities"]}
    assert ents["workspace"]["cubes"][0]["color"]["a"] < 0.5
    assert ents["workspace"]["cubes"][0]["size"] == {"x": 4.0, "y": 3.0, "z": 2.0}
    model = ents["obstacle/0"]["models"][0]
    assert model["media_type"] == "model/stl"
    placed = trimesh.load(io.BytesIO(base64.b64decode(model["data"])), file_type="stl")
    assert np.allclose(placed.bounds, scene.obstacles[0].mesh.bounds, atol=1e-5)
    assert ents["obstacle/1"]["cubes"] and ents["obstacle/2"]["spheres"]
    assert ents["obstacle/3"]["cylinders"] and len(ents["obstacle/4"]["cubes"]) == 2
    [occ] = c.topic("/grid/occupancy")
    pts = np.frombuffer(base64.b64decode(occ["data"]), "<f4").reshape(-1, 3)
    assert np.allclose(pts, grid.points[[4, 5]])
    [saf] = c.topic("/grid/safety")
    arr = np.frombuffer(base64.b64decode(saf["data"]), "<f4").reshape(-1, 5)
    assert [f["name"] for f in saf["fields"]] == ["x", "y", "z", "S", "free"]
    assert np.allclose(arr[:, 3], grid.S) and arr.shape[0] == grid.n_points


def test_timeline_and_no_nan(data):
    c = read_mcap(data)
    conv = [m for m in c.messages if m.topic == "/aco/convergence"]
    assert [m.log_time for m in conv] == [START + (k + 1) * STEP_NS for k in range(len(conv))]
    tsp = [m for m in c.messages if m.topic == "/aco/tsp"]
    assert tsp[0].log_time == conv[-1].log_time + STEP_NS
    first = conv[0].data
    assert first["best_length"] is None and first["mean_length"] is None
    assert first["best_points"] == []
    assert conv[1].data["best_points"] == [1, 8, 12]  # 1-based point numbers
    paths = c.topic("/aco/best_path")
    assert {e["id"] for m in paths for e in m["entities"]} == {"best_path"}
    assert paths[1]["entities"][0]["lines"][-1]["points"][0] == {"x": 0.5, "y": 0.5,
                                                                 "z": 0.5}
    for m in c.messages:
        json.dumps(m.data, allow_nan=False)
        assert m.log_time >= START


def test_failed_run_still_finishes(scene, grid):
    data = record(scene, grid, fail=RuntimeError("boom"))
    reader = make_reader(io.BytesIO(data), validate_crcs=True)
    assert reader.get_summary() is not None
    run = read_run(data)
    assert run.status == "error" and run.result is None
    assert run.logs[-1] == {"level": 4, "message": "RuntimeError: boom"}
    _official("foxglove.Log").validate(run.contents.topic("/log")[-1])


def test_cancelled_run(scene, grid):
    from antpath.aco.errors import Cancelled

    run = read_run(record(scene, grid, fail=Cancelled("stop")))
    assert run.status == "cancelled" and run.logs[-1]["level"] == 3


def test_unseeded_request_refused(scene, grid):
    with pytest.raises(ValueError, match="seed"):
        PlanRecorder(io.BytesIO(), scene=scene, request=PlanRequest(points=(1, 2)), grid=grid)


@pytest.mark.parametrize("cut", [0.5, 0.9, 0.999])
def test_truncated_file_rejected(data, cut):
    with pytest.raises(UserError, match="truncated"):
        read_run(data[:int(len(data) * cut)])


def test_damaged_chunk_names_the_record(data):
    bad = bytearray(data)
    start = data.index(b"zstd")  # inside the first chunk record
    bad[start + 40] ^= 0xFF
    with pytest.raises(UserError, match=r"record #\d+ \(Chunk\) at byte \d+"):
        read_run(bytes(bad))


def test_not_mcap():
    with pytest.raises(UserError, match="not an MCAP file"):
        read_run(b"hello world, certainly not mcap")


def test_cli_truncated_one_line_exit_2(tmp_path, data, capsys):
    p = tmp_path / "cut.mcap"
    p.write_bytes(data[: len(data) - 100])
    assert main(["replay", str(p)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1
    assert "truncated" in err and "Traceback" not in err


def test_cli_summary_and_plots(tmp_path, data, capsys):
    p = tmp_path / "run.mcap"
    p.write_bytes(data)
    assert main(["replay", str(p), "--json", "--plot", str(tmp_path / "plots")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["request"]["seed"] == 1234 and doc["result"] == RESULT
    assert doc["counts"]["/aco/convergence"] == COLONIES * len(LEGS)
    assert all(Path(f).stat().st_size > 0 for f in doc["plots"])
    assert main(["replay", str(p)]) == 0
    text = capsys.readouterr().out
    assert "leg 1->2: 5 colonies" in text and "seed 1234" in text  # waypoints from 1


def test_plots_without_result(tmp_path, scene, grid):
    run = read_run(record(scene, grid, fail=RuntimeError("boom")))
    files = write_plots(run, tmp_path)
    mode = run.request["mode"]
    assert [f.name for f in files] == [f"space-{mode}.png", f"ddiag-{mode}.png", "tspddiag.png"]
    assert all(f.stat().st_size > 1000 for f in files)


def test_summary_offsets_and_crc_fields(data):
    # the footer is where a seeking reader expects it and its summary CRC is set
    (summary_start, _, crc) = struct.unpack("<QQI", data[-8 - 20:-8])
    assert summary_start > 0 and crc != 0


def test_huge_grid_clouds_are_subsampled(scene, grid, monkeypatch):
    import antpath.service.artifacts.recording as rec_mod

    monkeypatch.setattr(rec_mod, "GRID_CLOUD_MAX", 20)
    stride = rec_mod.grid_stride(grid.cells)
    assert stride > 1
    c = read_mcap(record(scene, grid))
    [update] = c.topic("/scene/obstacles")
    ents = {e["id"]: e for e in update["entities"]}
    meta = {m["key"]: m["value"] for m in ents["workspace"]["metadata"]}
    assert meta["grid_stride"] == str(stride)
    [saf] = c.topic("/grid/safety")
    arr = np.frombuffer(base64.b64decode(saf["data"]), "<f4").reshape(-1, 5)
    idx = rec_mod.strided(grid.cells, stride)
    assert arr.shape[0] == idx.size <= 20
    assert np.array_equal(arr[:, :3], grid.points[idx].astype("<f4"))
    assert np.array_equal(arr[:, 3], grid.S[idx].astype("<f4"))
