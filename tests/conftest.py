import json
from pathlib import Path

import pytest

from tests.helpers import PAPER

#: The marks of whole files: `make check` (-m "not slow and not browser and not cluster and
#: not packaging") runs everything else in a few minutes; `make test` runs everything.
MARKS = {
    "test_web.py": "browser",
    "test_web_robot.py": "browser",
    "test_scale.py": "cluster",
    "test_packaging.py": "packaging",
    "test_path_safety.py": "slow",
    "test_fuzz.py": "slow",
    "test_api_openapi.py": "slow",
    "test_faults.py": "slow",
    "test_demo.py": "slow",
    "test_mcap_js.py": "slow",
    "test_api_many_targets.py": "slow",
}


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        mark = MARKS.get(Path(str(item.fspath)).name)
        if mark is not None:
            item.add_marker(getattr(pytest.mark, mark))


@pytest.fixture(scope="session")
def conformance() -> dict:
    return json.loads((PAPER / "conformance.json").read_text())
