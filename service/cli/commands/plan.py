"""``antpath plan SCENE``: plan a collision-free path through waypoints."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from antpath.aco.errors import ParameterError
from antpath.aco.params import PARAMETER_BY_NAME, PARAMETERS, ParamSpec
from antpath.geometry.errors import AntpathError
from antpath.request import PlanRequest, request_fields
from antpath.service.artifacts.text import clearance as fmt_clearance
from antpath.service.artifacts.text import length as fmt_length
from antpath.service.artifacts.text import order_text, waypoint_lines, waypoint_number
from antpath.service.cli.commands.outputs import check_folder, written
from antpath.service.errors import UserError

if TYPE_CHECKING:
    from antpath.report import PlanDoc
    from antpath.service.execution.progress import ProgressBar



def whole_number(lo: int, hi: int) -> Callable[[str], int]:
    """An argparse ``type``: a whole number in ``lo..hi`` (a one-line error otherwise)."""

    def parse(text: str) -> int:
        try:
            value = int(text.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if not lo <= value <= hi:
            top = f"{hi:,}" if hi >= 10**6 else str(hi)
            raise argparse.ArgumentTypeError(f"{value} is not in {lo}..{top}")
        return value

    parse.__name__ = "whole number"
    return parse


def positive_number(text: str) -> float:
    """An argparse ``type``: a finite number ``> 0`` (a one-line error otherwise)."""
    try:
        value = float(text.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{value:g} is not a finite number > 0")
    return value


positive_number.__name__ = "positive number"


def add_scheduler_argument(p: argparse.ArgumentParser, *, what: str = "run") -> None:
    """``--scheduler``: the Dask cluster a command runs on (sweep, batch, serve)."""
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT|local:N",
                   help=f"{what} on a Dask cluster: a running scheduler, or local:N for N "
                        "local worker processes (see docs/scale.md); the same results as "
                        "without")


def memory_size(text: str) -> int:
    """An argparse ``type``: a size in bytes such as ``8G`` or ``512M`` (binary units)."""
    from antpath.geometry.budget import parse_bytes

    try:
        return parse_bytes(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).split(": ", 1)[-1]) from None


memory_size.__name__ = "size"


def parse_waypoints(text: str) -> tuple[tuple[float, float, float], ...]:
    """The coordinates of ``--waypoints x,y,z;x,y,z;...`` (each finite, three of them)."""
    out = []
    for i, part in enumerate(p for p in text.split(";") if p.strip()):
        try:
            xyz = tuple(float(v) for v in part.split(","))
        except ValueError:
            raise UserError(f"waypoint {i + 1} ({part.strip()!r}) is not x,y,z numbers",
                            field="--waypoints") from None
        if len(xyz) != 3:
            raise UserError(f"waypoint {i + 1} ({part.strip()!r}) needs 3 coordinates",
                            field="--waypoints")
        if not all(math.isfinite(v) for v in xyz):
            raise UserError(f"waypoint {i + 1} ({part.strip()!r}) is not finite",
                            field="--waypoints")
        out.append(xyz)
    return tuple(out)  # type: ignore[return-value]


def parse_points(text: str) -> tuple[int, ...]:
    """The point numbers of ``--points 1,50,...`` (ranges are checked later)."""
    try:
        return tuple(int(v) for v in text.replace(";", ",").split(",") if v.strip())
    except ValueError:
        raise UserError(f"{text!r} is not a list of point numbers", field="--points") from None


def _cli_value(spec: ParamSpec, text: str) -> object:
    """A parameter's value from its command-line text (checked against its range later)."""
    if spec.kind == "choice":
        return text
    if spec.kind == "bool":
        low = text.strip().lower()
        if low in ("true", "1", "yes", "on"):
            return True
        if low in ("false", "0", "no", "off"):
            return False
        raise UserError(f"{text!r} is not true or false", field=spec.flag)
    try:
        value = float(text)
    except ValueError:
        raise UserError(f"{text!r} is not a number", field=spec.flag) from None
    if not math.isfinite(value):
        raise UserError(f"{text!r} is not a finite number", field=spec.flag)
    return int(value) if spec.kind == "int" and value.is_integer() else value


def parse_params(pairs: list[str], args: argparse.Namespace) -> dict[str, object]:
    """The overrides of ``--param NAME=VALUE`` and of the per-parameter flags (validated)."""
    params: dict[str, object] = {}
    for pair in pairs:
        key, _, value = pair.partition("=")
        spec = PARAMETER_BY_NAME.get(key)
        if spec is None:
            raise UserError(f"unknown parameter {key!r}; one of {', '.join(PARAMETER_BY_NAME)}",
                            field="--param")
        params[key] = _cli_value(spec, value)
    for spec in PARAMETERS:
        flag_value = getattr(args, f"param_{spec.name}", None)
        if flag_value is not None:
            params[spec.name] = _cli_value(spec, flag_value)
    for name, given in params.items():
        try:
            PARAMETER_BY_NAME[name].check(given)
        except ParameterError as exc:
            raise UserError(exc.message, field=PARAMETER_BY_NAME[name].flag) from None
    return params


