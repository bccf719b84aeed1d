"""Errors of the service layer (files, requests, storage), under antpath's one root.

The HTTP status of each lives in :mod:`antpath.service.server.problems`, nowhere else.
"""

from __future__ import annotations

from antpath.geometry.errors import AntpathError


class UserError(AntpathError):
    """Bad input from a user of the CLI or API: the message names the field or file."""


class NotFound(UserError):
    """An id in the path names nothing."""


class Conflict(UserError):
    """The request conflicts with stored state (e.g. deleting a mesh a scene uses)."""


class DataLost(UserError):
    """A file the store's index names is missing from the data directory."""


class Unavailable(UserError):
    """A worker died or the executor is gone: nothing was stored, the client may retry."""
