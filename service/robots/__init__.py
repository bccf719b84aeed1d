"""Package data: the built-in robot models (URDF, meshes, joint limits).

Read by :mod:`antpath.service.storage.robots`.
"""