def add_param_flags(p: argparse.ArgumentParser) -> None:
    """One flag per solver parameter, generated from aco.params.PARAMETERS."""
    g = p.add_argument_group("solver parameters (override the preset's; docs/algorithm.md)")
    for spec in PARAMETERS:
        g.add_argument(spec.flag, dest=f"param_{spec.name}", metavar=spec.kind.upper()
                       if spec.kind != "choice" else "|".join(spec.choices),
                       help=f"{spec.doc} ({spec.range_text()})")


#: How the CLI spells the values of some request fields (the rest: the field's help).
_CLI_HELP = {
    "waypoints": ', separated by \';\'; a leading minus works: --waypoints '
                 '"-0.3,-0.3,0.1;0.5,0.2,0.3"',
    "points": ", e.g. 1,50,5,25",
    "end": "; manual mode always ends at the last waypoint, so --end fixed there is refused",
}
_METAVAR = {"waypoints": '"X,Y,Z;X,Y,Z;..."', "points": "N,N,..."}


def add_request_arguments(p: argparse.ArgumentParser) -> None:
    """The plan request's arguments, generated from :func:`antpath.request.request_fields`."""
    for f in request_fields():
        if f.cli is None:
            continue
        text = f.help + _CLI_HELP.get(f.name, "")
        if f.kind == "choice":
            p.add_argument(f.cli, choices=f.choices, default=f.default,
                           help=f"{text} (default {f.default})")
        elif f.kind == "bool":
            p.add_argument(f.cli, action="store_true", help=text)
        elif f.kind == "optional-bool":
            p.add_argument(f.cli, action=argparse.BooleanOptionalAction, default=None,
                           help=text)
        elif f.kind == "float":
            p.add_argument(f.cli, type=positive_number, default=None, metavar="X",
                           help=text)
        elif f.kind == "int":
            assert f.low is not None and f.high is not None
            top = f"{f.high:,}" if f.high < 10**6 else "..."
            p.add_argument(f.cli, type=whole_number(f.low, f.high), default=None, metavar="N",
                           help=f"{text}; {f.low}..{top}")
        else:  # waypoints, points: parsed by parse_waypoints / parse_points
            p.add_argument(f.cli, metavar=_METAVAR[f.name], help=text)
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="override one solver parameter, repeatable "
                        f"({', '.join(PARAMETER_BY_NAME)}; see docs/algorithm.md)")
    add_param_flags(p)


def check_targets(targets: tuple, flag: str, *, mode: str) -> None:
    """The CLI's checks of the targets before a scene is read (one line naming ``flag``).

    At least two; no leg from a target to itself: in manual mode no target twice in a
    row, in auto mode (which may visit them in any order) no target twice.
    """
    if len(targets) < 2:
        raise UserError(f"at least two waypoints are needed, got {len(targets)}", field=flag)
    seen: dict[object, int] = {}
    for i, t in enumerate(targets):
        if mode == "manual":
            j = i - 1 if i and targets[i - 1] == t else None
        else:
            j = seen.get(t)
        if j is not None:
            what = f"point {t}" if flag == "--points" else "the same coordinates"
            raise UserError(f"waypoints {j + 1} and {i + 1} are both {what}: a leg from a "
                            "point to itself", field=flag)
        seen.setdefault(t, i)


def targets_from_args(args: argparse.Namespace
                      ) -> tuple[tuple[tuple[float, float, float], ...] | None,
                                 tuple[int, ...] | None]:
    """``(waypoints, points)`` of ``--waypoints`` / ``--points``, one of them ``None``.

    Checked with the mode and end (one line naming the option at fault).
    """
    if (args.waypoints is None) == (args.points is None):
        raise UserError("give exactly one of --waypoints or --points", field="--waypoints")
    if args.mode == "manual" and args.end == "fixed":
        raise UserError("only --mode auto reorders the waypoints; manual mode always ends at "
                        "the last waypoint given: add --mode auto, or drop --end",
                        field="--end")
    waypoints = parse_waypoints(args.waypoints) if args.waypoints is not None else None
    points = parse_points(args.points) if args.points is not None else None
    if points is not None:
        check_targets(points, "--points", mode=args.mode)
    else:
        check_targets(waypoints or (), "--waypoints", mode=args.mode)
    return waypoints, points


