"""The committed spec equals the app's, and schemathesis finds no server error in it."""

from __future__ import annotations

import atexit
import json
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.checks import positive_data_acceptance

from antpath.service.server.app import create_app
from antpath.service.server.openapi_dump import dumps

SPEC = Path(__file__).resolve().parents[2] / "openapi" / "openapi.json"

_DATA = Path(tempfile.mkdtemp(prefix="antpath-schemathesis-"))
atexit.register(shutil.rmtree, _DATA, ignore_errors=True)
APP = create_app(_DATA, workers=1, max_cells=2000, max_upload=1024 * 1024)
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)


@pytest.fixture(scope="module", autouse=True)
def _shutdown_pool() -> Iterator[None]:
    yield
    APP.state.jobs.shutdown()


def test_committed_spec_is_current() -> None:
    assert SPEC.exists(), "run `make openapi`"
    committed = json.loads(SPEC.read_text())
    assert committed == json.loads(dumps(APP.openapi())), (
        "openapi/openapi.json is stale: run `make openapi`")


def test_operation_ids_are_stable() -> None:
    ids = {op["operationId"] for ops in APP.openapi()["paths"].values() for op in ops.values()}
    assert ids == {"upload_mesh", "list_meshes", "get_mesh", "get_mesh_file", "delete_mesh",
                   "create_scene", "list_scenes", "get_scene", "get_scene_grid",
                   "get_scene_pre_txt", "create_plan", "list_plans", "get_plan",
                   "cancel_plan", "get_plan_waypoints_txt", "get_plan_waypoints_csv",
                   "get_plan_program",
                   "get_run_recording", "list_runs", "replay_run", "healthz", "version",
                   "list_robots", "upload_robot", "get_robot", "get_robot_link",
                   "robot_forward_kinematics", "get_scene_robot_points"}


@schema.parametrize()
@settings(max_examples=25, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
def test_schemathesis(case: schemathesis.Case) -> None:
    # Every check but positive_data_acceptance: the schema cannot express that a workspace's
    # max lies above its min or that a mesh file decodes, so a schema-valid request may still
    # be a (correct) 422.
    case.call_and_validate(excluded_checks=[positive_data_acceptance])
