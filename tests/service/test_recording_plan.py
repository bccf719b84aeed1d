"""Recording real plans: result equality with plan_report, --verify, the plan CLI's file."""

from __future__ import annotations

import io
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from antpath.geometry.grid import build_grid
from antpath.request import PlanRequest
from antpath.service.artifacts.recording import PlanRecorder
from antpath.service.artifacts.replay import read_run, verify_run
from antpath.service.cli.main import main
from antpath.service.storage.scenefile import load_scene_file
from tests.helpers import plan_doc

EXAMPLES = Path(__file__).resolve().parents[2] / "service" / "examples"
SCHEMAS = Path(__file__).parent / "foxglove_schemas"
COLONIES = 6
PARAMS = {"colonies": COLONIES, "ants": 6}


@pytest.fixture(scope="module")
def paper():
    scene = load_scene_file(EXAMPLES / "paper75.json")
    return scene, build_grid(scene)


@pytest.fixture(scope="module")
def mesh_scene(tmp_path_factory):
    """A small scene with a real mesh file (so the attachments matter)."""
    import trimesh

    d = tmp_path_factory.mktemp("scene")
    (d / "block.stl").write_bytes(trimesh.creation.box(extents=(0.3, 0.3, 0.6))
                                  .export(file_type="stl"))
    doc = {"workspace": {"min": [0, 0, 0], "max": [1, 1, 0.6]}, "cells": [5, 5, 3],
           "tool": {"sphere": 0.02}, "connectivity": "26",
           "obstacles": [{"mesh": "block.stl", "position": [0.5, 0.5, 0.3]},
                         {"box": {"min": [0.8, 0.0, 0.0], "max": [1.0, 0.2, 0.2]}}]}
    (d / "scene.json").write_text(json.dumps(doc))
    scene = load_scene_file(d / "scene.json")
    return d / "scene.json", scene, build_grid(scene)


def _record(scene, grid, request) -> tuple[bytes, dict]:
    buf = io.BytesIO()
    with PlanRecorder(buf, scene=scene, request=request, grid=grid) as rec:
        doc = plan_doc(scene, grid, request, observer=rec)
        rec.result(doc)
    return buf.getvalue(), doc


@pytest.fixture(scope="module")
def manual(mesh_scene):
    _, scene, grid = mesh_scene
    req = PlanRequest(waypoints=((0.1, 0.1, 0.1), (0.9, 0.9, 0.5), (0.1, 0.9, 0.1)), seed=11,
                      params=PARAMS)
    data, doc = _record(scene, grid, req)
    return data, doc, req


@pytest.fixture(scope="module")
def auto(paper):
    scene, grid = paper
    req = PlanRequest(points=(1, 50, 5, 25), mode="auto", preset="paper", seed=3,
                      params=PARAMS)  # the paper: ants on every pair (Dtsp) and the TSP
    data, doc = _record(scene, grid, req)
    return data, doc, req


def test_result_channel_equals_plan_report(manual):
    data, doc, req = manual
    run = read_run(data)
    assert run.result == json.loads(json.dumps(doc))
    assert run.request == req.to_doc() and run.status == "ok"


def test_channel_counts_manual(manual):
    data, doc, _ = manual
    run = read_run(data)
    legs = len(doc["legs"])
    assert legs == 2
    assert run.counts["/aco/convergence"] == legs * COLONIES
    assert run.counts["/aco/best_path"] == legs * COLONIES
    assert run.counts.get("/aco/tsp", 0) == 0
    for k in ("/scene/obstacles", "/grid/occupancy", "/grid/safety", "/plan/result"):
        assert run.counts[k] == 1
    assert [leg["colonies"] for leg in run.legs] == [COLONIES] * legs


def test_channel_counts_auto(auto):
    data, doc, _ = auto
    run = read_run(data)
    pairs = {tuple(leg["leg"]) for leg in run.legs}
    assert run.counts["/aco/convergence"] == sum(leg["colonies"] for leg in run.legs)
    assert all(leg["colonies"] == COLONIES for leg in run.legs)
    assert len(pairs) >= 3  # the Dtsp legs
    assert run.counts["/aco/tsp"] == COLONIES
    assert run.result["order"] == doc["order"]


