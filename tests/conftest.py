import json
from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
PAPER = SHARED / "paper"
KHI = SHARED / "meshes" / "khi"


@pytest.fixture(scope="session")
def conformance() -> dict:
    return json.loads((PAPER / "conformance.json").read_text())