@contextlib.contextmanager
def blame_points(request: PlanRequest) -> Iterator[None]:
    """A waypoint error of a request given by ``--points`` names ``--points``."""
    try:
        yield
    except AntpathError as exc:
        if request.points is not None and (exc.field or "").startswith("waypoints"):
            raise UserError(exc.message, field="--points") from None
        raise


def request_from_args(args: argparse.Namespace) -> PlanRequest:
    """The seeded request of the parsed arguments (every request field by its name)."""
    waypoints, points = targets_from_args(args)
    values = {f.name: getattr(args, f.name) for f in request_fields()
              if f.cli is not None and f.kind not in ("waypoints", "points")}
    return PlanRequest(waypoints=waypoints, points=points,
                       params=parse_params(args.param, args), **values).with_seed()


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath plan`` subcommand and its options to ``sub``."""
    p = sub.add_parser(
        "plan", help="plan the shortest collision-free path through waypoints",
        description="Plan, smooth and certify a collision-free path through the waypoints. "
                    "Nothing is written to disk unless asked: --out DIR writes "
                    "waypoints.txt and the run's recording (.mcap) into DIR, --record DIR "
                    "only the recording. A plan that fails after it started (no path for a "
                    "leg, a bug) leaves its recording as *.failed.mcap there; a refused "
                    "input (a bad option, a waypoint in an obstacle) writes nothing.")
    p.add_argument("scene", help="scene file (JSON or YAML, see docs/scene-format.md)")
    add_request_arguments(p)
    p.add_argument("--json", action="store_true",
                   help="print the result as one JSON object (full precision) instead of "
                        "the table")
    p.add_argument("--out", metavar="DIR",
                   help="write waypoints.txt (fixed 9 decimals) and the run's recording "
                        "run-<time>-<scene>-<seed>.mcap into DIR (<scene>: the first 8 hex "
                        "digits of the scene's content hash)")
    p.add_argument("--record", metavar="DIR",
                   help="write only the run's recording (.mcap) into DIR (default: no "
                        "recording, unless --out)")
    p.add_argument("--plot", metavar="DIR",
                   help="write the pictures (3D view with top and side views, Ddiag, "
                        "tspDdiag) into DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    p.add_argument("--max-memory", type=memory_size, default="8G", metavar="SIZE",
                   help="memory budget of the grid: a scene whose grid would need more to "
                        "build or to plan on is refused (e.g. 8G, 512M; default 8G)")
    p.set_defaults(run=run)


def write_waypoints_txt(path: Path, waypoints: list[list[float]], *,
                        flag: str = "--out") -> None:
    """Write ``x y z`` per line, every coordinate with fixed precision (docs/scene-format.md).

    Written whole (a ``.part`` file renamed into place) or not at all.
    """
    with written(path, flag, encoding="ascii") as f:
        f.write(waypoint_lines(waypoints))


def run_name(doc_hash: str, seed: int) -> str:
    """The recording's file name: ``run-<UTC time>-<scene hash prefix>-<seed>.mcap``."""
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    return f"run-{stamp}-{doc_hash[:8]}-{seed}.mcap"


def run(args: argparse.Namespace) -> int:
    """Plan, print the table or JSON, and write what was asked; the exit code (0)."""
    from antpath.geometry.collision import World
    from antpath.geometry.grid import build_grid
    from antpath.service.execution.planning import plan_report, validate_request
    from antpath.service.execution.progress import ProgressBar, want_progress
    from antpath.service.storage.scenefile import load_scene_file

    request = request_from_args(args)
    # every target is checked before the scene is read: a refused input writes nothing
    out = check_folder(args.out, "--out") if args.out else None
    record_dir = check_folder(args.record, "--record") if args.record else out
    plot_dir = check_folder(args.plot, "--plot") if args.plot else None
    scene = load_scene_file(args.scene,
                            max_memory=args.max_memory)
    world = World(scene)  # one collision world for the grid, the smoothing and the check
    grid = build_grid(scene, world=world)
    with blame_points(request):
        checked = validate_request(grid, request)
    bar = ProgressBar(enabled=want_progress(args.quiet))
    assert request.seed is not None
    if record_dir is None:
        try:
            result = plan_report(scene, grid, request, observer=bar, world=world,
                                 checked=checked).to_doc()
        finally:
            bar.close()
    else:
        result = _recorded_plan(scene, grid, request, checked, world, bar, record_dir,
                                "--record" if args.record else "--out")
    if out is not None:
        write_waypoints_txt(out / "waypoints.txt", result["waypoints"])
    if plot_dir is not None:
        from antpath.service.artifacts import plots

        try:
            plots.plot_result(scene, grid, result, plot_dir, world=world)
        except OSError as exc:
            raise UserError(f"cannot write the pictures into {plot_dir}: "
                            f"{exc.strerror or exc}", field="--plot") from None
    if args.json:
        json.dump(result, sys.stdout, allow_nan=False)
        sys.stdout.write("\n")
    else:
        print_summary(result)
    return 0


