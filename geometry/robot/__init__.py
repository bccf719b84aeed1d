"""The arm: model, kinematics, link collision and motion certificates.

Modules: :mod:`.model` (the robot model: :class:`RobotModel`, :func:`build_model`),
:mod:`.kinematics` (:class:`~.kinematics.Kinematics`: forward and inverse),
:mod:`.collision` (:class:`~.collision.ArmCollider`: link screening and clearance) and
:mod:`.motion` (:class:`~.motion.MotionBound` and the motion certificates). Importing this
package loads only the model (the others pull in numba kernels and python-fcl). Pure: no
file I/O; :mod:`antpath.service.storage.robots` reads URDF text and meshes. Reference:
docs/robot.md.
"""

from antpath.geometry.robot.model import LinkGeometry, RobotModel, build_model

__all__ = ["LinkGeometry", "RobotModel", "build_model"]
