"""Pydantic models of the REST API (kept apart from the core's dataclasses).

Request models forbid unknown fields and reject non-finite or absurd numbers, so a bad
request is a 422 before anything runs; the core (``geometry.scene.parse_scene``,
``service.planning.validate_request``) then checks what only it can know.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    StrictBool,
    Tag,
    TypeAdapter,
    create_model,
    model_validator,
)

from antpath.aco.params import PARAMETERS, ParamSpec
from antpath.report import LegDoc, PlanDoc
from antpath.request import PlanRequest, RequestField, request_fields

#: The largest magnitude accepted for a coordinate, size or parameter (an "absurd" bound).
MAX_ABS = 1e9
MAX_WAYPOINTS = 1000
MAX_OBSTACLES = 1000

Finite = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_ABS, le=MAX_ABS)]
NonNeg = Annotated[float, Field(allow_inf_nan=False, ge=0, le=MAX_ABS)]
Positive = Annotated[float, Field(allow_inf_nan=False, gt=0, le=MAX_ABS)]
Vec3 = tuple[Finite, Finite, Finite]
NonNegVec3 = tuple[NonNeg, NonNeg, NonNeg]
PositiveVec3 = tuple[Positive, Positive, Positive]
Id = Annotated[str, Field(min_length=1, max_length=128)]


class _In(BaseModel):
    model_config = ConfigDict(extra="forbid")


# ---------------------------------------------------------------------------- problems


class FieldError(BaseModel):
    """One invalid field of a request and what is wrong with it."""

    field: str = Field(description="dotted path of the offending field, e.g. waypoints[1]")
    message: str


class Problem(BaseModel):
    """RFC 9457 problem details (``application/problem+json``)."""

    model_config = ConfigDict(extra="allow")

    type: str = Field(description="URI reference naming the kind of problem")
    title: str
    status: int = Field(ge=100, le=599)
    detail: str
    field: str | None = Field(None, description="the offending field, when one is at fault")
    errors: list[FieldError] | None = None


# ---------------------------------------------------------------------------- meshes


class MeshOut(BaseModel):
    """A stored mesh: its file, size, triangle count, bounds and loading repairs."""

    id: str = Field(description="the sha256 of the file (same bytes, same id)")
    sha256: str
    filename: str
    format: Literal["stl", "obj", "ply"]
    size: int = Field(description="file size in bytes")
    triangles: int
    bounds: list[list[float]] = Field(description="[[xmin, ymin, zmin], [xmax, ymax, zmax]]")
    watertight: bool
    dropped_degenerate: int = Field(0, description="zero-area triangles dropped at loading")
    dropped_duplicate: int = Field(0, description="repeated triangles dropped at loading")
    created_at: float = Field(description="Unix time of the first upload")


class MeshList(BaseModel):
    """A page of meshes and the total count."""

    items: list[MeshOut]
    total: int


# ---------------------------------------------------------------------------- scenes


class WorkspaceIn(_In):
    """The box the tool's centre may occupy: its min and max corners."""

    min: Vec3
    max: Vec3


class ToolIn(_In):
    """The tool swept along the path: a sphere or a box (default: a box of half a cell)."""

    sphere: NonNeg | None = Field(None, description="radius of a sphere tool")
    box: NonNegVec3 | None = Field(None, description="half-extents of a box tool")


class MeshObstacleIn(_In):
    """An uploaded mesh placed in the scene: scale, then rotation, then position."""

    mesh_id: Id = Field(description="id of an uploaded mesh (POST /meshes)")
    scale: Positive | PositiveVec3 = 1.0
    position: Vec3 = (0.0, 0.0, 0.0)
    rotation_deg: Vec3 = (0.0, 0.0, 0.0)


class BoxBody(_In):
    """An axis-aligned box by its min and max corners."""

    min: Vec3
    max: Vec3


class BoxObstacleIn(_In):
    """A solid box obstacle."""

    box: BoxBody


class SphereBody(_In):
    """A sphere by its center and radius."""

    center: Vec3
    radius: NonNeg


class SphereObstacleIn(_In):
    """A solid sphere obstacle."""

    sphere: SphereBody


class CylinderBody(_In):
    """A cylinder centred on ``center``, of full length ``height`` along ``axis``."""

    center: Vec3
    radius: NonNeg
    height: NonNeg
    axis: Literal["x", "y", "z"] = "z"


class CylinderObstacleIn(_In):
    """A solid cylinder obstacle."""

    cylinder: CylinderBody


PointNumber = Annotated[int, Field(ge=1, le=2**53)]


