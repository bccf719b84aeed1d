"""Meshes and primitives to the paper's movement-point grid (pure: no I/O)."""
