"""``antpath export PLAN.json|RUN.mcap --format F``: a finished plan as a robot program.

The formats are pure text generators (:mod:`antpath.service.artifacts.programs`); this command reads
the plan (``antpath plan --json`` output, the API's plan object, or a recording), writes
the program to ``--out`` or stdout, and turns every bad input into one line on stderr and
exit code 2.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any, NoReturn

from antpath.service.artifacts.programs import FORMATS, ProgramOptions, dialect, render
from antpath.service.artifacts.programs.common import (
    APPROACHES,
    DEFAULT_BLEND,
    DEFAULT_SPEED,
    parse_numbers,
    plan_result,
)
from antpath.service.cli.commands.outputs import check_file, written
from antpath.service.errors import UserError

MCAP_MAGIC = b"\x89MCAP"
#: Values such as ``-10,0,5`` are option values, not options (argparse's own matcher only
#: knows single negative numbers).
_NEGATIVE_LIST = re.compile(r"^-\d+$|^-\d*\.\d+$|^-[\d.]+([eE][-+]?\d+)?(,[-+\d.eE\s]*)+$")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``antpath export`` subcommand and its options (one-line errors) to ``sub``."""
    p = sub.add_parser(
        "export", help="write a finished plan as a robot program (Kawasaki AS, KUKA KRL, "
                       "ABB RAPID, Fanuc TP, URScript)",
        description="Orientations are fixed-axis X-Y-Z angles in degrees in the scene frame; "
                    "the base is the robot's pose in the scene (x, y, z in scene units, "
                    "angles as the orientation). Blends are capped per corner by the "
                    "certified clearance.")
    p.add_argument("plan", metavar="PLAN", help="PLAN.json (antpath plan --json) or RUN.mcap")
    p.add_argument("--format", metavar="FORMAT", help=" | ".join(FORMATS))
    p.add_argument("--name", help="program name (sanitised for the controller; default: "
                                  "the file's stem)")
    p.add_argument("--orientation", metavar="RX,RY,RZ",
                   help="tool orientation, degrees, fixed-axis X-Y-Z in the scene frame "
                        "(default 180,0,0: straight down)")
    p.add_argument("--base", metavar="X,Y,Z,RX,RY,RZ",
                   help="the robot's base in the scene (default: the scene origin)")
    p.add_argument("--speed", metavar="MM_PER_S", help=f"default {DEFAULT_SPEED:g}")
    p.add_argument("--blend", metavar="MM", help=f"requested corner blend, capped by the "
                                                 f"clearance (default {DEFAULT_BLEND:g})")
    p.add_argument("--approach", metavar="|".join(APPROACHES),
                   help="motion type of the first move (default linear)")
    p.add_argument("--home", metavar="J1,...,J6",
                   help="joint angles (degrees) to start and end at (default: none)")
    p.add_argument("--units", metavar="m|mm",
                   help="the length unit of a plan whose scene states none (a plan with "
                        "units is converted by them; a unitless plan needs this)")
    p.add_argument("--out", metavar="FILE", help="write here (default: stdout)")
    p._negative_number_matcher = _NEGATIVE_LIST  # type: ignore[attr-defined]

    def error(message: str) -> NoReturn:
        suggest = getattr(p, "_suggestion", None)  # the CLI parser's "did you mean"
        hint = suggest(message) if suggest is not None else ""
        print(f"antpath export: error: {message}{hint}", file=sys.stderr)
        raise SystemExit(2)

    p.error = error  # type: ignore[method-assign]
    parse_known = p.parse_known_args

    def strict(args: Any = None, namespace: Any = None) -> tuple[argparse.Namespace, list[str]]:
        # unknown flags are this command's error too: one line, not the top-level usage
        ns, extras = parse_known(args, namespace)
        if extras:
            error(f"unrecognized arguments: {' '.join(extras)}")
        return ns, extras

    p.parse_known_args = strict  # type: ignore[method-assign]
    p.set_defaults(run=run)


def _number(text: str | None, default: float, name: str) -> float:
    if text is None:
        return default
    return parse_numbers(text, 1, name)[0]


def options_from_args(args: argparse.Namespace) -> ProgramOptions:
    """The program options of the command line (a UserError naming the flag)."""
    name = args.name if args.name is not None else Path(args.plan).stem
    return ProgramOptions(
        name=name,
        orientation=(parse_numbers(args.orientation, 3, "--orientation")  # type: ignore[arg-type]
                     if args.orientation is not None else ProgramOptions.orientation),
        base=parse_numbers(args.base, 6, "--base") if args.base is not None else None,  # type: ignore[arg-type]
        speed=_number(args.speed, DEFAULT_SPEED, "--speed"),
        blend=_number(args.blend, DEFAULT_BLEND, "--blend"),
        approach=args.approach or "linear",
        home=parse_numbers(args.home, 6, "--home") if args.home is not None else None,
        units=args.units,
    )


def read_plan(path: str) -> Any:
    """The plan document in a PLAN.json or a recording's result."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise UserError(f"cannot read: {exc.strerror or exc}", field=str(p)) from None
    if data.startswith(MCAP_MAGIC):
        from antpath.service.artifacts.replay import read_run

        summary = read_run(p)
        if summary.result is None:
            raise UserError(f"the recording has no result (status {summary.status}); a "
                            "program needs a finished plan", field=str(p))
        return summary.result
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise UserError(f"neither a recording nor JSON ({exc})", field=str(p)) from None


def run(args: argparse.Namespace) -> int:
    """Write the plan as a program to ``--out`` (its pages beside it) or stdout; the exit code."""
    if args.format is None:
        raise UserError(f"give --format, one of {', '.join(FORMATS)}", field="--format")
    dialect(args.format)
    try:
        options = options_from_args(args).validated()
    except UserError as exc:
        # the options' own checks name the API's fields; the CLI's are flags
        if exc.field and not exc.field.startswith("--"):
            raise UserError(exc.message, field=f"--{exc.field}") from None
        raise
    if args.out is not None:
        check_file(args.out, "--out")
    doc = read_plan(args.plan)
    if options.units is None and plan_result(doc).get("units") is None:
        raise UserError("the plan's scene states no units (unitless): say what they are "
                        "with --units m or --units mm", field="--units")
    files = render(doc, args.format, options, source=Path(args.plan).name)
    if args.out is None:
        if len(files) > 1:
            raise UserError(f"the program is {len(files)} files ({files[0].filename} pages "
                            "to the next); give --out FILE", field="--out")
        sys.stdout.write(files[0].text)
        return 0
    out = Path(args.out)
    names = []
    for k, pf in enumerate(files):
        target = out if k == 0 else out.parent / pf.filename
        with written(target, "--out", encoding="ascii", newline="\n") as f:
            f.write(pf.text)
        names.append(str(target))
    print(f"wrote {', '.join(names)}")
    return 0
