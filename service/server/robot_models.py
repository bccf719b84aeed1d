"""Pydantic models of the robot routes (``/robots``): the arms a scene can name.

Units: metres and radians (the URDF's), poses as row-major 4x4 matrices; a pose given by a
person is ``{position, rotation_deg}`` with fixed-axis X-Y-Z degrees (docs/robot.md).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from antpath.service.server.models import PoseIn

#: Most configurations one forward-kinematics request may ask for.
MAX_FK = 10_000

Angle = Annotated[float, Field(allow_inf_nan=False, ge=-100.0, le=100.0)]
Joints6 = Annotated[list[Angle], Field(min_length=6, max_length=6)]
Matrix4 = list[list[float]]


class JointOut(BaseModel):
    """One revolute joint and its limits."""

    name: str = Field(description="the URDF joint name")
    lower: float = Field(description="position limit, radians")
    upper: float = Field(description="position limit, radians")
    velocity: float | None = Field(description="velocity limit, rad/s (null: not given)")
    acceleration: float | None = Field(description="acceleration limit, rad/s^2 (null: not "
                                                    "given)")


class LinkOut(BaseModel):
    """One body of the arm and where its mesh is served."""

    name: str = Field(description="the URDF link name of the body (fixed links merged in)")
    body: int = Field(description="0 the base (root link), 1..6 the child of joint 1..6")
    triangles: int = Field(description="collision triangles (0: no geometry)")
    mesh: str | None = Field(description="where its mesh is served (binary STL in the "
                                         "body's frame, metres), null without geometry")


class RobotOut(BaseModel):
    """An arm a scene's ``robot`` can name.

    ``model`` names a built-in one, ``robot_id`` an uploaded one.
    """

    id: str = Field(description="the built-in model name, or the sha256 of an upload's "
                                "content")
    kind: Literal["builtin", "uploaded"]
    name: str = Field(description="display name (the URDF robot name for an upload)")
    urdf_name: str = Field(description="the URDF's robot name")
    joints: list[JointOut] = Field(description="the six revolute joints, base to flange")
    joint_names: list[str]
    links: list[LinkOut] = Field(description="the seven bodies, base to flange")
    base_link: str
    flange_link: str
    reach: float | None = Field(description="reach in metres when known (the maker's "
                                            "figure), else null")
    analytic: bool = Field(description="the closed-form inverse kinematics applies "
                                       "(spherical wrist); else the numeric fallback")
    filename: str | None = Field(None, description="uploads: the zip's file name")
    urdf: str | None = Field(None, description="uploads: the URDF's path in the zip")
    size: int | None = Field(None, description="uploads: bytes of the unpacked files")
    files: int | None = Field(None, description="uploads: number of files")
    created_at: float | None = Field(None, description="uploads: when it was stored")


class RobotList(BaseModel):
    """The robots a scene can name."""

    items: list[RobotOut] = Field(description="the built-in robots, then the uploaded ones "
                                              "(oldest first)")
    total: int


class FkIn(BaseModel):
    """Configurations whose body poses are asked for."""

    model_config = ConfigDict(extra="forbid")

    joints: list[Joints6] = Field(min_length=1, max_length=MAX_FK,
                                  description="(N, 6) joint angles, radians")
    base: PoseIn | None = Field(None, description="the base link's pose in the scene "
                                                  "(default: the identity: poses in the "
                                                  "base frame)")
    tcp: PoseIn | None = Field(None, description="the TCP in the flange frame (default the "
                                                 "flange)")


class FkOut(BaseModel):
    """Forward kinematics: where every body is for every configuration."""

    robot_id: str
    link_names: list[str] = Field(description="the seven bodies, base to flange")
    poses: list[list[Matrix4]] = Field(description="(N, 7, 4, 4): each body's pose (its "
                                                   "frame, where its mesh is given), "
                                                   "row-major, in the scene (base @ body)")
    tcp: list[Matrix4] = Field(description="(N, 4, 4): the TCP pose in the scene")
    within_limits: list[bool] = Field(description="per configuration: every joint within "
                                                  "its position limits")


class RobotPointsOut(BaseModel):
    """Which free cells of a robot scene the arm can serve (the robot's movement points)."""

    scene_id: str
    reasons: list[str] = Field(description="the statuses in order: ok, unreachable, "
                                           "joint-limit, singular, arm-collision")
    counts: dict[str, int] = Field(description="free cells per status")
    points: dict[str, list[int]] = Field(description="per reason (not ok) the 1-based point "
                                                     "numbers of the cells it blocks")


__all__ = ["MAX_FK", "FkIn", "FkOut", "JointOut", "LinkOut", "RobotList", "RobotOut",
           "RobotPointsOut"]
