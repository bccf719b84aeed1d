"""Where the commands write: checked before any work, written whole or not at all.

Every command that writes (``plan --out/--record/--plot``, ``grid --out/--txt``, ``sweep``,
``batch``, ``demo``, ``export --out``) checks its targets before it reads a scene or builds a
grid, so that a folder that cannot be created (``--out /proc/nope``) or a file where a folder
is meant is one line and exit code 2, with nothing written. Files are written to a hidden
``.NAME.part`` beside the target and renamed into place when complete, so a failure leaves no
half-written file under the target's name.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from antpath.service.errors import UserError


def _missing_parents(path: Path) -> list[Path]:
    """``path`` and those of its ancestors that do not exist, outermost first."""
    missing = []
    p = path
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    return missing[::-1]


def check_folder(path: str | Path, flag: str) -> Path:
    """Check that ``path`` is (or can become) a folder this process can write files into.

    Creates nothing that lasts: missing folders are created for the test and removed again.

    Parameters
    ----------
    path : str or Path
        The folder a command will write into.
    flag : str
        The option that named it (``"--out"``), for the error message.

    Returns
    -------
    Path

    Raises
    ------
    UserError
        ``path`` is a file, or no folder can be created or written there.
    """
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UserError(f"{p} exists and is not a folder", field=flag)
    missing = _missing_parents(p)
    created: list[Path] = []
    try:
        for m in missing:
            if m.exists() and not m.is_dir():
                raise UserError(f"cannot create the folder {p}: {m} is a file", field=flag)
            m.mkdir()
            created.append(m)
        with tempfile.TemporaryFile(dir=p):
            pass
    except OSError as exc:
        raise UserError(f"cannot write into the folder {p}: {exc.strerror or exc}",
                        field=flag) from None
    finally:
        for m in reversed(created):
            with contextlib.suppress(OSError):
                m.rmdir()
    return p


def check_file(path: str | Path, flag: str) -> Path:
    """Check that a file can be written at ``path`` (an existing file is replaced).

    Raises
    ------
    UserError
        ``path`` is a folder, or its folder cannot be created or written.
    """
    p = Path(path)
    if p.is_dir():
        raise UserError(f"{p} is a folder; give a file name", field=flag)
    check_folder(p.parent if str(p.parent) else Path("."), flag)
    return p


@contextlib.contextmanager
def written(path: str | Path, flag: str, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open ``path`` for writing as a whole: a ``.part`` file renamed into place on success.

    Parents are created; on any error the partial file is removed and an ``OSError``
    becomes a :class:`UserError` naming ``flag``.
    """
    p = Path(path)
    tmp = p.with_name(f".{p.name}.part")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        with open(tmp, mode, **kwargs) as f:
            yield f
        os.replace(tmp, p)
    except OSError as exc:
        raise UserError(f"cannot write {p}: {exc.strerror or exc}", field=flag) from None
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()
