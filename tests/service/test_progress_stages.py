"""Stage progress of an auto plan: one CLI bar per stage, and the API's progress document."""

from __future__ import annotations

import io

import pytest

from antpath.aco.result import StageEvent, TspEvent
from antpath.service.execution import progress
from antpath.service.execution.worker import ProgressObserver


def test_cli_shows_one_bar_per_stage(monkeypatch: pytest.MonkeyPatch) -> None:
    err = io.StringIO()
    monkeypatch.setattr(progress.sys, "stderr", err)
    bar = progress.ProgressBar(enabled=True)
    bar(StageEvent("matrix", 10, 40, 0.1))
    bar(StageEvent("matrix", 40, 40, 0.2))
    assert bar._bar.n == 40 and bar._bar.total == 40 and bar._key == ("stage", "matrix")
    bar(TspEvent(0, 5000, (0, 1, 2), 3.0, 3.0))  # the order stage has its own bar
    bar(StageEvent("order", 1, 5000, 0.3))
    assert bar._key == ("stage", "order") and bar._bar.n == 1
    bar(StageEvent("legs", 3, 39, 0.4))
    assert bar._key == ("stage", "legs") and bar._bar.n == 3
    bar.close()
    text = err.getvalue()
    assert "leg matrix" in text and "order" in text and "legs" in text


class _Link:  # the worker's link to the API: progress out, cancel back
    def __init__(self) -> None:
        self.docs: list[dict] = []

    def progress(self, doc: dict) -> bool:
        self.docs.append(doc)
        return False


def test_api_progress_has_the_stages_and_a_fraction() -> None:
    obs = ProgressObserver(_Link(), None)
    obs(StageEvent("matrix", 50, 100, 0.1))
    doc = obs.doc()
    assert doc["stages"] == [{"stage": "matrix", "done": 50, "total": 100}]
    assert doc["fraction"] == pytest.approx(50 / 100 / 3)
    obs(StageEvent("matrix", 100, 100, 0.2))
    obs(StageEvent("order", 10, 5000, 0.3))
    obs(StageEvent("legs", 99, 99, 0.4))
    doc = obs.doc()
    assert [s["stage"] for s in doc["stages"]] == ["matrix", "order", "legs"]
    assert doc["fraction"] == pytest.approx(1.0)  # the order stage ended before its limit
    assert obs.doc(final=True)["fraction"] == 1.0