class PointRange(_In):
    """The 1-based movement points ``from`` to ``to``, inclusive."""

    from_: PointNumber = Field(alias="from")
    to: PointNumber

    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class PointsObstacleIn(_In):
    """The paper's point obstacles: blocked 1-based movement points."""

    points: Annotated[list[PointNumber], Field(min_length=1, max_length=100_000)] | PointRange


_OBSTACLE_KINDS = ("mesh_id", "box", "sphere", "cylinder", "points")


def _obstacle_kind(v: Any) -> str | None:
    if isinstance(v, dict):
        keys = [k for k in _OBSTACLE_KINDS if k in v]
        return keys[0] if len(keys) == 1 else None
    if isinstance(v, BaseModel):
        for k, cls in zip(_OBSTACLE_KINDS, (MeshObstacleIn, BoxObstacleIn, SphereObstacleIn,
                                            CylinderObstacleIn, PointsObstacleIn), strict=True):
            if isinstance(v, cls):
                return k
    return None


ObstacleIn = Annotated[
    Annotated[MeshObstacleIn, Tag("mesh_id")] | Annotated[BoxObstacleIn, Tag("box")]
    | Annotated[SphereObstacleIn, Tag("sphere")] | Annotated[CylinderObstacleIn, Tag("cylinder")]
    | Annotated[PointsObstacleIn, Tag("points")],
    Discriminator(_obstacle_kind, custom_error_type="obstacle_kind",
                  custom_error_message="an obstacle needs exactly one of mesh_id, box, sphere, "
                                       "cylinder, points"),
]
#: loc entries pydantic adds for the union's tags (dropped from field paths)
UNION_TAGS = frozenset(_OBSTACLE_KINDS)


class PoseIn(_In):
    """A pose: a position and fixed-axis X-Y-Z rotations in degrees (``R = Rz Ry Rx``)."""

    position: Vec3 = (0.0, 0.0, 0.0)
    rotation_deg: Vec3 = (0.0, 0.0, 0.0)


class OrientationIn(_In):
    """The tool frame in the scene for the whole path (fixed-axis X-Y-Z degrees)."""

    rotation_deg: Vec3 = Field(default=(180.0, 0.0, 0.0),
                               description="the tool frame in the scene (default: z down)")
    spin: Literal["fixed", "free"] = Field(
        default="fixed", description="free: the planner may turn the tool about its z axis")
    tilt_deg: Annotated[float, Field(allow_inf_nan=False, ge=0, lt=90)] = 0.0


class RobotEntryIn(_In):
    """The arm that carries the tool (docs/robot.md).

    A built-in ``model`` or an uploaded robot by ``robot_id`` (``POST /robots``); a URDF path
    is a CLI-only spelling.
    """

    model: Annotated[str, Field(min_length=1, max_length=128)] | None = Field(
        None, description="a built-in robot (GET /robots): khi-rs013n, khi-rs007n")
    robot_id: Id | None = Field(None, description="an uploaded robot (POST /robots)")
    base: PoseIn = Field(default_factory=PoseIn, description="the base link in the scene "
                                                             "(metres, degrees)")
    tcp: PoseIn = Field(default_factory=PoseIn, description="the TCP in the flange frame")
    orientation: OrientationIn = Field(default_factory=OrientationIn)
    tool_mesh: MeshObstacleIn | None = Field(None, description="the tool's body, placed in "
                                                               "the flange frame")
    tcp_speed: Positive | None = Field(None, description="TCP speed cap, m/s")

    @model_validator(mode="after")
    def _one_source(self) -> RobotEntryIn:
        if (self.model is None) == (self.robot_id is None):
            raise ValueError("model: give exactly one of model (a built-in robot) or robot_id "
                             "(an uploaded one)")
        return self


