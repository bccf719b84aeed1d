"""The workbench page in a real browser (Debian's Chromium, headless, SwiftShader WebGL)
against a real ``antpath serve`` on loopback. Screenshots of every step go to the test's
tmp dir (``pytest --basetemp=DIR`` keeps them somewhere known)."""

from __future__ import annotations

import io
import json
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import urlsplit

import httpx
import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import BrowserContext, Page, sync_playwright

from antpath.geometry.grid import load_npz
from tests.helpers import KHI

CHROMIUM = "/usr/bin/chromium"
# off the network (no component updates, sync, QUIC probes), WebGL through SwiftShader
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                 "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--disable-default-apps", "--no-default-browser-check"]
MESH = KHI / "RS007N_J0.stl"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    data = tmp_path_factory.mktemp("web-data")
    port = free_port()
    log = open(data / "server.log", "wb")  # noqa: SIM115 - closed below
    proc = subprocess.Popen(
        [sys.executable, "-m", "antpath.service.cli.main", "serve", "--host", "127.0.0.1",
         "--port", str(port), "--data", str(data / "d"), "--workers", "1",
         "--log-level", "warning"], stdout=log, stderr=subprocess.STDOUT, env=os.environ.copy())
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 180
        while True:
            try:
                if httpx.get(f"{base}/healthz", timeout=2).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("antpath serve did not start: "
                                   + (data / "server.log").read_text(errors="replace"))
            time.sleep(0.3)
        yield base
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[BrowserContext]:
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(profile), executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS,
            viewport={"width": 1400, "height": 900}, accept_downloads=True)
        try:
            yield ctx
        finally:
            ctx.close()


class Session:
    """A page of the workbench with its request log and screenshot counter."""

    def __init__(self, ctx: BrowserContext, base: str, shots: Path) -> None:
        self.base, self.shots, self.n = base, shots, 0
        self.requests: list[str] = []
        self.errors: list[str] = []
        self.page: Page = ctx.new_page()
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        # console errors (a Content-Security-Policy violation is one); the browser's own line
        # for a 4xx answer the page expects is not
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error"
                     and not m.text.startswith("Failed to load resource") else None)
        self.page.goto(base + "/")
        self.page.wait_for_selector("body[data-ready]")

    def tid(self, name: str, nth: int | None = None):  # noqa: ANN201 - a Locator
        loc = self.page.get_by_test_id(name)
        return loc if nth is None else loc.nth(nth)

    def shot(self, name: str) -> np.ndarray:
        """Screenshot of the page (saved) and the viewport's pixels (returned)."""
        self.n += 1
        self.page.wait_for_timeout(150)  # the view renders on the next animation frame
        self.page.screenshot(path=str(self.shots / f"{self.n:02d}-{name}.png"))
        png = self.tid("viewport").screenshot()
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.float64)

    def wait(self, js: str, timeout: float = 120_000) -> None:
        self.page.wait_for_function(f"() => {js}", timeout=timeout)

    def foreign(self) -> list[str]:
        """Requests to any origin other than the server's (data: and blob: aside)."""
        own = urlsplit(self.base).netloc
        return [u for u in self.requests
                if not u.startswith(("data:", "blob:")) and urlsplit(u).netloc != own]

    def close(self) -> None:
        self.page.close()


@pytest.fixture
def session(browser: BrowserContext, server: str, tmp_path: Path) -> Iterator[Session]:
    s = Session(browser, server, tmp_path)
    yield s
    s.close()
    assert s.errors == []
    assert s.foreign() == [], "the page asked another origin"


def number(s: Session, testid: str) -> float:
    return float(s.tid(testid).inner_text())


def close(a: float, b: float) -> bool:
    """Shown figures have six significant digits."""
    return abs(a - b) <= 5e-6 * max(abs(b), 1e-12) + 1e-12


