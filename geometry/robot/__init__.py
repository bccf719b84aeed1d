"""The arm: model, kinematics, link collision and motion certificates.

Modules: :mod:`.model` (the robot model), :mod:`.kinematics` (forward and inverse),
:mod:`.collision` (link screening and clearance) and :mod:`.motion` (motion certificates).

Pure: no file I/O; :mod:`antpath.service.robotlib` reads URDF text and meshes.
"""

from antpath.geometry.robot.model import LinkGeometry, RobotModel, build_model

__all__ = ["LinkGeometry", "RobotModel", "build_model"]