class SceneIn(_In):
    """A scene document whose meshes are named by id (never by a server path)."""

    workspace: WorkspaceIn
    cells: tuple[Annotated[int, Field(ge=1, le=100_000)], Annotated[int, Field(ge=1, le=100_000)],
                 Annotated[int, Field(ge=1, le=100_000)]] | None = None
    pitch: Positive | None = None
    tool: ToolIn | None = None
    connectivity: Literal["26", "18", "6", "paper"] = "26"
    safety_margin: NonNeg | None = Field(
        None, description="clearance kept beyond the tool (default 0, or 10 mm with units; "
                          "see scene-format.md)")
    units: Literal["m", "mm"] | None = Field(
        None, description="the scene's length unit (absent: unitless, as the paper)")
    obstacles: Annotated[list[ObstacleIn], Field(max_length=MAX_OBSTACLES)] = []
    robot: RobotEntryIn | None = Field(None, description="the arm carrying the tool "
                                                         "(docs/robot.md); absent: the tool "
                                                         "alone")

    @model_validator(mode="before")
    @classmethod
    def _no_server_paths(cls, data: Any) -> Any:
        robot = data.get("robot") if isinstance(data, dict) else None
        if isinstance(robot, dict) and "urdf" in robot:
            raise ValueError("robot.urdf: server paths are not accepted; upload the URDF and "
                             "its meshes as a zip with POST /robots and name it by robot_id")
        if isinstance(robot, dict) and isinstance(robot.get("tool_mesh"), dict) and \
                "mesh" in robot["tool_mesh"]:
            raise ValueError("robot.tool_mesh.mesh: server paths are not accepted; upload the "
                             "mesh with POST /meshes and name it by mesh_id")
        if isinstance(data, dict) and isinstance(data.get("obstacles"), list):
            for i, ob in enumerate(data["obstacles"]):
                if isinstance(ob, dict) and "mesh" in ob:
                    raise ValueError(
                        f"obstacles[{i}].mesh: server paths are not accepted; upload the "
                        "mesh with POST /meshes and name it by mesh_id")
        return data

    def to_doc(self) -> dict[str, Any]:
        """The scene document as JSON, by public field names, without unset fields."""
        return self.model_dump(mode="json", by_alias=True, exclude_none=True)


class GridCounts(BaseModel):
    """The grid's cell, free, blocked and edge counts."""

    cells: int
    free: int
    blocked: int
    edges: int


class SceneOut(BaseModel):
    """A stored scene: its grid's size, pitch and counts, its meshes and document."""

    id: str
    content_hash: str = Field(description="Scene.content_hash: the grid's cache key")
    cells_xyz: list[int] = Field(description="[nx, ny, nz]")
    connectivity: str
    pitch: list[float]
    workspace: dict[str, list[float]]
    grid: GridCounts
    mesh_ids: list[str]
    robot_points: dict[str, int] | None = Field(
        None, description="robot scenes: free cells per movement point status for the arm "
                          "(ok, unreachable, joint-limit, singular, arm-collision) once "
                          "GET /scenes/{id}/robot-points has computed them; null before and "
                          "without a robot")
    document: dict[str, Any] = Field(description="the scene document as submitted")
    created_at: float


class SceneList(BaseModel):
    """A page of scenes and the total count."""

    items: list[SceneOut]
    total: int


# ---------------------------------------------------------------------------- plans


def _param_field(spec: ParamSpec) -> tuple[Any, Any]:
    """The pydantic type and field of one solver parameter, from aco.params.PARAMETERS."""
    kind: Any
    if spec.kind == "bool":
        kind = StrictBool
    elif spec.kind == "choice":
        kind = Literal[spec.choices]  # type: ignore[valid-type]
    else:
        bounds: dict[str, float] = {}
        if spec.low is not None:
            bounds["gt" if spec.open_low else "ge"] = spec.low
        if spec.high is not None:
            bounds["lt" if spec.open_high else "le"] = spec.high
        base: Any = int if spec.kind == "int" else float
        kind = Annotated[base, Field(allow_inf_nan=False, **bounds)]  # type: ignore[call-overload]
    alias = "lambda" if spec.name == "lambda" else None
    return (kind | None, Field(None, alias=alias, description=f"{spec.doc} ({spec.range_text()})"))


#: Overrides of the preset's solver parameters (the paper's names): one field per row of
#: aco.params.PARAMETERS, so the API, the CLI and the solver validate the same ranges.
ParamsIn: type[BaseModel] = create_model(  # type: ignore[call-overload]
    "ParamsIn", __config__=ConfigDict(extra="forbid", populate_by_name=True),
    **{("lambda_" if s.name == "lambda" else s.name): _param_field(s) for s in PARAMETERS})


def params_dict(params: BaseModel) -> dict[str, Any]:
    """The overrides a client gave, by public name (``lambda``, not ``lambda_``)."""
    return params.model_dump(by_alias=True, exclude_none=True)


