"""``python -m bench``: run every benchmark and regenerate docs/benchmarks.md whole.

Options: ``--quick`` (a short smoke run: small grids, 1-2 runs, written to docs/ only with
``--out``), ``--only NAME`` (a section: world, aco, ompl, service, scaling or one of
:data:`EXTRA`; repeatable; the other sections of the file are kept as they are),
``--runs N`` (default 5), ``--out PATH``.
Benchmarks are not tests: nothing here fails; a missing part is reported in the file.
"""

from __future__ import annotations

import argparse
import importlib
import re
import subprocess
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench.common import Section, machine, mark, table  # noqa: E402

NAMES = ("world", "aco", "ompl", "service", "scaling")


def _embed(sec: Section, module: str, args: list[str], what: str) -> list[str]:
    """Run ``python -m module args`` and embed its output; returns its lines."""
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", module, *args], cwd=ROOT,
                         capture_output=True, text=True, check=False, timeout=900)
    lines = [ln for ln in out.stdout.splitlines() if not ln.startswith("machine:")]
    sec.add(f"`python -m {module} {' '.join(args)}` ({what}; {time.perf_counter() - t:.0f} s; "
            f"exit {out.returncode}). Its output:")
    sec.add("```\n" + "\n".join(lines or [out.stderr[-2000:]]) + "\n```")
    return lines


def service_section(quick: bool, runs: int) -> Section:
    """Latency against the in-process plan and a 16-client run (bench/bench_service.py), then
    the mixed 32-client load test of the reliability issue (bench/bench_load.py)."""
    sec = Section("service", "Service latency and throughput")
    args = ["--runs", str(max(runs, 5) if quick else 15), "--seconds", "5" if quick else "20"]
    lines = _embed(sec, "bench.bench_service", args, "latency and 16 clients")
    ratio_line = next((ln for ln in lines if ln.startswith("ratio API / in-process")), None)
    if ratio_line:
        try:
            r = float(ratio_line.split(":", 1)[1].split()[0])
            sec.target("API latency / in-process <= 1.2 (the service's own target)", r <= 1.2,
                       f"{r:.3f}")
        except (ValueError, IndexError):
            pass
    errs = next((ln for ln in lines if ln.startswith("load:")), None)
    if errs:
        sec.target("load test without errors", " 0 errors" in errs, errs.split(":", 1)[1])
    load_args = ["--clients", "8" if quick else "32", "--seconds", "10" if quick else "60",
                 "--workers", "2"]
    sec.add("Mixed load (uploads, scene builds, plans, reads, provoked 4xx) against a real "
            "`antpath serve`; server RSS (API and pool) sampled:")
    lines = _embed(sec, "bench.bench_load", load_args, "the reliability load test")
    sec.target("mixed load: zero errors other than provoked 4xx, bounded memory",
               bool(lines) and lines[-1].strip() == "OK",
               f"{load_args[1]} clients x {load_args[3]} s: {lines[-1] if lines else 'no output'}")
    return sec


def scaling_section(world_results: list[dict[str, Any]] | None,
                    aco_extra: dict[str, Any] | None) -> Section:
    from bench.bench_aco import waypoint_rows
    from bench.bench_world import scaling_rows

    sec = Section("scaling", "Scaling")
    if world_results:
        rows, k = scaling_rows(world_results)
        sec.add("### Grid size (workcell, pre-processing)\n\nSame scene, finer grids. Exponent: "
                "least-squares slope of log(value) on log(points).\n\n" +
                table(["grid", "points", "runs", "occ+edges+safety", "total (with World)",
                       "peak MiB above baseline", "trimesh voxelize+fill",
                       "ours / trimesh"], rows) +
                f"\n\nFitted growth exponent vs points: time **{k['time']:.2f}**, memory "
                f"**{k['memory']:.2f}** (1.0 = linear).")
    else:
        sec.add("Grid scaling: the `world` part did not run.")
    if aco_extra and aco_extra.get("waypoints"):
        rows, k = waypoint_rows(aco_extra["waypoints"])
        sec.add("### Waypoints (workcell 50^3, default preset, auto mode)\n\nMedian plan time "
                "over the seeds; anchor the exact preset; peak = tracemalloc peak of one plan "
                "(Python/numpy allocations).\n\n" +
                table(["waypoints", "default preset", "exact preset", "ratio",
                       "peak MiB (tracemalloc)"], rows) +
                f"\n\nFitted growth exponent vs waypoints: default **{k['time']:.2f}**, exact "
                f"**{k['exact']:.2f}**, memory **{k['memory']:.2f}**.")
    return sec


