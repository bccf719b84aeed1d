"""The move-reduction stage (aco.moves): fewest segments, all proven, length bounded."""

from __future__ import annotations

import numpy as np

from antpath.aco.moves import fewest_moves
from antpath.aco.taut import polyline_length

CENTRE = np.array([0.0, 0.0, 0.0])
R = 1.0


def sphere_free(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Segments that keep more than R from the centre (the exact segment distance)."""
    d = b - a
    t = np.clip(np.einsum("ij,ij->i", CENTRE - a, d) / np.maximum(np.einsum("ij,ij->i", d, d),
                                                                   1e-300), 0.0, 1.0)
    closest = a + t[:, None] * d
    return np.linalg.norm(closest - CENTRE, axis=1) > R


def wrap(n: int) -> np.ndarray:
    """A taut-like string round the sphere: tangent legs and a polygon just outside it."""
    ang = np.linspace(np.pi * 0.75, np.pi * 0.25, n)
    r = R / np.cos((ang[0] - ang[1]) / 2) * (1 + 1e-9)  # chords tangent to the sphere
    arc = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(n)], axis=1)
    return np.vstack([[-3.0, 0.5, 0.0], arc, [3.0, 0.5, 0.0]])


def test_a_wrapped_string_needs_few_moves_every_one_proven() -> None:
    leg = wrap(60)
    assert sphere_free(leg[:-1], leg[1:]).all()
    got = fewest_moves([leg], sphere_free, tolerance=0.005, offsets=[0.01, 0.02, 0.05],
                       min_move=0.01)[0]
    xyz = got.xyz
    assert len(xyz) < 12 < len(leg)
    assert sphere_free(xyz[:-1], xyz[1:]).all()
    assert polyline_length(xyz) <= 1.005 * polyline_length(leg)
    assert xyz[0].tobytes() == leg[0].tobytes() and xyz[-1].tobytes() == leg[-1].tobytes()
    assert got.tests > 0
    again = fewest_moves([leg], sphere_free, tolerance=0.005, offsets=[0.01, 0.02, 0.05],
                         min_move=0.01)[0]
    assert again.xyz.tobytes() == xyz.tobytes()  # deterministic


def test_a_tighter_tolerance_keeps_more_moves_and_stays_within_it() -> None:
    leg = wrap(60)
    counts = []
    for tol in (0.05, 0.005, 0.0005):
        xyz = fewest_moves([leg], sphere_free, tolerance=tol, offsets=[0.005, 0.01, 0.05],
                           min_move=0.0)[0].xyz
        assert polyline_length(xyz) <= (1 + tol) * polyline_length(leg) * (1 + 1e-12)
        assert sphere_free(xyz[:-1], xyz[1:]).all()
        counts.append(len(xyz))
    assert counts[0] <= counts[1] <= counts[2]


def test_zero_length_and_micro_segments_go_targets_stay() -> None:
    line = np.array([[0.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0], [1.0005, 0, 0], [2.0, 0, 0],
                     [2.0, 0.0004, 0], [3.0, 0, 0]])

    def free(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.ones(len(a), bool)

    xyz = fewest_moves([line], free, tolerance=0.005, offsets=[0.01], min_move=0.001)[0].xyz
    assert xyz.tolist() == [[0.0, 0, 0], [3.0, 0, 0]]
    # an obstacle pins the middle: micro segments are still not written
    def pinned(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return ~((a[:, 0] < 1.0) & (b[:, 0] > 1.0005)) & ~((a[:, 0] < 2.0) & (b[:, 0] > 2.0))

    xyz = fewest_moves([line], pinned, tolerance=0.005, offsets=[], min_move=0.001)[0].xyz
    seg = np.linalg.norm(np.diff(xyz, axis=0), axis=1)
    assert seg.min() > 0 and pinned(xyz[:-1], xyz[1:]).all()
    assert xyz[0].tolist() == [0.0, 0, 0] and xyz[-1].tolist() == [3.0, 0, 0]


def test_offset_vertices_are_rounded_to_the_quantum() -> None:
    leg = wrap(40)
    xyz = fewest_moves([leg], sphere_free, tolerance=0.005, offsets=[0.01, 0.02, 0.05],
                       min_move=0.0, quantum=1e-3)[0].xyz
    inner = xyz[1:-1]
    moved = ~np.isin(inner.view([("", inner.dtype)] * 3), leg.view([("", leg.dtype)] * 3))
    assert moved.any()
    q = inner[moved.ravel()] / 1e-3
    np.testing.assert_allclose(q, np.round(q), atol=1e-6)
    assert sphere_free(xyz[:-1], xyz[1:]).all()
