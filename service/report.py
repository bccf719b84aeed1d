"""The typed result of one plan: :class:`PlanReport`.

The CLI prints ``report.to_doc()``, the API stores and returns it as a plan's ``result``, and
the recorder writes it; the field names and numbering of that document are a contract
(docs/api.md): waypoint indices are 0-based, movement point numbers 1-based (the paper's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from antpath.aco.result import PlanResult
from antpath.geometry.world import Certificate
from antpath.service.request import PlanRequest

__all__ = ["PlanReport"]


def _finite(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class PlanReport:
    """One certified plan.

    Attributes
    ----------
    result : aco.PlanResult
        The solver's answer (path, legs, order, histories).
    certificate : geometry Certificate
        python-fcl's check of ``result.waypoints`` against the original shapes with the tool.
    request : PlanRequest
        What was asked, with its seed.
    seed : int
        The seed the plan ran with (``request.seed``).
    scene_hash : str
        The scene's content hash (meshes' sha256 and placement).
    seconds : float
        Wall time of plan, smoothing and certification.
    """

    result: PlanResult
    certificate: Certificate
    request: PlanRequest
    seed: int
    scene_hash: str
    seconds: float

    @property
    def waypoints(self) -> NDArray[np.float64]:
        """(P, 3) float64: the vertices of the returned path."""
        return self.result.waypoints

    @property
    def length(self) -> float:
        """Length of the returned path."""
        return float(self.result.length)

    @property
    def order(self) -> tuple[int, ...]:
        """0-based input waypoints in visiting order."""
        return tuple(int(i) for i in self.result.order)

    @property
    def min_clearance(self) -> float:
        """Smallest distance between the swept tool and any obstacle (certified)."""
        return float(self.certificate.min_clearance)

    def __repr__(self) -> str:
        """One line for people: order, length, gap to the grid optimum, clearance, seconds."""
        from antpath.service.formats import clearance, length, order_text

        result = self.result
        optimum = sum(float(leg.optimum) for leg in result.legs)
        gap = float(result.grid_length) / optimum - 1.0 if optimum > 0 else 0.0
        return (f"PlanReport(order {order_text(self.order, closed=bool(result.closed))}, "
                f"length {length(self.length)}, gap {100 * gap:.2f}%, min clearance "
                f"{clearance(self.min_clearance)}, {len(self.waypoints)} vertices, seed "
                f"{self.seed}, seconds {self.seconds:.2f})")

    def to_doc(self) -> dict[str, Any]:
        """The JSON-ready document (``antpath plan --json``, the API's ``result``)."""
        result = self.result
        legs = [{
            "from": int(leg.from_index), "to": int(leg.to_index),
            "length": float(leg.length), "grid_length": float(leg.grid_length),
            "optimum": float(leg.optimum), "gap": float(leg.gap),
            "taut_gain": float(leg.taut_gain),
            "points": [int(p) + 1 for p in leg.points],
            "history": [_finite(h) for h in leg.history],
        } for leg in result.legs]
        doc: dict[str, Any] = {
            "waypoints": np.asarray(result.waypoints, np.float64).tolist(),
            "points": [int(p) + 1 for p in result.points],
            "order": [int(i) for i in result.order],
            "length": float(result.length),
            "grid_length": float(result.grid_length),
            "legs": legs,
            "mode": result.mode, "end": result.end, "closed": bool(result.closed),
            "preset": result.preset, "smooth": bool(result.smoothed),
            "smoothing": result.smoothing,
            "seed": int(self.seed),
            "params": self.request.to_doc()["params"],
            "seconds": float(result.seconds),
        }
        if result.tsp_history is not None:
            doc["tsp_history"] = [_finite(h) for h in result.tsp_history]
        if result.optimal_order_length is not None:
            doc["optimal_order_length"] = float(result.optimal_order_length)
            doc["optimal_order_exact"] = bool(result.optimal_order_exact)
        if result.notes:
            doc["notes"] = list(result.notes)
        if result.stage_seconds:
            doc["stage_seconds"] = {k: float(v) for k, v in result.stage_seconds.items()}
        doc["min_clearance"] = _finite(self.certificate.min_clearance)
        doc["safety_margin"] = float(self.certificate.safety_margin)
        doc["waypoint_clearance"] = [_finite(c) for c in self.certificate.waypoint_clearance]
        doc["scene_hash"] = self.scene_hash
        doc["seconds"] = float(self.seconds)
        return doc