def _lazy(module: str, **kw: Any) -> Callable[[bool, int], Section]:
    """A section made by ``bench.<module>.run(quick=, runs=, **kw)``, imported when it runs."""
    def run(quick: bool, runs: int) -> Section:
        mod = importlib.import_module(f"bench.{module}")
        return mod.run(quick=quick, runs=runs, **kw)
    return run


# Sections beyond the core five: name -> a function (quick, runs) -> Section. Each issue's
# benchmark adds one line here; `python -m bench --only NAME` regenerates that section alone.
EXTRA: dict[str, Callable[[bool, int], Section]] = {
    "web": _lazy("bench_web"),
    "tours": _lazy("bench_tours"),
    "large_mesh": _lazy("bench_large_mesh"),
    "fine": _lazy("bench_fine"),
    "scale": _lazy("bench_scale"),
    "startup": _lazy("bench_startup"),
    "robot": _lazy("bench_robot"),
    "moves": _lazy("bench_moves"),
    "cycle": _lazy("bench_cycle"),
    "robot_plan": _lazy("bench_robot", part="plan"),
    "search": _lazy("bench_search"),
}


def main(argv: list[str] | None = None) -> int:
    names = (*NAMES, *EXTRA)
    ap = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short smoke run")
    ap.add_argument("--only", action="append", choices=names,
                    help="run only this part (the other sections of the file are kept)")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", type=Path, default=None,
                    help="markdown file (default docs/benchmarks.md; --quick: "
                    "/tmp/antpath-benchmarks-quick.md)")
    a = ap.parse_args(argv)
    only = set(a.only or names)
    runs = min(a.runs, 2) if a.quick else max(a.runs, 5)
    docs = ROOT / "docs"
    out = a.out or (Path("/tmp/antpath-benchmarks-quick.md") if a.quick
                    else docs / "benchmarks.md")
    ompl_dir = out.parent if a.quick else docs
    t0 = time.perf_counter()
    sections: list[tuple[Section, float]] = []
    world_results: list[dict[str, Any]] | None = None
    aco_extra: dict[str, Any] | None = None

    def attempt(name: str, fn: Any) -> Any:
        print(f"[bench] {name} ...", flush=True)
        t = time.perf_counter()
        try:
            value = fn()
        except Exception:  # noqa: BLE001 - a benchmark that breaks is reported, never fatal
            sec = Section(name, f"{name} (failed)")
            sec.add("```\n" + traceback.format_exc()[-3000:] + "\n```")
            sec.target(f"{name} benchmark ran", False, "exception, see above")
            sections.append((sec, time.perf_counter() - t))
            value = None
        print(f"[bench] {name} done in {time.perf_counter() - t:.0f} s", flush=True)
        return value

    def keep(sec: Section | None, started: float) -> None:
        if sec is not None:
            sections.append((sec, time.perf_counter() - started))

    if "world" in only or "scaling" in only:
        from bench import bench_world

        t = time.perf_counter()
        v = attempt("world", lambda: bench_world.run(quick=a.quick, runs=runs))
        if v:
            if "world" in only:
                keep(v[0], t)
            world_results = v[1]
    if "aco" in only or "scaling" in only:
        from bench import bench_aco

        t = time.perf_counter()
        v = attempt("aco", lambda: bench_aco.run(quick=a.quick, runs=runs))
        if v:
            if "aco" in only:
                keep(v[0], t)
            aco_extra = v[1]
    if "ompl" in only:
        from bench import bench_ompl

        t = time.perf_counter()
        keep(attempt("ompl", lambda: bench_ompl.run(quick=a.quick, runs=runs, docs=ompl_dir)), t)
    if "service" in only:
        t = time.perf_counter()
        keep(attempt("service", lambda: service_section(a.quick, runs)), t)
    if "scaling" in only:
        t = time.perf_counter()
        keep(attempt("scaling", lambda: scaling_section(world_results, aco_extra)), t)
    for name, fn in EXTRA.items():
        if name in only:
            t = time.perf_counter()
            keep(attempt(name, lambda fn=fn: fn(a.quick, runs)), t)
    total = time.perf_counter() - t0
    out.parent.mkdir(parents=True, exist_ok=True)
    blocks = read_blocks(out) if a.only and out.is_file() else {}
    for sec, seconds in sections:
        blocks[sec.name] = render_block(sec, seconds, a, runs)
    out.write_text(render(blocks, names))
    print(f"[bench] wrote {out} in {total:.0f} s", flush=True)
    return 0


