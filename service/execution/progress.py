"""Progress bars for long work: shown on a terminal, quiet otherwise or with ``--quiet``."""

from __future__ import annotations

import sys
from typing import Any

from tqdm import tqdm

from antpath.aco.result import ColonyEvent, Observer, StageEvent, TspEvent


def want_progress(quiet: bool) -> bool:
    """True when progress bars are to be drawn: not ``quiet`` and stderr is a terminal."""
    return not quiet and sys.stderr.isatty()


class ProgressBar(Observer):
    """An aco observer that draws progress bars on stderr.

    One bar per leg (and one for the TSP colonies), or one
    per stage of an auto plan (leg matrix, order, legs).
    """

    def __init__(self, *, enabled: bool) -> None:
        self.enabled = enabled
        self._bar: Any = None
        self._key: Any = None
        self._stage = False

    def _switch(self, key: Any, total: int, desc: str, unit: str = "colony") -> None:
        if key != self._key:
            self.close()
            self._key = key
            self._bar = tqdm(total=total, desc=desc, unit=unit, leave=False,
                             file=sys.stderr, dynamic_ncols=True)

    def on_stage(self, event: StageEvent) -> None:
        """Advance the bar of an auto plan's stage."""
        if not self.enabled:
            return
        self._stage = True
        names = {"matrix": ("leg matrix", "row"), "order": ("order", "colony"),
                 "legs": ("legs", "leg")}
        desc, unit = names.get(event.stage, (event.stage, "step"))
        self._switch(("stage", event.stage), event.total, desc, unit)
        self._bar.update(max(0, event.done - self._bar.n))

    def on_order(self, event: TspEvent) -> None:
        """Advance the order (TSP) bar by one colony (not in auto plans)."""
        if not self.enabled or self._stage:
            return  # an auto plan's order stage has its own bar
        self._switch("tsp", event.colonies, "order")
        self._bar.update(1)

    def on_colony(self, event: ColonyEvent) -> None:
        """Advance the bar of the event's leg by one colony."""
        if not self.enabled:
            return
        a, b = event.leg
        self._switch(("leg", a, b), event.colonies, f"leg {a + 1}->{b + 1}")
        self._bar.update(1)

    def close(self) -> None:
        """Close the current bar, if any."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
            self._key = None
