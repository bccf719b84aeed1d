"""Package data: the built-in robot models (URDF, meshes, joint limits); read by
:mod:`antpath.service.storage.robots`."""
