"""The compact grid's formats and limits: npz /2 (and /1), txt limit, memory budget, slabs."""

import io
import json

import numpy as np
import pytest

import antpath.geometry.lattice as lattice_mod
from antpath.aco import scenes
from antpath.geometry.budget import check_budget, grid_memory, parse_bytes
from antpath.geometry.errors import GridLimitError
from antpath.geometry.grid import build_grid, load_npz, save_npz, write_pre_txt
from antpath.geometry.scene import parse_scene
from antpath.service.artifacts.recording import grid_stride, strided

FIELDS = ("points", "obs", "mov", "allowed", "S")


def _doc(cells, connectivity="26"):
    return {"workspace": {"min": [0, 0, 0], "max": [1, 1, 1]}, "cells": list(cells),
            "connectivity": connectivity, "tool": {"sphere": 0.01},
            "obstacles": [{"box": {"min": [0.3, 0.3, 0.0], "max": [0.6, 0.7, 0.8]}},
                          {"points": [3, 4, 50]}]}


def _save_v1(g):
    """The dense format of before issue 17 (what old files hold)."""
    meta = {"format": "antpath-grid/1", "cells": list(g.cells), "connectivity": g.connectivity,
            "content_hash": g.content_hash}
    buf = io.BytesIO()
    np.savez_compressed(buf, points=g.points, obs=g.obs, mov=g.mov, allowed=g.allowed, S=g.S,
                        workspace_min=g.workspace_min, workspace_max=g.workspace_max,
                        meta=np.frombuffer(json.dumps(meta).encode(), np.uint8))
    buf.seek(0)
    return buf


@pytest.mark.parametrize("conn", ["26", "6", "paper"])
def test_npz_v2_round_trip_and_v1_files_still_load(conn):
    g = build_grid(parse_scene(_doc((9, 8, 5), conn)))
    buf = io.BytesIO()
    save_npz(g, buf)
    v2 = buf.getvalue()
    old = _save_v1(g)
    assert len(v2) < len(old.getvalue())
    for back in (load_npz(io.BytesIO(v2)), load_npz(old)):
        for f in FIELDS:
            a, b = getattr(g, f), getattr(back, f)
            assert a.dtype == b.dtype and np.array_equal(a, b), f
        assert back.content_hash == g.content_hash and back.cells == g.cells
        assert (back.moves is None) == (conn == "paper")
    with np.load(io.BytesIO(v2)) as z:
        assert json.loads(bytes(z["meta"]))["format"] == "antpath-grid/2"
        assert "mov" not in z and "points" not in z
        assert z["obs"].size == -(-g.n_points // 8)  # one bit a cell


def test_dense_tables_and_txt_are_refused_past_the_limit(monkeypatch):
    g = scenes.walled_cube(6)[0]
    monkeypatch.setattr(lattice_mod, "DENSE_MAX_CELLS", 100)
    with pytest.raises(GridLimitError, match="not written past 100 cells") as e:
        write_pre_txt(g, io.StringIO())
    assert e.value.field == "txt"
    with pytest.raises(GridLimitError, match="dense mov table"):
        _ = g.mov
    assert g.edge_count() > 0 and g.S.shape == (216,)  # the compact parts still work


def test_slabs_report_progress_and_equal_one_pass():
    scene = parse_scene(_doc((7, 11, 6)))
    seen = []
    a = build_grid(scene, slab_cells=7 * 6 * 2, progress=lambda *x: seen.append(x))
    b = build_grid(scene, slab_cells=10**9)
    assert [s[0] for s in seen] == list(range(6)) and seen[-1][2:] == (11, 11)
    assert a.stats["slabs"] == 6 and b.stats["slabs"] == 1
    assert np.array_equal(a.moves, b.moves) and np.array_equal(a.obs, b.obs)
    assert a.nbytes() <= 13 * a.n_points + 24 * a.n_points  # obs + moves + S (+ points)


def test_memory_budget_says_what_the_grid_needs():
    with pytest.raises(GridLimitError, match=r"512x512x512 = 134217728 cells would need about "
                                             r"[\d.]+ GiB .* over the memory budget of 1 GiB"):
        parse_scene(_doc((512, 512, 512)), max_memory=2**30)
    with pytest.raises(GridLimitError) as e:
        doc = _doc((1, 1, 1))
        del doc["cells"]
        parse_scene({**doc, "pitch": 1e-3}, max_memory=2**30)
    assert e.value.field == "pitch"
    assert parse_scene(_doc((64, 64, 64)), max_memory=2**30).cells == (64, 64, 64)
    est = grid_memory((512, 512, 512), "26")
    assert est["grid"] == 5 * 512**3 and est["need"] == max(est["build"], est["plan"])
    assert check_budget((10, 10, 10), "paper", 2**30)["need"] > grid_memory((10, 10, 10),
                                                                             "26")["need"]


@pytest.mark.parametrize(("text", "value"), [("8G", 8 * 2**30), ("512MiB", 512 * 2**20),
                                             ("1.5k", 1536), (4096, 4096)])
def test_parse_bytes(text, value):
    assert parse_bytes(text) == value


@pytest.mark.parametrize("text", ["", "8X", "-1G", "0", True])
def test_parse_bytes_rejects(text):
    with pytest.raises(GridLimitError) as e:
        parse_bytes(text, field="--max-memory")
    assert e.value.field == "--max-memory"


def test_recorded_clouds_are_subsampled_past_the_bound():
    assert grid_stride((200, 200, 200)) == 1 and grid_stride((512, 512, 512)) == 3
    idx = strided((5, 4, 3), 2)
    cx, cz, cy = idx % 5, (idx // 5) % 3, idx // 15
    assert idx.size == 3 * 2 * 2 and not (cx % 2).any() and not (cy % 2).any()
    assert not (cz % 2).any() and np.all(np.diff(idx) > 0)


def test_a_build_only_budget_admits_what_planning_would_not():
    doc = _doc((512, 512, 512))
    with pytest.raises(GridLimitError, match="to plan on"):
        parse_scene(doc, max_memory=8 * 2**30)
    assert parse_scene(doc, max_memory=8 * 2**30, budget_for="build").cells == (512,) * 3
