"""No request reads or writes outside the data directory; uploads are limited while they
stream. A secret file sits next to the data directory; no response may ever contain it."""

from __future__ import annotations

import asyncio
import itertools
import json
import socket
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from antpath.service.server.app import create_app
from tests.service import corpus

SECRET = b"TOP-SECRET-4f1b2c-do-not-serve"
TRAVERSALS = ["..", "../..", "..%2f..%2fsecret.txt", "%2e%2e", "%2e%2e%2f%2e%2e%2fsecret.txt",
              "..%252f..%252fsecret.txt", "....//....//secret.txt", "%c0%ae%c0%ae%2fsecret.txt",
              "..\\..\\secret.txt", "%2fetc%2fpasswd", "antpath.sqlite3", "..%00",
              "a" * 129]


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    base = tmp_path_factory.mktemp("sec")
    (base / "secret.txt").write_bytes(SECRET)
    (base / "secret.stl").write_bytes(SECRET)
    return base


@pytest.fixture(scope="module")
def data(root: Path) -> Path:
    return root / "data"


@pytest.fixture(scope="module")
def client(data: Path) -> Iterator[TestClient]:
    with TestClient(create_app(data, workers=1, max_cells=50_000),
                    raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def stored(client: TestClient) -> dict[str, Any]:
    mesh = client.post("/meshes", files={"file": ("cube.stl", corpus.good_stl())}).json()
    scene = client.post("/scenes", json=dict(corpus.W, obstacles=[
        {"mesh_id": mesh["id"], "scale": 0.5, "position": [2, 2, 2]}])).json()
    plan = client.post("/plans?wait=60", json={"scene_id": scene["id"], "points": [1, 64],
                                               "seed": 1, "params": {"colonies": 2,
                                                                     "ants": 3}}).json()
    assert plan["status"] == "done", plan
    return {"mesh": mesh, "scene": scene, "plan": plan}


def fresh_stl(key: str) -> bytes:
    """A valid STL of its own for each key (so that each upload is stored anew)."""
    import zlib

    import trimesh

    z = 1 + (zlib.crc32(key.encode()) % 10_000) / 1e5
    out = trimesh.creation.box(extents=(1, 1, z)).export(file_type="stl")
    return out if isinstance(out, bytes) else out.encode()


def outside_files(root: Path, data: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*")
                  if data not in p.parents and p != data)


def assert_no_secret(r: httpx.Response) -> None:
    assert SECRET not in r.content, (r.request.url, r.status_code)
    assert b"SQLite format" not in r.content, r.request.url


# ----------------------------------------------------------------------------- names and ids


@pytest.mark.parametrize("name", ["../../evil.stl", "../evil.stl", "/tmp/evil.stl",
                                  "..\\..\\evil.stl", "a/../../evil.stl", "./../evil.stl",
                                  "%2e%2e%2fevil.stl", "~/evil.stl", "evil.stl/../../x.stl"])
@pytest.mark.parametrize("how", ["multipart", "raw"])
def test_upload_names_cannot_escape(client: TestClient, root: Path, data: Path, name: str,
                                    how: str) -> None:
    before = outside_files(root, data)
    # a fresh mesh each time, so that the name is really stored
    mesh = fresh_stl(name + how)
    if how == "multipart":
        r = client.post("/meshes", files={"file": (name, mesh)})
    else:
        r = client.post("/meshes", params={"filename": name}, content=mesh,
                        headers={"content-type": "application/octet-stream"})
    assert r.status_code in (200, 201, 422), r.text
    if r.status_code < 300:
        doc = r.json()
        assert "/" not in doc["filename"] and "\\" not in doc["filename"]
        assert ".." not in doc["filename"].replace("...", "")
        f = client.get(f"/meshes/{doc['id']}/file")
        assert f.status_code == 200 and f.content == mesh
        cd = f.headers["content-disposition"]
        assert "\r" not in cd and "\n" not in cd and "/" not in cd.split("filename", 1)[1]
    assert outside_files(root, data) == before
    stored = sorted(p.name for p in (data / "meshes").iterdir())
    assert all(len(n.split(".")[0]) == 64 for n in stored), stored


def test_header_injection_through_a_file_name(client: TestClient) -> None:
    mesh = fresh_stl("inject")
    r = client.post("/meshes", params={"filename": 'x"\r\nX-Evil: 1\r\n.stl'}, content=mesh,
                    headers={"content-type": "application/octet-stream"})
    if r.status_code >= 300:
        assert r.status_code == 422
        return
    f = client.get(f"/meshes/{r.json()['id']}/file")
    assert f.status_code == 200 and "x-evil" not in f.headers
    assert "\n" not in f.headers["content-disposition"]


@pytest.mark.parametrize("bad", TRAVERSALS)
def test_ids_cannot_escape(client: TestClient, stored: dict[str, Any], root: Path,
                           data: Path, bad: str) -> None:
    urls = [f"/meshes/{bad}", f"/meshes/{bad}/file", f"/scenes/{bad}",
            f"/scenes/{bad}/grid.npz", f"/scenes/{bad}/pre.txt", f"/plans/{bad}",
            f"/plans/{bad}/waypoints.txt", f"/plans/{bad}/waypoints.csv", f"/runs/{bad}.mcap",
            f"/runs/{bad}"]
    if bad.strip(".").strip("/"):       # httpx itself resolves /x/.. (dot segments)
        urls.append(f"/meshes/{stored['mesh']['id']}/{bad}")
    for url in urls:
        r = client.get(url)
        if r.request.url.path == "/":   # httpx resolved /meshes/.. to the workbench page
            assert r.headers["content-type"].startswith("text/html")
            assert_no_secret(r)
            continue
        assert r.status_code in (404, 405, 422), (url, r.status_code, r.text[:200])
        assert r.headers["content-type"].startswith("application/problem+json"), url
        assert_no_secret(r)
    for url in (f"/meshes/{bad}", f"/plans/{bad}"):
        r = client.delete(url)
        assert r.status_code in (404, 405, 422), (url, r.status_code)
    assert (root / "secret.txt").read_bytes() == SECRET
    assert (data / "antpath.sqlite3").exists()
    assert client.get(f"/meshes/{stored['mesh']['id']}").status_code == 200


@pytest.mark.parametrize("obstacle", [
    {"mesh": "/etc/passwd"}, {"mesh": "../secret.stl"}, {"mesh": "../../secret.stl"},
    {"mesh": str(Path("/") / "etc" / "hostname")}, {"mesh": "file:///etc/passwd"},
    {"mesh_id": "../secret.stl"}, {"mesh_id": "/etc/passwd"}, {"mesh_id": "..%2fsecret.stl"},
    {"mesh_id": "../meshes/../../secret"}, {"mesh_id": "antpath.sqlite3"},
])
def test_scene_fields_cannot_name_files(client: TestClient, stored: dict[str, Any],
                                        obstacle: dict[str, str]) -> None:
    r = client.post("/scenes", json=dict(corpus.W, obstacles=[obstacle]))
    assert r.status_code == 422, r.text
    doc = r.json()
    assert doc["field"].startswith("obstacles[0].mesh"), doc
    if "mesh" in obstacle:
        assert "server paths are not accepted" in doc["detail"]
    assert_no_secret(r)


# ----------------------------------------------------------------------------- upload limits


def _scope(path: str, query: bytes, headers: list[tuple[bytes, bytes]]) -> dict[str, Any]:
    return {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1",
            "method": "POST", "scheme": "http", "path": path, "raw_path": path.encode(),
            "query_string": query, "root_path": "", "headers": [(b"host", b"test"), *headers],
            "client": ("127.0.0.1", 5000), "server": ("127.0.0.1", 80)}


def drive(app: Any, path: str, query: bytes, headers: list[tuple[bytes, bytes]],
          chunk: bytes, chunks: int) -> tuple[int, dict[str, str], bytes, int]:
    """Call the ASGI app with a streamed body; (status, headers, body, bytes it pulled)."""
    pulled = 0
    source = itertools.islice(itertools.repeat(chunk), chunks)
    sent: list[dict[str, Any]] = []

    async def receive() -> dict[str, Any]:
        nonlocal pulled
        part = next(source, None)
        if part is None:
            return {"type": "http.request", "body": b"", "more_body": False}
        pulled += len(part)
        return {"type": "http.request", "body": part, "more_body": True}

    async def send(message: dict[str, Any]) -> None:
        sent.append(message)

    asyncio.run(app(_scope(path, query, headers), receive, send))
    start = next(m for m in sent if m["type"] == "http.response.start")
    body = b"".join(m.get("body", b"") for m in sent if m["type"] == "http.response.body")
    hdrs = {k.decode().lower(): v.decode() for k, v in start["headers"]}
    return start["status"], hdrs, body, pulled


LIMIT = 64 * 1024
CHUNK = b"\0" * 16384


@pytest.mark.parametrize("path, query, ctype", [
    ("/meshes", b"filename=big.stl", b"application/octet-stream"),
    ("/meshes", b"", b"multipart/form-data; boundary=xyz"),
    ("/scenes", b"", b"application/json"),
    ("/plans", b"", b"application/json"),
])
def test_chunked_body_over_the_limit_is_cut_while_streaming(tmp_path: Path, path: str,
                                                            query: bytes, ctype: bytes) -> None:
    app = create_app(tmp_path, workers=1, max_upload=LIMIT)
    chunks = 16384                       # 256 MiB on offer, no Content-Length
    body = CHUNK
    if ctype.startswith(b"multipart"):
        body = (b"--xyz\r\nContent-Disposition: form-data; name=\"file\"; filename=\"b.stl\""
                b"\r\nContent-Type: application/octet-stream\r\n\r\n" + CHUNK)[:len(CHUNK)]
    status, headers, out, pulled = drive(app, path, query, [(b"content-type", ctype),
                                                            (b"transfer-encoding", b"chunked")],
                                         body, chunks)
    assert status == 413, out[:300]
    assert headers["content-type"].startswith("application/problem+json")
    doc = json.loads(out)
    assert doc["status"] == 413 and str(LIMIT) in doc["detail"]
    # the server stopped reading just past the limit instead of buffering 256 MiB
    assert pulled <= LIMIT + len(CHUNK), pulled
    assert list((tmp_path / "meshes").iterdir()) == []


def test_content_length_over_the_limit_is_refused_before_reading(tmp_path: Path) -> None:
    app = create_app(tmp_path, workers=1, max_upload=LIMIT)
    status, _, out, pulled = drive(app, "/meshes", b"filename=big.stl",
                                   [(b"content-type", b"application/octet-stream"),
                                    (b"content-length", str(10 * LIMIT).encode())],
                                   CHUNK, 40)
    assert status == 413 and pulled == 0, (status, pulled)
    for bad in (b"-1", b"abc", b"1e9"):
        status, _, out, _ = drive(app, "/meshes", b"filename=big.stl",
                                  [(b"content-type", b"application/octet-stream"),
                                   (b"content-length", bad)], CHUNK, 1)
        assert status == 400, (bad, status, out)


def test_body_just_under_the_limit_is_read(tmp_path: Path) -> None:
    app = create_app(tmp_path, workers=1, max_upload=LIMIT)
    status, _, out, pulled = drive(app, "/meshes", b"filename=junk.stl",
                                   [(b"content-type", b"application/octet-stream")],
                                   CHUNK, LIMIT // len(CHUNK))
    assert status == 422 and pulled == LIMIT, (status, pulled, out[:200])   # junk, not 413


def test_chunked_upload_over_real_sockets(tmp_path: Path) -> None:
    """The same against a real ``antpath serve``: 413 arrives, the server did not swallow it
    all, and it still answers."""
    from bench.bench_load import Server

    with Server(tmp_path / "data", workers=1, max_upload=LIMIT) as server:
        rss0 = server.rss()
        s = socket.create_connection(("127.0.0.1", server.port), timeout=10)
        s.sendall(b"POST /meshes?filename=big.stl HTTP/1.1\r\nHost: x\r\n"
                  b"Content-Type: application/octet-stream\r\nTransfer-Encoding: chunked\r\n\r\n")
        chunk = b"%x\r\n" % len(CHUNK * 4) + CHUNK * 4 + b"\r\n"
        sent, reply = 0, b""
        s.settimeout(0.05)
        deadline = time.monotonic() + 30
        while sent < 512 * 1024 * 1024 and time.monotonic() < deadline:
            try:
                s.sendall(chunk)
                sent += len(chunk)
            except (BrokenPipeError, ConnectionResetError, TimeoutError):
                pass
            try:
                got = s.recv(65536)
                if got:
                    reply += got
                    break
                break
            except (TimeoutError, BlockingIOError):
                continue
            except ConnectionResetError:
                break
        s.settimeout(5)
        try:
            while b"\r\n\r\n" not in reply:
                got = s.recv(65536)
                if not got:
                    break
                reply += got
        except OSError:
            pass
        s.close()
        assert reply.startswith(b"HTTP/1.1 413"), reply[:200]
        assert sent < 64 * 1024 * 1024, sent        # refused early, not after 512 MiB
        assert server.rss() - rss0 < 64 * 1024 * 1024
        assert httpx.get(f"{server.url}/healthz").status_code == 200
        assert list((tmp_path / "data" / "meshes").iterdir()) == []



# ----------------------------------------------------------------------------- planted links


def _plant(link: Path, target: Path) -> None:
    link.unlink(missing_ok=True)
    link.symlink_to(target)


def test_planted_symlinks_are_not_followed_out(tmp_path: Path) -> None:
    """Links planted in the data directory (a recording, a mesh, the grid's files) that
    point outside it are never served or written through."""
    secret = tmp_path / "secret.txt"
    secret.write_bytes(SECRET)
    data = tmp_path / "data"
    with TestClient(create_app(data, workers=1, max_cells=50_000),
                    raise_server_exceptions=False) as c:
        mesh = c.post("/meshes", files={"file": ("cube.stl", corpus.good_stl())}).json()
        scene = c.post("/scenes", json=dict(corpus.W, obstacles=[
            {"mesh_id": mesh["id"], "scale": 0.5, "position": [2, 2, 2]}])).json()
        plan = c.post("/plans?wait=60", json={"scene_id": scene["id"], "points": [1, 64],
                                              "seed": 1, "params": {"colonies": 2,
                                                                    "ants": 3}}).json()
        assert plan["status"] == "done"
        h = scene["content_hash"]
        links = {f"/runs/{plan['id']}.mcap": data / "runs" / f"{plan['id']}.mcap",
                 f"/meshes/{mesh['id']}/file": data / "meshes" / f"{mesh['id']}.stl",
                 f"/scenes/{scene['id']}/grid.npz": data / "grids" / f"{h}.npz",
                 f"/scenes/{scene['id']}/pre.txt": data / "grids" / f"{h}.pre.txt"}
        for url, link in links.items():
            _plant(link, secret)
            r = c.get(url)
            assert SECRET not in r.content, f"{url} served {link} -> {secret}"
            assert not link.is_symlink()
            if url.endswith("pre.txt"):          # rebuilt from the grid
                assert r.status_code == 200 and r.text.startswith("nodes ")
            else:
                assert r.status_code >= 400, (url, r.status_code)
                assert r.headers["content-type"].startswith("application/problem+json")
        # a scene that needs the linked mesh does not read through the link either
        r = c.post("/scenes", json=dict(corpus.W, cells=[4, 4, 3], obstacles=[
            {"mesh_id": mesh["id"], "scale": 0.5, "position": [2, 2, 2]}]))
        assert r.status_code >= 400 and SECRET not in r.content, r.text
        assert c.get("/healthz").status_code == 200
    assert secret.read_bytes() == SECRET


def test_planted_symlink_is_not_written_through(tmp_path: Path) -> None:
    """An upload whose file name is taken by a link to an outside file must not write
    there, nor register the outside file as the mesh."""
    outside = tmp_path / "outside.stl"
    outside.write_bytes(SECRET)
    data = tmp_path / "data"
    mesh = corpus.good_stl()
    import hashlib

    sha = hashlib.sha256(mesh).hexdigest()
    with TestClient(create_app(data, workers=1), raise_server_exceptions=False) as c:
        _plant(data / "meshes" / f"{sha}.stl", outside)
        dangling = tmp_path / "dangling.stl"
        r = c.post("/meshes", files={"file": ("cube.stl", mesh)})
        assert r.status_code == 201, r.text
        assert outside.read_bytes() == SECRET
        assert not dangling.exists()
        f = c.get(f"/meshes/{sha}/file")
        assert f.status_code == 200 and f.content == mesh


# ----------------------------------------------------------------------------- uploaded runs


def _recording(scene_doc: dict[str, Any], params: dict[str, Any]) -> bytes:
    """A well-formed recording whose request and scene were never checked by the API."""
    from antpath.geometry.grid import build_grid
    from antpath.geometry.scene import parse_scene
    from antpath.request import PlanRequest
    from antpath.service.artifacts.recording import mcap_bytes

    small = parse_scene({**corpus.W, "cells": [2, 2, 2]})
    request = PlanRequest(points=(1, 2), seed=1, params=params)
    data = mcap_bytes(small, build_grid(small), request, {"waypoints": [], "points": []})
    if scene_doc is corpus.W:
        return data
    # the same recording with another scene document in its metadata
    from antpath.service.artifacts.replay import read_mcap

    assert read_mcap(data).metadata
    import io

    from mcap.writer import Writer

    contents = read_mcap(data)
    buf = io.BytesIO()
    w = Writer(buf)
    w.start(profile=contents.header.profile if contents.header else "",
            library=contents.header.library if contents.header else "")
    for name, meta in contents.metadata.items():
        meta = dict(meta)
        if "scene" in meta:
            meta["scene"] = json.dumps(scene_doc)
        w.add_metadata(name, meta)
    ids: dict[str, int] = {}
    for m in contents.messages:
        if m.topic not in ids:
            ch = next(c for c in contents.channels.values() if c.topic == m.topic)
            sc = contents.schemas[ch.schema_id]
            sid = w.register_schema(sc.name, sc.encoding, sc.data)
            ids[m.topic] = w.register_channel(m.topic, ch.message_encoding, sid, ch.metadata)
        w.add_message(ids[m.topic], m.log_time, json.dumps(m.data).encode(), m.log_time,
                      m.sequence)
    w.finish()
    return buf.getvalue()


@pytest.mark.parametrize("scene_doc, params, field", [
    (corpus.W, {"colonies": 10**9, "ants": 4}, "request.params.colonies"),
    (corpus.W, {"ants": 10**8}, "request.params.ants"),
    ({**corpus.W, "cells": [60, 60, 60]}, {"colonies": 2, "ants": 2}, "cells"),
])
def test_uploaded_recording_is_held_to_the_service_limits(tmp_path: Path,
                                                          scene_doc: dict[str, Any],
                                                          params: dict[str, Any],
                                                          field: str) -> None:
    """POST /runs/replay?verify=true re-runs the upload in the API process: it must not
    accept work that POST /plans or /scenes would refuse."""
    data = _recording(scene_doc, params)
    with TestClient(create_app(tmp_path, workers=1, max_cells=50_000),
                    raise_server_exceptions=False) as c:
        t = time.monotonic()
        r = c.post("/runs/replay?verify=true", content=data,
                   headers={"content-type": "application/octet-stream"})
        assert time.monotonic() - t < 30
        assert r.status_code == 422, r.text[:300]
        assert r.json()["field"].startswith(field), r.json()