def _recorded_plan(scene: Any, grid: Any, request: PlanRequest, checked: Any, world: Any,
                   bar: ProgressBar, record_dir: Path, flag: str) -> PlanDoc:
    """Plan with a recording in ``record_dir``.

    The recording is ``run-*.mcap`` when complete, ``*.failed.mcap`` when the plan failed
    after it started.
    """
    from antpath.service.execution.planning import plan_report

    assert request.seed is not None
    try:
        record_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot create the folder {record_dir}: {exc.strerror or exc}",
                        field=flag) from None
    mcap_path = record_dir / run_name(scene.content_hash, request.seed)
    tmp = mcap_path.with_suffix(".mcap.part")
    try:
        try:
            f = open(tmp, "wb")
        except OSError as exc:
            raise UserError(f"cannot write {tmp}: {exc.strerror or exc}", field=flag) from None
        with f:
            result = plan_report(scene, grid, request, record=f, observer=bar, world=world,
                                 checked=checked).to_doc()
        tmp.replace(mcap_path)
    except BaseException:
        bar.close()
        if tmp.exists():
            tmp.replace(mcap_path.with_suffix(".failed.mcap"))
        raise
    bar.close()
    result["recording"] = str(mcap_path)
    return result


def print_summary(result: Mapping[str, Any]) -> None:
    """The table for people: waypoints numbered from 1, points (#) as in the paper.

    Lengths, clearances and coordinates are in the scene's ``units`` (said in the header and
    after every total; a unitless scene says nothing).
    """
    units = str(result.get("units") or "")
    unit = f" {units}" if units else ""
    head = f"length {units}" if units else "length"
    clear = result.get("min_clearance")
    print(f"{'leg':>8} {head:>10} {'grid':>10} {'optimum':>10} {'gap':>8}")
    for leg in result["legs"]:
        a, b = waypoint_number(leg["from"]), waypoint_number(leg["to"])
        print(f"{a:>3}->{b:<4} {leg['length']:>10.4f} "
              f"{leg['grid_length']:>10.4f} {leg['optimum']:>10.4f} {leg['gap'] * 100:>7.2f}%")
    print(f"order {order_text(result['order'], closed=bool(result.get('closed')))}  "
          f"length {fmt_length(result['length'])}{unit}  (grid "
          f"{fmt_length(result['grid_length'])}{unit})  seed {result['seed']}  min clearance "
          f"{fmt_clearance(clear)}{unit if clear is not None else ''}"
          + (f" (margin {result['safety_margin']:g}{unit})" if result.get("safety_margin") else ""))
    print("(waypoints numbered from 1 in the order given; #N = movement point N)")
    if result.get("recording"):
        print(f"recording: {result['recording']}")
    joints = result.get("joints")
    if joints is not None:
        import math

        motions = list(result.get("motions", []))
        checks = result.get("robot_checks", {})
        print(f"arm {result['robot']['model']}: {motions.count('linear')} linear and "
              f"{motions.count('joint')} joint motions, min link clearance "
              f"{fmt_clearance(result.get('min_link_clearance'))}, {checks.get('samples', 0)} "
              f"samples in {checks.get('seconds', 0.0):.2f} s"
              + (f", legs planned again: {checks['replanned_legs']}"
                 if checks.get("replanned_legs") else ""))
        print(f"path ({units}; joints in degrees, spin in degrees):" if units else
              "path (joints in degrees, spin in degrees):")
        for (x, y, z), n, q, c, sp in zip(result["waypoints"], result["points"], joints,
                                          result["configuration"], result["spin_deg"],
                                          strict=True):
            flags = "".join(k[0].upper() if c[k] else k[0] for k in ("shoulder", "elbow",
                                                                    "wrist"))
            print(f"  #{n:<7} {x:.4f} {y:.4f} {z:.4f}  "
                  + " ".join(f"{math.degrees(v):8.2f}" for v in q) + f"  {flags}  {sp:g}")
        return
    print(f"path ({units}):" if units else "path:")
    for (x, y, z), n in zip(result["waypoints"], result["points"], strict=True):
        print(f"  #{n:<7} {x:.4f} {y:.4f} {z:.4f}")