def test_foxglove_messages_valid(auto):
    data, _, _ = auto
    validators = {p.stem: jsonschema.Draft202012Validator(json.loads(p.read_text()))
                  for p in SCHEMAS.glob("foxglove.*.json")}
    for schema, _, message in make_reader(io.BytesIO(data), validate_crcs=True).iter_messages():
        if schema.name in validators:
            validators[schema.name].validate(json.loads(message.data))


def test_verify_passes_on_fresh_run(manual):
    report = verify_run(manual[0])
    assert report.identical, report.differences
    assert report.grid_hash_recorded == report.grid_hash_replayed


def _rewrite_request(data: bytes, **changes) -> bytes:
    """The same recording with the request in the metadata changed."""
    reader = make_reader(io.BytesIO(data))
    summary = reader.get_summary()
    out = io.BytesIO()
    w = Writer(out, enable_data_crcs=True)
    header = reader.get_header()
    w.start(header.profile, header.library)
    sids = {sid: w.register_schema(s.name, s.encoding, s.data)
            for sid, s in summary.schemas.items()}
    cids = {cid: w.register_channel(c.topic, c.message_encoding, sids[c.schema_id])
            for cid, c in summary.channels.items()}
    for m in reader.iter_metadata():
        meta = dict(m.metadata)
        if m.name == "antpath":
            req = json.loads(meta["request"])
            req.update(changes)
            meta["request"] = json.dumps(req)
        w.add_metadata(m.name, meta)
    for a in reader.iter_attachments():
        w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
    for _, ch, msg in reader.iter_messages(log_time_order=False):
        w.add_message(cids[ch.id], msg.log_time, msg.data, msg.publish_time, msg.sequence)
    w.finish()
    return out.getvalue()


def test_verify_fails_on_altered_seed(manual, tmp_path, capsys):
    p = tmp_path / "seed.mcap"
    p.write_bytes(_rewrite_request(manual[0], seed=12))
    report = verify_run(p)
    assert not report.identical and any(d.startswith("seed") for d in report.differences)
    assert main(["replay", str(p), "--verify"]) == 1
    assert "DIFFERENT" in capsys.readouterr().out


def test_verify_fails_on_altered_waypoint(manual, tmp_path):
    req = manual[2].to_doc()
    wp = req["waypoints"]
    wp[1] = [0.9, 0.1, 0.5]
    report = verify_run(_rewrite_request(manual[0], waypoints=wp))
    assert not report.identical
    assert any(d.startswith("waypoints") or d.startswith("legs") for d in report.differences)


def test_plan_cli_writes_one_mcap_and_replay_verifies(mesh_scene, tmp_path, capsys):
    scene_path, _, _ = mesh_scene
    out = tmp_path / "out"
    assert main(["plan", str(scene_path), "--waypoints", "0.1,0.1,0.1;0.9,0.9,0.5",
                 "--seed", "5", "--colonies", str(COLONIES), "--ants", "5", "--quiet",
                 "--json", "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    runs = list(out.glob("*.mcap"))
    assert len(runs) == 1
    assert main(["replay", str(runs[0]), "--verify", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["verify"]["identical"] is True
    doc.pop("recording", None)
    assert summary["result"] == doc


def test_default_auto_records_no_ant_legs_and_one_order_per_new_best(paper):
    scene, grid = paper
    free = [int(i) + 1 for i in np.flatnonzero(np.asarray(grid.obs) == 1)][:20]
    req = PlanRequest(points=tuple(free), mode="auto", seed=5)
    data, doc = _record(scene, grid, req)
    run = read_run(data)
    assert "/aco/convergence" not in run.counts  # seeded ants skipped: they cannot improve
    assert any("skipped" in n for n in doc["notes"])
    tsp = [json.loads(m.data) for _, ch, m in make_reader(io.BytesIO(data)).iter_messages()
           if ch.topic == "/aco/tsp"]
    assert len(tsp) == len(doc["tsp_history"]) > 0
    best = np.minimum.accumulate([t["length"] for t in tsp])
    with_order = [t for t in tsp if t["order"]]
    assert 0 < len(with_order) < len(tsp)  # only the colonies that matched the best so far
    assert [t["colony"] for t in with_order] == [0] + [i for i in range(1, len(tsp))
                                                      if best[i] < best[i - 1]]
    assert sorted(doc["order"]) == list(range(20)) and doc["order"][0] == 0
