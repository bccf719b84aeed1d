"""``antpath replay RUN.mcap``: summarise a recording; ``--verify`` re-runs it from the file."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from antpath.service.artifacts.text import order_text, waypoint_number
from antpath.service.cli.commands.outputs import check_folder


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath replay`` subcommand and its options to ``sub``."""
    p = sub.add_parser("replay", help="summarise (and verify) a plan recording (.mcap)")
    p.add_argument("recording", metavar="RUN", help="the recording, RUN.mcap")
    p.add_argument("--verify", action="store_true",
                   help="re-run the plan from the file alone; exit 1 unless identical")
    p.add_argument("--plot", metavar="DIR",
                   help="write the convergence pictures (Ddiag, tspDdiag) into DIR")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(run=run)


def _fmt(x: Any, spec: str = ".4g") -> str:
    return "-" if x is None else format(x, spec) if isinstance(x, (int, float)) else str(x)


def run(args: argparse.Namespace) -> int:
    """Summarise (and verify, plot) a recording; the exit code (1 when the re-run differs)."""
    from antpath.service.artifacts.replay import read_run, verify_run, write_plots

    plot_dir = check_folder(args.plot, "--plot") if args.plot else None
    summary = read_run(args.recording)
    report = verify_run(summary) if args.verify else None
    plots = [str(p) for p in write_plots(summary, plot_dir)] if plot_dir else []
    if args.json:
        doc = summary.to_doc()
        if report is not None:
            doc["verify"] = report.to_doc()
        if plots:
            doc["plots"] = plots
        json.dump(doc, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        _print_summary(summary)
        for p in plots:
            print(f"plot: {p}")
        if report is not None:
            if report.identical:
                print(f"verify: identical (wall-clock timings aside; re-run in "
                      f"{report.seconds:.2f} s, grid {report.grid_hash_replayed[:12]})")
            else:
                print("verify: DIFFERENT (wall-clock timings aside)")
                for d in report.differences:
                    print(f"  {d}")
    return 0 if report is None or report.identical else 1


def _print_summary(s: Any) -> None:
    r = s.request
    where = r.get("waypoints") if r.get("waypoints") is not None else r.get("points")
    print(f"recording: {s.source} ({s.size} bytes, antpath {s.antpath_version}, "
          f"started {s.start_time}, status {s.status})")
    print(f"request: mode {r.get('mode')}, end {r.get('end')}, closed {r.get('closed')}, "
          f"preset {r.get('preset')}, seed {r.get('seed')}, params {r.get('params') or {}}")
    print(f"  targets: {where}")
    print("  (waypoints numbered from 1 in the order given)")
    print(f"scene {s.scene_hash[:12]}, grid {s.grid_hash[:12]} "
          f"({' x '.join(map(str, s.grid_cells))}), meshes {len(s.meshes)}")
    for leg in s.legs:
        a, b = (waypoint_number(i) for i in leg["leg"])
        print(f"  leg {a}->{b}: {leg['colonies']} colonies, first "
              f"{_fmt(leg.get('first_best'))}, best {_fmt(leg.get('best_so_far'))}, "
              f"length {_fmt(leg.get('length'))}, optimum {_fmt(leg.get('optimum'))}, "
              f"gap {_fmt(leg.get('gap'))}")
    if s.tsp:
        print(f"  tsp: {s.tsp['colonies']} colonies, best {_fmt(s.tsp['best_so_far'])}, "
              f"order {order_text(s.tsp['order'] or [])}")
    res = s.result
    if res is not None:
        print(f"result: length {_fmt(res.get('length'))}, grid length "
              f"{_fmt(res.get('grid_length'))}, order "
              f"{order_text(res.get('order') or [], closed=bool(res.get('closed')))}, "
              f"{len(res.get('points') or [])} points, seconds {_fmt(res.get('seconds'), '.3f')}")
    else:
        print(f"result: none ({s.status_message})")
    for log in s.logs:
        print(f"log[{log['level']}]: {log['message']}")
