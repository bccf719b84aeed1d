"""Shared set-up of the robot tests: the built-in models' files and modified URDFs."""

from __future__ import annotations

from importlib import resources

from antpath.geometry.robot.model import RobotModel, build_model

ROBOTS = resources.files("antpath.service.robots")
FOLDERS = {"khi-rs013n": ("khi-rs013n", "rs013n.urdf"), "khi-rs007n": ("khi-rs007n", "rs007n.urdf")}


def urdf_text(name: str) -> str:
    folder, urdf = FOLDERS[name]
    return ROBOTS.joinpath(folder).joinpath(urdf).read_text(encoding="utf-8")


def files(name: str):
    folder, _ = FOLDERS[name]

    def read(fname: str) -> bytes:
        node = ROBOTS.joinpath(folder)
        for part in fname.split("/"):
            node = node.joinpath(part)
        if not node.is_file():
            raise FileNotFoundError(fname)
        return node.read_bytes()

    return read


def model_from_text(text: str, name: str = "khi-rs007n") -> RobotModel:
    return build_model(text, files(name))
