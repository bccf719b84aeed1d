"""The arm: robot model (:mod:`.model`), kinematics (:mod:`.kinematics`), link collision
screening and clearance (:mod:`.collision`) and motion certificates (:mod:`.motion`).

Pure: no file I/O; :mod:`antpath.service.robotlib` reads URDF text and meshes.
"""

from antpath.geometry.robot.model import LinkGeometry, RobotModel, build_model

__all__ = ["LinkGeometry", "RobotModel", "build_model"]