def build_mesh_scene(s: Session) -> dict:
    """Upload the KHI base, set pitch and tool, build; the scene as the API has it."""
    s.tid("upload-input").set_input_files(str(MESH))
    s.wait("document.querySelectorAll('[data-testid=mesh-row]').length === 1")
    s.tid("pitch-input").fill("0.025")
    s.tid("tool-radius-input").fill("0.01")
    s.tid("build-scene").click()
    s.wait("document.body.dataset.sceneId && document.querySelector('#status')"
           ".textContent === 'scene built'")
    scene = httpx.get(f"{s.base}/scenes/{s.page.evaluate('document.body.dataset.sceneId')}").json()
    assert scene["mesh_ids"] and scene["pitch"][0] == pytest.approx(0.025, rel=0.2)
    return scene


def fill_row(s: Session, i: int, xyz: list[float]) -> None:
    for axis, v in zip("xyz", xyz, strict=True):
        s.tid("target-row", i).get_by_test_id(f"target-{axis}").fill(repr(float(v)))


def rows(s: Session) -> list[list[float]]:
    return s.page.evaluate("window.antpath.targets.values()")


def test_workbench_upload_build_target_plan(session: Session, tmp_path: Path) -> None:
    s = session
    blank = s.shot("empty")
    scene = build_mesh_scene(s)
    built = s.shot("built")
    assert built.std() > 10, "the viewport shows nothing"
    assert np.abs(built - blank).mean() > 1, "the mesh did not change the picture"

    # a target by the table: a corner cell of the workspace (free: the mesh is inside a margin)
    lo, hi = np.array(scene["workspace"]["min"]), np.array(scene["workspace"]["max"])
    pitch = np.array(scene["pitch"])
    s.tid("target-add").click()
    fill_row(s, 0, (lo + pitch / 2 + [0, 0, (hi - lo)[2] - pitch[2]]).tolist())
    # a target by a click on the mesh: the nearest free point off its surface
    # the screen point of a point inside the base: the ray meets the mesh's surface first
    centre = s.page.evaluate(f"window.antpath.view.screenOf({json.dumps([0.0, -0.07, 0.1])})")
    assert s.page.evaluate(f"window.antpath.view.pick({centre[0]}, {centre[1]}).kind") \
        == "surface"
    s.page.mouse.click(*centre)
    s.wait("document.querySelectorAll('[data-testid=target-row]').length === 2")
    clicked = rows(s)[1]
    assert clicked is not None
    grid = load_npz(io.BytesIO(httpx.get(f"{s.base}/scenes/{scene['id']}/grid.npz").content))
    cell = int(grid.locate(np.array([clicked]))[0])
    assert cell >= 0 and grid.obs[cell] == 1, "the clicked target is not on a free point"
    # within a few cells of the mesh's surface (not somewhere far away)
    near = np.linalg.norm(grid.points[grid.obs == 0] - clicked, axis=1).min()
    assert near <= 3 * pitch.max()
    # a target by a click on the working plane, away from the mesh
    z = float(hi[2] - 1.5 * pitch[2])
    s.page.locator("#plane-z").fill(repr(z))
    corners = [[float(x), float(y), z] for x in (lo[0] + pitch[0], hi[0] - pitch[0])
               for y in (lo[1] + pitch[1], hi[1] - pitch[1])]
    # a corner of the plane that no obstacle hides from the camera
    p, at = next((c, xy) for c in corners
                 if (xy := s.page.evaluate(f"window.antpath.view.screenOf({json.dumps(c)})"))
                 and s.page.evaluate(f"window.antpath.view.pick({xy[0]}, {xy[1]})?.kind")
                 == "plane")
    s.page.mouse.click(*at)
    s.wait("document.querySelectorAll('[data-testid=target-row]').length === 3")
    on_plane = rows(s)[2]
    assert on_plane[2] == pytest.approx(p[2], abs=1e-5)
    assert np.allclose(on_plane[:2], p[:2], atol=pitch.max())
    targeted = s.shot("targets")

    s.tid("mode-select").select_option("manual")
    s.tid("preset-select").select_option("default")
    s.tid("seed-input").fill("11")
    s.tid("plan-button").click()
    s.wait("document.body.dataset.planId")
    plan_id = s.page.evaluate("document.body.dataset.planId")
    assert s.tid("plan-result").is_visible()
    drawn = s.shot("planned")
    s.tid("plan-result").screenshot(path=str(tmp_path / "04-plan-result.png"))
    assert np.abs(drawn - targeted).mean() > 0.5, "drawing the path changed nothing"

    plan = httpx.get(f"{s.base}/plans/{plan_id}").json()
    assert plan["status"] == "done" and plan["request"]["seed"] == 11
    assert np.allclose(plan["request"]["waypoints"], rows(s), rtol=0, atol=1e-12)
    res = plan["result"]
    assert close(number(s, "result-length"), res["length"])
    assert close(number(s, "result-optimum"), sum(leg["optimum"] for leg in res["legs"]))
    assert close(number(s, "result-clearance"), res["min_clearance"])
    assert s.tid("plan-progress").evaluate("e => e.value") == 1
    assert s.page.locator("#leg-table tbody tr").count() == len(res["legs"]) == 2
    visits = s.page.locator("#target-rows .visit").all_inner_texts()
    assert visits == [str(res["order"].index(i) + 1) for i in range(3)]

    with s.page.expect_download() as dl:
        s.tid("download-waypoints").click()
    got = Path(dl.value.path()).read_text()
    assert got == httpx.get(f"{s.base}/plans/{plan_id}/waypoints.txt").text
    assert len(got.splitlines()) == len(res["waypoints"])
    s.tid("program-format").select_option("kuka-krl")
    with s.page.expect_download() as dl:
        s.tid("download-program").click()
    program = httpx.get(f"{s.base}/plans/{plan_id}/program", params={"format": "kuka-krl"})
    assert Path(dl.value.path()).read_text() == program.text and "LIN" in program.text
    assert dl.value.suggested_filename in program.headers["content-disposition"]
    href = s.tid("download-mcap").get_attribute("href")
    assert href == f"/runs/{plan_id}.mcap"
    (tmp_path / "run.mcap").write_bytes(httpx.get(s.base + href).content)


