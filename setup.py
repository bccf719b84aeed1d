"""Package layout: the top-level folders install under the one import name ``antpath``.

The user's layout keeps ``geometry/``, ``aco/`` and ``service/`` at the top level; they
install as ``antpath.geometry``, ``antpath.aco`` and ``antpath.service`` by a package-dir
mapping (no links in the tree, so a Windows checkout works). Everything else is in
pyproject.toml; this file only lists the packages, which pyproject.toml cannot compute
for a mapped layout.
"""

from pathlib import Path

from setuptools import find_namespace_packages, setup

ROOTS = {"antpath": "antpath", "antpath.geometry": "geometry", "antpath.aco": "aco",
         "antpath.service": "service"}
HERE = Path(__file__).resolve().parent


def packages() -> list[str]:
    """Every package of the three mapped folders, under their antpath names."""
    found = []
    for name, folder in ROOTS.items():
        found.append(name)
        if name == "antpath":
            continue  # its sub-packages are the mapped roots
        found += [f"{name}.{sub}" for sub in find_namespace_packages(
            where=str(HERE / folder), exclude=["*__pycache__*", "node_modules*"])]
    return found


if __name__ == "__main__":  # the build backend runs this file as __main__
    setup(package_dir=ROOTS, packages=packages())