def _request_field(f: RequestField) -> tuple[Any, Any]:
    """The pydantic type and field of one plan request field (antpath.request)."""
    kind: Any
    if f.kind == "waypoints":
        kind = Annotated[list[Vec3], Field(min_length=2, max_length=MAX_WAYPOINTS)] | None
    elif f.kind == "points":
        kind = Annotated[list[PointNumber], Field(min_length=2, max_length=MAX_WAYPOINTS)] | None
    elif f.kind == "params":
        return (ParamsIn, Field(default_factory=lambda: ParamsIn.model_validate({}),
                                description=f.help))
    elif f.kind == "choice":
        kind = Literal[f.choices]  # type: ignore[valid-type]
    elif f.kind == "bool":
        kind = StrictBool
    elif f.kind == "optional-bool":
        kind = StrictBool | None
    elif f.kind == "float":  # optional, > 0
        kind = Annotated[float, Field(gt=0, allow_inf_nan=False)] | None
    else:  # int, optional
        kind = Annotated[int, Field(ge=f.low, le=f.high)] | None
    return (kind, Field(f.default, description=f.help))


def _one_target_kind(self: Any) -> Any:
    if (self.waypoints is None) == (self.points is None):
        raise ValueError("give exactly one of waypoints or points")
    return self


#: A plan request: the scene and one field per field of antpath.request.PlanRequest
#: (generated, so the API, the CLI and the facade take the same fields).
PlanIn: type[BaseModel] = create_model(  # type: ignore[call-overload]
    "PlanIn", __base__=_In,
    __validators__={"one_target_kind": model_validator(mode="after")(_one_target_kind)},
    scene_id=(Id, ...), **{f.name: _request_field(f) for f in request_fields()})


def plan_request(body: BaseModel) -> PlanRequest:
    """The :class:`PlanRequest` of a validated ``PlanIn``, seeded."""
    values = {f.name: getattr(body, f.name) for f in request_fields()}
    values["params"] = params_dict(values["params"])
    return PlanRequest.from_options(values.pop("waypoints"), **values).with_seed()


PlanStatus = Literal["queued", "running", "done", "failed", "cancelled"]


class LegProgress(BaseModel):
    """A leg's progress: colonies done of the leg's colonies."""

    leg_index: int
    leg: list[int] = Field(description="[from, to], 0-based input indices")
    done: int = Field(description="colonies done")
    total: int = Field(description="colonies of the leg")


class StageProgress(BaseModel):
    """An auto-mode stage's progress: items done of its total."""

    stage: Literal["matrix", "order", "legs"] = Field(
        description="auto mode: the leg matrix (rows), the order (colonies; total is the "
                    "limit, the stall stop usually ends it earlier), the legs of the tour")
    done: int
    total: int


class Progress(BaseModel):
    """A plan's progress: colonies done over all legs, per leg and per stage."""

    done: int = Field(description="colonies done over all legs")
    total: int | None = Field(description="colonies in all (null while unknown)")
    fraction: float | None
    legs: list[LegProgress]
    tsp: LegProgress | None = None
    stages: list[StageProgress] = Field(
        default_factory=list, description="auto mode: progress of each stage started so far")


# The result's schema is generated from the typed document the core writes
# (antpath.report.PlanDoc, LegDoc): no field can be sent without being declared.
LegDoc.__pydantic_config__ = ConfigDict(  # type: ignore[attr-defined]
    title="LegOut", extra="forbid")
PlanDoc.__pydantic_config__ = ConfigDict(  # type: ignore[attr-defined]
    title="PlanResultOut", extra="forbid", use_attribute_docstrings=True)
PlanResultOut = TypeAdapter(PlanDoc)


class PlanOut(BaseModel):
    """A plan: its status, progress, request, and its result once done."""

    id: str
    scene_id: str
    status: PlanStatus
    progress: Progress
    error: Problem | None = Field(None, description="set when failed")
    result: PlanDoc | None = Field(
        None, description="set when done: the object `antpath plan --json` prints")
    request: dict[str, Any] = Field(description="the request, with its seed")
    created_at: float
    started_at: float | None
    finished_at: float | None


class PlanList(BaseModel):
    """A page of plans and the total count."""

    items: list[PlanOut]
    total: int


# ---------------------------------------------------------------------------- runs


class RunItem(BaseModel):
    """A plan's recording: the request in brief, the file size and its URL."""

    id: str
    status: str
    scene_id: str
    mode: str | None = None
    preset: str | None = None
    seed: int | None = None
    waypoints: int
    size: int
    created: float
    recording: str


class RunList(BaseModel):
    """A page of recordings and the total count."""

    items: list[RunItem]
    total: int


class ReplayOut(BaseModel):
    """A recording's summary and, when verified, the re-run's report."""

    summary: dict[str, Any]
    verify: dict[str, Any] | None = None


# ---------------------------------------------------------------------------- misc


class Health(BaseModel):
    """The service is up, with the size of its worker pool."""

    status: Literal["ok"]
    workers: int


class Version(BaseModel):
    """The package version and the API version."""

    version: str
    api: str
