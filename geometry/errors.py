"""Exceptions: the one root of antpath (:class:`AntpathError`) and the geometry package's.

Every error antpath raises for bad input derives from :class:`AntpathError`, a
:class:`ValueError` that names the offending field. It lives here, in the lowest layer,
so that ``aco`` and ``service`` derive their errors from it without importing upwards.
"""

from __future__ import annotations


class AntpathError(ValueError):
    """Root of every error antpath raises for input it cannot use.

    Parameters
    ----------
    message : str
        What is wrong, in words a user understands.
    field : str, optional
        Dotted path of the offending field of the scene document, e.g.
        ``"obstacles[2].radius"``; ``None`` when no single field is at fault.
    """

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.field = field

    def __str__(self) -> str:
        return f"{self.field}: {self.message}" if self.field else self.message


class GeometryError(AntpathError):
    """Root of the errors raised by :mod:`antpath.geometry`."""


class SceneError(GeometryError):
    """The scene document is malformed or describes an impossible scene."""


class MeshError(GeometryError):
    """A mesh file cannot be read or is not a usable obstacle."""


class GridLimitError(SceneError):
    """The grid would exceed the configured cell limit."""


class RobotError(GeometryError):
    """A robot model (URDF, meshes, limits) is unusable.

    Not a serial chain of six revolute joints, a mesh it names is missing or unreadable, or a
    limit is malformed; the message is one line naming the problem.
    """
