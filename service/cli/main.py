"""The antpath command line: one subcommand per module in antpath.service.cli.commands.

Every user error ends as one line on stderr and exit code 2, with nothing on stdout (a file
that cannot be written included). A path that fails certification against the meshes (a bug)
ends as one line and exit code 3. Output into a closed pipe (``antpath plan ... | head -3``)
ends quietly, with the shell's convention for a broken pipe (exit code 141 = 128 + SIGPIPE).

Start-up is cheap: this module and every command's ``register`` import only the standard
library and light modules (the argument tables); a command's ``run`` imports what it needs
(trimesh, the numba kernels, FastAPI, Dask, matplotlib), so ``--help`` and argument errors
answer at once.
"""

from __future__ import annotations

import argparse
import difflib
import errno
import importlib
import os
import re
import sys
from collections.abc import Sequence
from typing import NoReturn

from antpath.geometry.errors import AntpathError

COMMANDS = ("grid", "plan", "serve", "replay", "demo", "sweep", "export", "tsp", "batch")

DESCRIPTION = """\
antpath plans collision-free paths for a robot's tool through a 3D world of CAD obstacles.

Errors (a waypoint in an obstacle, a bad scene field or option, no path for a leg) are one
line on stderr and exit code 2. A path that fails the final collision check against the
meshes is a bug: one line and exit code 3. Run "antpath COMMAND --help" for a command's
options."""

#: A value that starts with a minus and a digit is a value, never an option: so
#: ``--waypoints "-0.3,-0.3,0.1;..."`` works as well as ``--waypoints=-0.3,...``.
_NEGATIVE_VALUE = re.compile(r"^-\.?\d")


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2) and negative-number values."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self._negative_number_matcher = _NEGATIVE_VALUE

    def error(self, message: str) -> NoReturn:
        """Exit with code 2 and one line: the message, a suggestion, a pointer to --help."""
        self.exit(2, f"{self.prog}: error: {message}{self._suggestion(message)} "
                     f"(see {self.prog} --help)\n")

    def parse_known_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                         namespace: argparse.Namespace | None = None
                         ) -> tuple[argparse.Namespace, list[str]]:
        """Parse like argparse; a subcommand's unknown option is its own error."""
        # A command's unknown option is that command's error (``antpath plan: ...``, with a
        # suggestion from its own options), not the top-level parser's.
        ns, extras = super().parse_known_args(args, namespace)
        if extras and self._is_command:
            self.error(f"unrecognized arguments: {' '.join(extras)}")
        return ns, extras

    @property
    def _is_command(self) -> bool:
        return " " in self.prog

    def _suggestion(self, message: str) -> str:
        """``" (did you mean --mode?)"`` for a near miss, by difflib.

        (argparse suggests only from Python 3.14.)
        """
        unknown = re.match(r"unrecognized arguments: (.*)", message)
        if unknown:
            options = [o for o in self._option_string_actions if o.startswith("--")]
            for token in unknown.group(1).split():
                if token.startswith("--"):
                    close = difflib.get_close_matches(token.split("=", 1)[0], options, n=1)
                    if close:
                        return f" (did you mean {close[0]}?)"
            return ""
        choice = re.match(r"argument .*: invalid choice: '([^']*)' \(choose from (.*)\)$",
                          message)
        if choice:
            choices = re.findall(r"'([^']*)'", choice.group(2))
            close = difflib.get_close_matches(choice.group(1), choices, n=1)
            if close:
                return f" (did you mean {close[0]!r}?)"
        return ""


def build_parser() -> argparse.ArgumentParser:
    """The ``antpath`` parser with every subcommand that can be imported."""
    parser = Parser(prog="antpath", description=DESCRIPTION,
                    formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"antpath.service.cli.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"antpath.service.cli.commands.{name}":
                raise
            continue
        module.register(sub)
    return parser


#: Fields of the request document, as the CLI's options name them for people.
_CLI_FIELDS = ((re.compile(r"^waypoints(\[\d+\])?$"), "--waypoints"),
               (re.compile(r"^points(\[\d+\])?$"), "--points"),
               (re.compile(r"^params\.(colonies|ants)$"), r"--\1"),
               (re.compile(r"^params\.(\w+)$"), r"--param \1"))


def cli_field(field: str | None) -> str | None:
    """The option a request field comes from (``waypoints[0]`` -> ``--waypoints``)."""
    if field is None:
        return None
    for pattern, repl in _CLI_FIELDS:
        if pattern.match(field):
            return pattern.sub(repl, field)
    return field


def user_message(exc: AntpathError) -> str:
    """An error's one line for people, its field named as the CLI option."""
    field = cli_field(exc.field)
    return f"{field}: {exc.message}" if field else exc.message


def main(argv: Sequence[str] | None = None) -> int:
    """Run one ``antpath`` command line; the exit code (0 done, 2 a user error, 3 a bug)."""
    try:
        code = _main(argv)
        sys.stdout.flush()  # a closed pipe shows here, not at the interpreter's exit
        return code
    except BrokenPipeError:
        return _closed_pipe()


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0) if isinstance(exc.code, int) else 2
    if args.version:
        from antpath.service import __version__

        print(__version__)
        return 0
    if not getattr(args, "run", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        code = int(args.run(args) or 0)
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        raise
    except AntpathError as exc:
        print(f"antpath {args.command}: error: {user_message(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        if exc.errno == errno.EPIPE:
            raise BrokenPipeError(*exc.args) from None
        # a file the command could not read or write: one line naming it, not a traceback
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"antpath {args.command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"antpath {args.command}: interrupted", file=sys.stderr)
        return 130
    except RuntimeError as exc:
        planning = sys.modules.get("antpath.service.execution.planning")
        if planning is not None and isinstance(exc, planning.UnsafePathError):
            # A bug, not a user error: loud, distinct exit code, and no path was returned.
            print(f"antpath {args.command}: BUG: unsafe path refused: {exc}", file=sys.stderr)
            return 3
        raise


#: The exit code of a command whose output pipe was closed by its reader: the shell's
#: 128 + SIGPIPE, what ``yes | head -1`` leaves in ``PIPESTATUS``.
PIPE_CLOSED = 141


def _closed_pipe() -> int:
    """The reader of stdout went away (``| head``): stop quietly, as ``cat`` would."""
    try:
        # Python flushes stdout again at exit; point it at /dev/null so that flush is silent.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass
    return PIPE_CLOSED


if __name__ == "__main__":
    sys.exit(main())