def test_workbench_shows_the_api_error_of_a_target_in_an_obstacle(session: Session) -> None:
    s = session
    # a file that is no mesh: the server's verdict, next to the upload input
    junk = b"solid nothing\nendsolid nothing\n"
    s.tid("upload-input").set_input_files(
        {"name": "junk.stl", "mimeType": "model/stl", "buffer": junk})
    s.wait("document.querySelector('[data-err=file]').textContent.length > 0")
    s.shot("junk-upload")
    api = httpx.post(f"{s.base}/meshes", params={"filename": "junk.stl"}, content=junk)
    assert api.status_code == 422
    detail = api.json()["detail"]
    shown = detail if "junk.stl" in detail else f"junk.stl: {detail}"
    assert s.page.locator("[data-err=file]").inner_text() == shown
    assert s.page.locator("[data-testid=mesh-row]").count() == 0
    # a scene the server refuses (too many cells): its detail under the pitch input
    s.tid("upload-input").set_input_files(str(MESH))
    s.wait("document.querySelectorAll('[data-testid=mesh-row]').length === 1")
    s.tid("pitch-input").fill("0.0005")
    s.tid("build-scene").click()
    s.wait("document.querySelector('[data-err=pitch]').textContent.length > 0")
    s.shot("scene-error")
    refused = httpx.post(f"{s.base}/scenes",
                         json=s.page.evaluate("window.antpath.scenes.document()"))
    assert refused.status_code == 422 and refused.json()["field"] == "pitch"
    assert s.page.locator("[data-err=pitch]").inner_text() == refused.json()["detail"]
    assert "bad" in (s.tid("pitch-input").get_attribute("class") or "")
    s.page.locator("#mesh-list button").click()        # start again with an empty scene
    scene = build_mesh_scene(s)
    grid = load_npz(io.BytesIO(httpx.get(f"{s.base}/scenes/{scene['id']}/grid.npz").content))
    blocked = grid.points[np.nonzero(grid.obs == 0)[0][0]].tolist()
    free = grid.points[np.nonzero(grid.obs == 1)[0][0]].tolist()
    for xyz in (free, blocked):
        s.tid("target-add").click()
        fill_row(s, s.tid("target-row").count() - 1, xyz)
    s.tid("plan-button").click()
    s.wait("document.querySelector('[data-testid=target-error]')")
    s.shot("api-error")
    api = httpx.post(f"{s.base}/plans", json={"scene_id": scene["id"], "waypoints": rows(s)})
    assert api.status_code == 422 and api.json()["field"] == "waypoints[1]"
    err = s.tid("target-error")
    assert err.count() == 1 and err.inner_text() == api.json()["detail"]
    # shown under the row it names
    assert err.evaluate("e => e.previousElementSibling.querySelector('.idx').textContent") == "2"
    assert "planId" not in s.page.evaluate("Object.keys(document.body.dataset)")

    # drag the second row above the first; delete it again
    before = rows(s)
    s.tid("target-row", 1).locator(".handle").drag_to(s.tid("target-row", 0))
    assert rows(s) == [before[1], before[0]]
    s.tid("target-row", 0).get_by_test_id("target-delete").click()
    assert rows(s) == [before[0]]
    s.shot("reordered")