_BEGIN, _END = "<!-- bench:{} -->", "<!-- /bench:{} -->"
_BLOCK = re.compile(r"<!-- bench:([\w-]+) -->\n(.*?)<!-- /bench:\1 -->", re.S)


def read_blocks(path: Path) -> dict[str, str]:
    """The sections of an existing docs/benchmarks.md, by name (kept by ``--only``)."""
    return {m.group(1): m.group(2) for m in _BLOCK.finditer(path.read_text())}


def render_block(sec: Section, seconds: float, a: argparse.Namespace, runs: int) -> str:
    """One section with its own run line and targets table (rows marked for the summary)."""
    cmd = "python -m bench" + (" --quick" if a.quick else "") + f" --only {sec.name}"
    lines = [sec.markdown().rstrip("\n"), "",
             f"*Section run: {time.strftime('%Y-%m-%d %H:%M:%S %Z')}, {seconds / 60:.1f} min, "
             f"`{cmd}` regenerates it alone; medians of {runs} runs unless a table says "
             f"otherwise; machine: {machine()}.*", ""]
    if sec.targets:
        lines += ["| target | status | measured |", "|---|---|---|"]
        for what, met, fig in sec.targets:
            status = mark(met) if "record" not in what else "reported"
            lines.append(f"| {what} | {status} | {fig} | <!-- target -->")
        lines.append("")
    return "\n".join(lines) + "\n"


def render(blocks: dict[str, str], names: tuple[str, ...]) -> str:
    order = [n for n in names if n in blocks] + sorted(set(blocks) - set(names))
    head = [
        "# Benchmarks",
        "",
        "Generated by `python -m bench` (`make bench`), section by section: `python -m bench "
        "--only NAME` regenerates one section and keeps the others; do not edit by hand. Each "
        "section says when it ran and on what machine; its figures are medians, each beside "
        "its anchor measured in the same run, with the ratio. The machine is shared (other "
        "test suites may run at the same time): single timings are noisy, the medians less "
        "so. Benchmarks are not tests: nothing here fails CI.",
        "",
        "## Targets (collected from the sections below)",
        "",
        "| target | status | measured |",
        "|---|---|---|",
    ]
    for n in order:
        head += [ln.replace(" <!-- target -->", "") for ln in blocks[n].splitlines()
                 if ln.endswith("<!-- target -->")]
    body = [_BEGIN.format(n) + "\n" + blocks[n] + _END.format(n) for n in order]
    tail = ["## Files", "",
            "* `docs/ompl-benchmark.log` (workcell query) and "
            "`docs/ompl-benchmark-paper-like.log`: the OMPL-comparable runs in OMPL's benchmark "
            "log format; `ompl_benchmark_statistics.py docs/ompl-benchmark.log -d b.db` makes a "
            "database Planner Arena (plannerarena.org) loads, antpath appearing as the planner "
            "`antpath_default` next to OMPL's.",
            "* Scenes: `bench/scenes.py` (deterministic). Parts: `bench/bench_*.py`; each also "
            "runs alone (`python -m bench.bench_world` etc.).", ""]
    return "\n".join(head + [""] + body + [""] + tail)


if __name__ == "__main__":
    sys.exit(main())
