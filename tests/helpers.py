"""What the tests share (data folders, plan shorthands); conftest.py only defines fixtures."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from antpath.report import PlanDoc
from antpath.service.execution.planning import plan_report

# Data the tests read, inside the repository (copied in with their licences): the paper's
# worked examples as test vectors, and the Kawasaki CAD meshes.
DATA = Path(__file__).resolve().parent / "data"
PAPER = DATA / "paper"
KHI = DATA / "khi"
ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "service" / "examples"


def plan_doc(scene: Any, grid: Any, request: Any, **options: Any) -> PlanDoc:
    """``plan_report(...).to_doc()``: the document the CLI prints and the API returns."""
    return plan_report(scene, grid, request, **options).to_doc()
