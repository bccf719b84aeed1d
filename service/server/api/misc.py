"""The service itself: health and version."""

from __future__ import annotations

from fastapi import APIRouter

from antpath.service import __version__
from antpath.service.server.api.deps import JobsDep
from antpath.service.server.models import Health, Version
from antpath.service.server.problems import openapi_responses

API_VERSION = "1"

misc = APIRouter(tags=["service"])


@misc.get("/healthz", operation_id="healthz", response_model=Health,
          responses=openapi_responses())
async def healthz(jobs: JobsDep) -> Health:
    """Liveness: the service answers, with the size of its worker pool."""
    return Health(status="ok", workers=jobs.workers)


@misc.get("/version", operation_id="version", response_model=Version,
          responses=openapi_responses())
async def version() -> Version:
    """The service's package version and the API version."""
    return Version(version=__version__, api=API_VERSION)
