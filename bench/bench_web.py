"""The workbench page in headless Chromium (Debian's, SwiftShader WebGL) against a real
``antpath serve`` on loopback: the page's transferred bytes, the first render of the
workcell example and of a 100k-triangle mesh, and the frame time of each view.

``python -m bench.bench_web [--runs N]`` prints the figures; ``python -m bench --only web``
writes them into docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench.common import Section, median, table  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
        "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]
GOAL_BYTES = 1_000_000

# time one synchronous frame: render, then read a pixel (waits until the GPU is done)
FRAME_JS = """() => {
  const v = window.antpath.view, gl = v.renderer.getContext(), px = new Uint8Array(4);
  const times = [];
  for (let i = 0; i < 7; i++) {
    v.controls.rotateLeft?.(0.05);
    const t = performance.now();
    v.renderer.render(v.scene, v.camera);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    times.push(performance.now() - t);
  }
  times.sort((a, b) => a - b);
  return times[3];
}"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Server:
    """``antpath serve`` in a subprocess on a free loopback port."""

    def __init__(self, data: Path) -> None:
        import httpx

        self.port = _free_port()
        self.base = f"http://127.0.0.1:{self.port}"
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "antpath.service.cli.main", "serve", "--port", str(self.port),
             "--data", str(data), "--workers", "1", "--log-level", "warning"],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and self.proc.poll() is None:
            try:
                if httpx.get(f"{self.base}/healthz", timeout=2).status_code == 200:
                    return
            except httpx.HTTPError:
                time.sleep(0.3)
        self.close()
        raise RuntimeError("antpath serve did not start")

    def close(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def big_stl(path: Path, triangles: int = 100_000) -> int:
    """A UV sphere of about ``triangles`` faces as binary STL; its face count."""
    import trimesh

    n = int(round((triangles / 4) ** 0.5)) + 1   # a uv sphere of count [n, n] has ~4 n^2 faces
    mesh = trimesh.creation.uv_sphere(radius=0.2, count=[n, n])
    mesh.apply_translation([0, 0, 0.25])
    mesh.export(path)
    return len(mesh.faces)


def one_run(base: str, stl: Path) -> dict[str, Any]:
    from playwright.sync_api import sync_playwright

    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as profile, sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=ARGS,
            viewport={"width": 1400, "height": 900})
        page = ctx.new_page()
        responses: list[Any] = []
        page.on("requestfinished", lambda r: responses.append(r))
        t = time.perf_counter()
        page.goto(base + "/")
        page.wait_for_selector("body[data-ready]")
        page.wait_for_function("() => Number(document.body.dataset.renders) >= 1")
        out["load_s"] = time.perf_counter() - t
        page.wait_for_load_state("networkidle")
        sent = [r for r in responses if r.url.startswith(base)]
        out["requests"] = len(sent)
        out["bytes"] = sum(r.sizes()["responseBodySize"] + r.sizes()["responseHeadersSize"]
                           for r in sent)
        out["foreign"] = [r.url for r in responses if not r.url.startswith(base)]
        out["raw_bytes"] = sum(len(r.response().body()) for r in sent if r.response())

        def drawn(triangles_at_least: int) -> float:
            page.wait_for_function(
                "n => window.antpath.view.triangles() >= n && "
                "Number(document.body.dataset.renders) > window.__r0", arg=triangles_at_least,
                timeout=120_000)
            return time.perf_counter()

        page.evaluate("() => { window.__r0 = Number(document.body.dataset.renders); }")
        t = time.perf_counter()
        page.get_by_test_id("example-select").select_option("/web/examples/workcell.json")
        page.wait_for_function("() => document.querySelectorAll('[data-testid=mesh-row]')"
                               ".length === 2", timeout=120_000)
        out["workcell_s"] = drawn(1) - t
        out["workcell_triangles"] = page.evaluate("() => window.antpath.view.triangles()")
        out["workcell_frame_ms"] = page.evaluate(FRAME_JS)

        page.reload()
        page.wait_for_selector("body[data-ready]")
        page.evaluate("() => { window.__r0 = Number(document.body.dataset.renders); }")
        t = time.perf_counter()
        page.get_by_test_id("upload-input").set_input_files(str(stl))
        page.wait_for_function("() => document.querySelectorAll('[data-testid=mesh-row]')"
                               ".length === 1", timeout=120_000)
        out["big_s"] = drawn(90_000) - t
        out["big_triangles"] = page.evaluate("() => window.antpath.view.triangles()")
        out["big_frame_ms"] = page.evaluate(FRAME_JS)
        ctx.close()
    return out


def measure(runs: int) -> list[dict[str, Any]]:
    with tempfile.TemporaryDirectory() as d:
        stl = Path(d) / "sphere100k.stl"
        big_stl(stl)
        server = Server(Path(d) / "data")
        try:
            return [one_run(server.base, stl) for _ in range(runs)]
        finally:
            server.close()


def run(*, quick: bool = False, runs: int = 5) -> Section:
    sec = Section("web", "Workbench page (headless Chromium)")
    n = 2 if quick else max(3, min(runs, 5))
    res = measure(n)
    med = {k: median([r[k] for r in res]) for k in res[0] if isinstance(res[0][k], (int, float))}
    sec.add(f"`python -m bench.bench_web --runs {n}`: a real `antpath serve` on loopback, "
            f"Debian's Chromium headless with SwiftShader (software WebGL, no GPU), a fresh "
            f"profile per run (nothing cached). Medians of {n} runs. *First render* is the "
            "wall time from the user's action (pick the example / choose the file) until the "
            "view has drawn the meshes: fetch, `POST /meshes`, parse, first frame. *Frame* is "
            "one synchronous render of the view (median of 7, read back).")
    sec.add(table(["what", "figure"], [
        ["page load to first frame (empty view)", f"{med['load_s'] * 1000:.0f} ms"],
        ["requests of the page", f"{med['requests']:.0f}"],
        ["bytes transferred (gzip, headers included)", f"{med['bytes'] / 1e3:.0f} kB"],
        ["bytes uncompressed", f"{med['raw_bytes'] / 1e3:.0f} kB"],
        [f"workcell example: first render ({med['workcell_triangles']:.0f} triangles)",
         f"{med['workcell_s'] * 1000:.0f} ms"],
        ["workcell example: frame", f"{med['workcell_frame_ms']:.1f} ms"],
        [f"100k-triangle mesh (STL upload): first render ({med['big_triangles']:.0f} triangles)",
         f"{med['big_s'] * 1000:.0f} ms"],
        ["100k-triangle mesh: frame", f"{med['big_frame_ms']:.1f} ms"],
    ]))
    sec.target("page transferred bytes <= 1 MB compressed (three.js included)",
               med["bytes"] <= GOAL_BYTES, f"{med['bytes'] / 1e3:.0f} kB")
    sec.target("no request to another origin", all(not r["foreign"] for r in res),
               f"{sum(len(r['foreign']) for r in res)} foreign requests")
    sec.target("record: first render of the workcell example", None,
               f"{med['workcell_s'] * 1000:.0f} ms")
    sec.target("record: first render of a 100k-triangle scene", None,
               f"{med['big_s'] * 1000:.0f} ms, frame {med['big_frame_ms']:.1f} ms")
    return sec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args(argv)
    for r in measure(a.runs):
        print({k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items()})
    return 0


if __name__ == "__main__":
    sys.exit(main())