def test_workbench_replays_a_recording(session: Session, server: str, tmp_path: Path) -> None:
    s = session
    # a recording made through the API (the same a plan on the page leaves)
    mesh = httpx.post(f"{server}/meshes", params={"filename": MESH.name},
                      content=MESH.read_bytes()).json()
    doc = {"workspace": {"min": [-0.2, -0.35, 0.0], "max": [0.2, 0.2, 0.3]}, "pitch": 0.025,
           "tool": {"sphere": 0.01}, "obstacles": [{"mesh_id": mesh["id"]}]}
    scene = httpx.post(f"{server}/scenes", json=doc).json()
    req = {"scene_id": scene["id"], "waypoints": [[-0.18, -0.33, 0.28], [0.18, 0.18, 0.05]],
           "seed": 5}
    plan = httpx.post(f"{server}/plans", params={"wait": 120}, json=req).json()
    assert plan["status"] == "done"
    run = tmp_path / "recorded.mcap"
    run.write_bytes(httpx.get(f"{server}/runs/{plan['id']}.mcap").content)

    before = s.shot("before-replay")
    s.tid("replay-input").set_input_files(str(run))
    s.wait("document.body.dataset.replay")
    assert s.page.evaluate("document.body.dataset.replay") == "ok"
    after = s.shot("replayed")
    assert after.std() > 10 and np.abs(after - before).mean() > 1
    res = plan["result"]
    assert close(number(s, "result-length"), res["length"])
    assert close(number(s, "result-clearance"), res["min_clearance"])
    assert s.page.locator("[data-testid=mesh-row]").count() == 1
    assert np.allclose(rows(s), req["waypoints"], rtol=0, atol=1e-12)
    assert s.page.locator("#replay-info").inner_text().startswith("recorded.mcap: status ok")


