"""Errors of the service layer (files, requests, storage); one root."""

from __future__ import annotations


class UserError(Exception):
    """Bad input from a user of the CLI or API: the message names the field or file."""

    def __init__(self, message: str, *, field: str | None = None, status: int = 422) -> None:
        super().__init__(message)
        self.message = message
        self.field = field
        self.status = status

    def __str__(self) -> str:
        return f"{self.field}: {self.message}" if self.field else self.message


class NotFound(UserError):
    """An id in the path names nothing."""

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message, field=field, status=404)


class Conflict(UserError):
    """The request conflicts with stored state (e.g. deleting a mesh a scene uses)."""

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message, field=field, status=409)
