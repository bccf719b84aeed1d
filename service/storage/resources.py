"""Where the package's data folders are (examples, schemas, the workbench), found by import.

``importlib.resources`` resolves them from wherever ``antpath.service`` was imported (the
source tree, an editable install or a wheel), never from a path relative to another file.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

__all__ = ["data_dir"]


def data_dir(name: str) -> Path:
    """The folder ``name`` of ``antpath.service`` (``"examples"``, ``"web"``, ...)."""
    return Path(str(files("antpath.service") / name))