def test_workbench_example_scene_and_blocked_cells(session: Session) -> None:
    s = session
    grid_requests: list = []
    s.page.on("requestfinished", lambda r: grid_requests.append(r)
              if r.url.endswith("/grid.npz") else None)
    s.tid("example-select").select_option(label="workcell")
    s.wait("document.querySelectorAll('[data-testid=mesh-row]').length === 2")
    assert s.tid("pitch-input").input_value() == "0.025"
    assert s.tid("tool-radius-input").input_value() == "0.02"
    s.tid("build-scene").click()
    s.wait("document.querySelector('#status').textContent === 'scene built'")
    plain = s.shot("workcell-built")
    scene = httpx.get(f"{s.base}/scenes/{s.page.evaluate('document.body.dataset.sceneId')}").json()
    assert scene["cells_xyz"] == [40, 48, 24]
    s.page.locator("#show-blocked").check()
    overlay = s.shot("workcell-blocked")
    assert np.abs(overlay - plain).mean() > 1, "the blocked cells did not show"
    drawn = s.page.evaluate("window.antpath.scenes.lattice.blockedCentres().length / 3")
    assert drawn == scene["grid"]["blocked"] > 0
    # the occupancy came by range requests: a fraction of the archive, never all of it
    size = len(httpx.get(f"{s.base}/scenes/{scene['id']}/grid.npz").content)
    assert grid_requests and all("range" in r.headers for r in grid_requests)
    got = sum(r.sizes()["responseBodySize"] for r in grid_requests)
    # (the bit-packed grid format makes this archive a few kB: then a few range requests'
    # fixed overhead is all that is asked for; on a big grid, a fraction of the archive)
    assert got < max(size / 4, 16 * 1024), (got, size)


def test_workbench_cancels_a_running_plan(session: Session) -> None:
    s = session
    s.tid("example-select").select_option(label="workcell")
    s.wait("document.querySelectorAll('[data-testid=mesh-row]').length === 2")
    s.tid("build-scene").click()
    s.wait("document.querySelector('#status').textContent === 'scene built'")
    sid = s.page.evaluate("document.body.dataset.sceneId")
    grid = load_npz(io.BytesIO(httpx.get(f"{s.base}/scenes/{sid}/grid.npz").content))
    free = grid.points[grid.obs == 1]
    assert s.tid("target-row").count() == 3  # the example's demo targets: replaced here
    s.page.locator("#targets-clear").click()
    # the paper's solver in auto mode on 16 targets: 120 legs of 100 colonies, long enough
    targets = free[np.linspace(0, len(free) - 1, 16).astype(int)].tolist()
    for k, xyz in enumerate(targets):
        s.tid("target-add").click()
        fill_row(s, k, xyz)
    s.tid("mode-select").select_option("auto")
    s.tid("preset-select").select_option("paper")
    s.tid("plan-button").click()
    s.wait("document.querySelector('#plan-state').dataset.status === 'running'")
    s.wait("document.querySelector('#plan-progress').value > 0")
    s.shot("running")
    s.page.locator("#cancel-button").click()
    s.wait("document.querySelector('#plan-state').dataset.status === 'cancelled'")
    s.shot("cancelled")
    newest = httpx.get(f"{s.base}/plans", params={"limit": 1}).json()["items"][0]
    assert newest["status"] == "cancelled" and newest["request"]["preset"] == "paper"
    assert "planId" not in s.page.evaluate("Object.keys(document.body.dataset)")
    assert s.tid("plan-result").is_hidden()


# ----------------------------------------------------------------------------- a new user


def viewport_pixel(s: Session, pixels: np.ndarray, xyz: list[float]) -> np.ndarray:
    """The viewport's colour (RGB) at the screen point of a world point."""
    at = s.page.evaluate(f"window.antpath.view.screenOf({json.dumps(xyz)})")
    box = s.tid("viewport").bounding_box()
    assert at is not None and box is not None
    return pixels[int(at[1] - box["y"]), int(at[0] - box["x"])]


