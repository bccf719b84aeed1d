"""The first run: progress for the warm-up, package data without build warnings, the
README's honest timing, and the Makefile's test target running the TypeScript check."""

from __future__ import annotations

import fnmatch
import io
import os
import re
import runpy
import subprocess
import tomllib
from pathlib import Path

from antpath.service.execution import warmup

ROOT = Path(__file__).resolve().parents[1]


def test_warmup_prints_one_line_per_step() -> None:
    out = io.StringIO()
    assert warmup.main(out) == 0
    lines = out.getvalue().splitlines()
    assert [line.split(":")[1].strip() for line in lines[:4]] == [
        f"step {i}/5" for i in range(1, 5)]
    assert lines[4].split(":")[1].strip() == "step 5/5" and "the arm" in lines[4], lines
    for line in lines[:4]:  # every stage is named as it starts
        assert "grid, paper/manual, paper/auto, default/manual, default/auto" in line, line
    assert all(re.search(r"\.\.\. \d+\.\d s$", line) for line in lines[:5]), lines
    assert lines[-1].startswith("antpath: numba kernels compiled and cached in")


def test_every_data_file_is_declared_package_data() -> None:
    """Data folders are namespace packages with their own package-data (no setuptools
    BuildBackendWarning 'Package ... is absent from the packages configuration')."""
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    packages = set(runpy.run_path(str(ROOT / "setup.py"))["packages"]())
    data = conf["package-data"]
    service = ROOT / "service"
    for folder in ("examples", "foxglove_schemas"):
        for f in (service / folder).rglob("*"):
            if f.is_dir() or "__pycache__" in f.parts:
                continue
            package = ".".join(("antpath", "service", *f.parent.relative_to(service).parts))
            assert package in data and package in packages, f
            assert any(fnmatch.fnmatch(f.name, pat) for pat in data[package]), f


def test_readme_says_what_the_first_run_costs() -> None:
    readme = (ROOT / "README.md").read_text()
    quick = readme[readme.index("## Quickstart"):readme.index("## Scene format")]
    assert "about three minutes" in quick and "numba" in quick and "pip" in quick
    assert "(~10 s)" not in quick


def test_make_test_runs_the_typescript_check() -> None:
    make = (ROOT / "Makefile").read_text()
    target = next(line for line in make.splitlines() if line.startswith("test:"))
    assert "$(JS_STAMP)" in target
    assert "npm ci" in make
    assert (ROOT / "bench" / "js" / "package-lock.json").is_file()
    lock = (ROOT / "bench" / "js" / "package-lock.json").read_text()
    assert '"node_modules/@foxglove/schemas"' in lock and '"version": "2.1.0"' in lock
    ci = (ROOT / ".ci" / "run").read_text()
    assert "make test" in ci and "apt-get" not in ci  # a thin call: make test sets up


def test_make_test_installs_what_the_tests_need() -> None:
    """``make test`` itself brings Chromium and Node.js (issue 23: a fresh machine without
    them ended with 5 errors); `.ci/run` only calls it."""
    make = (ROOT / "Makefile").read_text()
    target = next(line for line in make.splitlines() if line.startswith("test:"))
    assert "system-deps" in target.split(":", 1)[1].split()[0]  # first, before the venv
    recipe = make[make.index("system-deps:"):make.index("\ntest:")]
    assert "apt-get install" in recipe and "chromium" in make and "nodejs npm" in make


def test_without_root_make_says_what_to_install(tmp_path: Path) -> None:
    """Where apt-get may not run, one line names the packages and nothing starts."""
    shims = tmp_path / "bin"
    shims.mkdir()
    for name, body in (("id", "echo 1000"), ("sudo", "exit 1")):
        (shims / name).write_text(f"#!/bin/sh\n{body}\n")
        (shims / name).chmod(0o755)
    env = {**os.environ, "PATH": f"{shims}:{os.environ['PATH']}"}
    done = subprocess.run(["make", "-s", "-C", str(ROOT), "system-deps",
                           "SYSTEM_PKGS=chromium nodejs npm"], env=env, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode != 0
    assert done.stderr.strip().splitlines()[0] == (
        "antpath: make test needs Debian packages: sudo apt-get install chromium nodejs npm")
