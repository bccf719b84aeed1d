"""The wheel a stranger installs: one top-level package, the demo runs without the repository.

Builds the wheel and the sdist with ``python -m build``, installs the wheel into a fresh venv
with only its declared dependencies (no dev extra, so nothing the dev tools happen to bring
hides a missing dependency), and drives it from a folder outside the repository.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def dist(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    done = subprocess.run([sys.executable, "-m", "build", "--outdir", str(out), str(ROOT)],
                          check=True, capture_output=True, text=True, timeout=600)
    (out / "build.log").write_text(done.stdout + done.stderr)
    return out


def test_build_has_no_package_data_warnings(dist: Path) -> None:
    """Data folders are declared as package data of their own (issue 13: ~80 lines of
    setuptools BuildBackendWarning about antpath.service.examples on every install)."""
    log = (dist / "build.log").read_text()
    assert "BuildBackendWarning" not in log
    assert "is absent from the `packages` configuration" not in log
    (wheel,) = dist.glob("antpath-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for schema in ("SceneUpdate", "PointCloud", "Log"):  # embedded verbatim in recordings
        assert f"antpath/service/foxglove_schemas/foxglove.{schema}.json" in names
    assert "antpath/service/foxglove_schemas/LICENSE" in names
    assert not [n for n in names if "__pycache__" in n]


def test_wheel_has_one_top_level_package(dist: Path) -> None:
    (wheel,) = dist.glob("antpath-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    top = {n.split("/", 1)[0] for n in names}
    assert {t for t in top if not t.endswith(".dist-info")} == {"antpath"}
    for required in ("antpath/__init__.py", "antpath/geometry/grid.py", "antpath/aco/planner.py",
                     "antpath/service/cli/main.py", "antpath/service/examples/rs010n.json",
                     "antpath/service/examples/meshes/WD002N_F502_Cart.stl",
                     "antpath/service/examples/meshes/LICENSE",
                     "antpath/service/web/index.html", "antpath/service/web/js/main.js",
                     "antpath/service/web/vendor/three/three.module.js",
                     "antpath/service/web/vendor/three/LICENSE"):
        assert required in names, required
    (sdist,) = dist.glob("antpath-*.tar.gz")
    assert sdist.stat().st_size > 0


def test_wheel_installs_and_runs_without_the_repository(dist: Path, tmp_path: Path) -> None:
    (wheel,) = dist.glob("antpath-*.whl")
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    # without PYTHONPATH: a source tree on it (with the antpath.egg-info the build leaves
    # there) makes pip think antpath is installed already, and skip the wheel
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    subprocess.run([str(py), "-m", "pip", "install", "-q", "-c", str(ROOT / "constraints.txt"),
                    str(wheel)], check=True, capture_output=True, text=True, timeout=900,
                   env=clean)
    work = tmp_path / "elsewhere"
    work.mkdir()
    (work / "geometry").mkdir()  # a user's own folder of that name must not shadow ours
    (work / "geometry" / "__init__.py").write_text("raise ImportError('the user geometry')\n")
    (work / "broken.stl").write_bytes(os.urandom(3000))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    script = (
        "import importlib.util as u, antpath\n"
        "assert u.find_spec('aco') is None and u.find_spec('service') is None\n"
        "r = antpath.plan(antpath.example('rs010n'), [(0.425, -0.325, 0.325), "
        "(0.925, -0.325, 0.275), (0.875, 0.475, 0.375), (1.225, -0.275, 0.575)], seed=11)\n"
        "assert r.certificate.safe and r.order == (0, 1, 2, 3), r.order\n"
        "try:\n"
        "    antpath.load_scene({'workspace': {'min': [0, 0, 0], 'max': [1, 1, 1]},\n"
        "                        'cells': [4, 4, 4], 'obstacles': [{'mesh': 'broken.stl'}]})\n"
        "except antpath.AntpathError as exc:\n"
        "    print('ERROR', exc)\n"
        "print('LENGTH', r.length)\n")
    out = subprocess.run([str(py), "-c", script], cwd=work, env=env, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "LENGTH" in out.stdout
    err = next(ln for ln in out.stdout.splitlines() if ln.startswith("ERROR"))
    assert "obstacles[0].mesh" in err and "No module named" not in err, err
    demo = subprocess.run([str(env_dir / "bin" / "antpath"), "demo", "--quick", "--no-plots",
                           "--quiet", "--out", str(work / "demo")], cwd=work, env=env,
                          capture_output=True, text=True, timeout=600)
    assert demo.returncode == 0, demo.stderr[-3000:]
    assert sorted(p.name for p in (work / "demo").glob("*.mcap")), demo.stdout


def test_no_tracked_symlink_and_one_name_per_module() -> None:
    """The package maps folders (setup.py), it does not link them: a checkout without
    symlink support still imports, and no module is importable under a second name."""
    if not (ROOT / ".git").exists():
        pytest.fail("run from a git checkout")
    staged = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-s"], check=True,
                            capture_output=True, text=True).stdout.splitlines()
    assert [line for line in staged if line.startswith("120000")] == []
    bare = re.compile(r"^\s*(from|import)\s+(geometry|aco|service)\b", re.M)
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files", "*.py"], check=True,
                           capture_output=True, text=True).stdout.split()
    offenders = [f for f in files if bare.search((ROOT / f).read_text(encoding="utf-8"))]
    assert offenders == []
    code = ("import sys, antpath.service.cli.main, antpath.facade, bench.bench_aco; "
            "print([m for m in sys.modules if m.split('.')[0] in ('geometry', 'aco', 'service')])")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout.strip()
    assert out == "[]"