def test_paper75_example_shows_its_point_obstacles_and_loads_the_demo_targets(
        session: Session) -> None:
    from antpath.service.cli.commands.demo import RUNS

    s = session
    s.tid("example-select").select_option(label="paper75")
    s.wait("document.querySelectorAll('[data-testid=target-row]').length === 4")
    assert not s.page.locator("#show-blocked").is_checked()
    pixels = s.shot("paper75-example")
    # the point obstacles are drawn before any build, without "show blocked cells"
    doc = json.loads((Path(__file__).resolve().parents[2] / "service" / "examples"
                      / "paper75.json").read_text())
    scene = httpx.post(f"{s.base}/scenes", json=doc).json()
    grid = load_npz(io.BytesIO(httpx.get(f"{s.base}/scenes/{scene['id']}/grid.npz").content))
    blocked = grid.points[grid.obs == 0]
    assert s.page.evaluate("window.antpath.view.pointObstacles()") == len(blocked) == 8
    dark = [viewport_pixel(s, pixels, p.tolist()) for p in blocked]
    assert sum(float(c.sum()) < 3 * 90 for c in dark) >= 6, dark  # drawn, dark, where they are
    # the demo's targets for this scene (points 1, 50, 5, 25), preset and seed
    run = next(r for r in RUNS if r.scene == "paper75.json")
    want = [grid.points[p - 1].tolist() for p in run.request.points]
    assert np.allclose(rows(s), want, atol=1e-9)
    assert s.tid("preset-select").input_value() == run.request.preset == "paper"
    assert s.tid("seed-input").input_value() == str(run.request.seed)
    s.tid("example-select").select_option(label="rs010n")
    s.wait("document.querySelectorAll('[data-testid=target-row]').length === 4 && "
           "window.antpath.targets.values()[0][0] === 0.425")
    rs = next(r for r in RUNS if r.scene == "rs010n.json")
    assert np.allclose(rows(s), rs.request.waypoints, atol=1e-12)
    s.shot("rs010n-example")


def test_fit_to_meshes_keeps_the_pitch_typed(session: Session) -> None:
    s = session
    s.tid("upload-input").set_input_files(str(MESH))
    s.wait("document.querySelectorAll('[data-testid=mesh-row]').length === 1")
    s.tid("pitch-input").fill("0.03")
    s.page.locator("#fit-workspace").click()
    assert s.tid("pitch-input").input_value() == "0.03"
    lo = np.array([float(s.page.locator(f"#ws-min-{a}").input_value()) for a in "xyz"])
    hi = np.array([float(s.page.locator(f"#ws-max-{a}").input_value()) for a in "xyz"])
    cells = (hi - lo) / 0.03
    assert np.allclose(cells, np.round(cells), atol=1e-6), cells  # the box is rounded
    mesh = s.page.evaluate("(() => { const b = window.antpath.view.bounds().makeEmpty();"
                           " for (const m of window.antpath.scenes.meshes) b.expandByObject"
                           "(m.object); return [b.min.toArray(), b.max.toArray()]; })()")
    assert np.all(lo <= np.array(mesh[0]) + 1e-9) and np.all(hi >= np.array(mesh[1]) - 1e-9)
    s.tid("build-scene").click()
    s.wait("document.querySelector('#status').textContent === 'scene built'")
    scene = httpx.get(f"{s.base}/scenes/{s.page.evaluate('document.body.dataset.sceneId')}")
    assert np.allclose(scene.json()["pitch"], 0.03, rtol=1e-9)
    s.shot("fitted")


