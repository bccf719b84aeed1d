"""Robot programs from a finished plan: pure text generators, one module per dialect.

``render(doc, fmt, options)`` turns the result document of a plan (``antpath plan
--json``, the API's plan, a recording's result) into the files of a program for one
controller; :mod:`.common` holds the poses, frames, units, safe blends and names the
dialects share. No I/O here: the CLI (``antpath export``) and the API route write them.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

from antpath.service.artifacts.programs import abb_rapid, fanuc_tp, kawasaki_as, kuka_krl, urscript
from antpath.service.artifacts.programs.common import Motion, ProgramFile, ProgramOptions, prepare
from antpath.service.errors import UserError

__all__ = ["DIALECTS", "FORMATS", "Motion", "ProgramFile", "ProgramOptions", "dialect",
           "render", "render_motion"]

DIALECTS: dict[str, ModuleType] = {
    "kawasaki-as": kawasaki_as,
    "kuka-krl": kuka_krl,
    "abb-rapid": abb_rapid,
    "fanuc-tp": fanuc_tp,
    "urscript": urscript,
}
FORMATS = tuple(DIALECTS)


def dialect(fmt: str) -> ModuleType:
    """The dialect module of a format name (a :class:`UserError` on ``format`` if unknown)."""
    if fmt not in DIALECTS:
        raise UserError(f"unknown format {fmt!r}; one of {', '.join(FORMATS)}", field="format")
    return DIALECTS[fmt]


def render_motion(motion: Motion, fmt: str) -> list[ProgramFile]:
    """The files of ``motion`` in the dialect ``fmt`` (the main program first)."""
    return dialect(fmt).render(motion)  # type: ignore[no-any-return]


def render(doc: Any, fmt: str, options: ProgramOptions | None = None, *,
           source: str = "plan") -> list[ProgramFile]:
    """A finished plan's result document -> the program's files in dialect ``fmt``."""
    module = dialect(fmt)
    motion = prepare(doc, options or ProgramOptions(), source=source)
    return module.render(motion)  # type: ignore[no-any-return]