def test_the_scene_line_describes_an_opened_recording(session: Session, server: str,
                                                      tmp_path: Path) -> None:
    s = session
    mesh = httpx.post(f"{server}/meshes", params={"filename": MESH.name},
                      content=MESH.read_bytes()).json()
    doc = {"workspace": {"min": [-0.2, -0.35, 0.0], "max": [0.2, 0.2, 0.3]}, "pitch": 0.05,
           "tool": {"sphere": 0.01}, "obstacles": [{"mesh_id": mesh["id"]}]}
    scene = httpx.post(f"{server}/scenes", json=doc).json()
    plan = httpx.post(f"{server}/plans", params={"wait": 120}, json={
        "scene_id": scene["id"], "waypoints": [[-0.18, -0.33, 0.28], [0.18, 0.18, 0.05]],
        "seed": 5}).json()
    run = tmp_path / "other.mcap"
    run.write_bytes(httpx.get(f"{server}/runs/{plan['id']}.mcap").content)
    s.tid("example-select").select_option(label="paper75")
    s.wait("document.querySelectorAll('[data-testid=target-row]').length === 4")
    s.tid("build-scene").click()
    s.wait("document.querySelector('#status').textContent === 'scene built'")
    assert "5 × 5 × 3 cells" in s.page.locator("#scene-info").inner_text()
    s.tid("replay-input").set_input_files(str(run))
    s.wait("document.body.dataset.replay")
    line = s.page.locator("#scene-info").inner_text()
    assert "recording" in line and scene["cells_xyz"] and \
        " × ".join(map(str, scene["cells_xyz"])) in line, line
    from antpath.service.artifacts.replay import read_run

    assert read_run(run).scene_hash[:12] in line and "5 × 5 × 3" not in line
    assert "1 mesh" in line
    s.shot("recording-scene-line")


def test_axis_triad_and_scale_bar(session: Session) -> None:
    s = session
    s.tid("example-select").select_option(label="rs010n")
    s.wait("document.querySelectorAll('[data-testid=target-row]').length === 4")
    pixels = s.shot("triad-scale")
    labels = s.page.locator("#axis-triad .axis")
    assert labels.all_inner_texts() == ["x", "y", "z"]
    assert all(label.is_visible() for label in labels.all())
    # three coloured arrows in the corner: red x, green y, blue z
    corner = pixels[-110:, :110].reshape(-1, 3)
    red = ((corner[:, 0] > 170) & (corner[:, 1] < 110) & (corner[:, 2] < 110)).sum()
    green = ((corner[:, 1] > 130) & (corner[:, 0] < 110) & (corner[:, 2] < 130)).sum()
    blue = ((corner[:, 2] > 170) & (corner[:, 0] < 110) & (corner[:, 1] < 150)).sum()
    assert min(red, green, blue) > 20, (red, green, blue)

    def bar() -> tuple[float, float, float]:
        text = s.page.locator("#scale-bar .label").inner_text()
        width = s.page.locator("#scale-bar .bar").bounding_box()["width"]
        return float(text.split()[0]), width, s.page.evaluate("window.antpath.view.unitsPerPixel()")

    length, width, per_px = bar()
    mantissa = length / 10 ** np.floor(np.log10(length))
    assert round(mantissa, 9) in (1.0, 2.0, 5.0), length
    assert 30 <= width <= 200 and abs(width * per_px - length) <= 0.03 * length
    box = s.tid("viewport").bounding_box()
    s.page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    for _ in range(6):
        s.page.mouse.wheel(0, -200)
        s.page.wait_for_timeout(60)
    s.page.wait_for_timeout(300)
    zoomed = bar()
    assert zoomed[2] < per_px  # closer: fewer units per pixel, and the bar says so
    assert abs(zoomed[1] * zoomed[2] - zoomed[0]) <= 0.03 * zoomed[0]
    s.shot("triad-scale-zoomed")


def test_an_error_under_its_field_does_not_repeat_the_field(session: Session) -> None:
    s = session
    s.tid("pitch-input").fill("0")
    s.tid("build-scene").click()
    s.wait("document.querySelector('[data-err=pitch]').textContent.length > 0")
    api = httpx.post(f"{s.base}/scenes",
                     json=s.page.evaluate("window.antpath.scenes.document()")).json()
    assert api["field"] == "pitch" and api["detail"].startswith("pitch: ")
    shown = s.page.locator("[data-err=pitch]").inner_text()
    assert shown == api["detail"].removeprefix("pitch: "), shown
    s.shot("pitch-error")
