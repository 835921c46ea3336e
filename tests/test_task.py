"""The task building blocks: observation layouts (write, clip, decode, table, keywords) and
batch states (zeros, take, assign, clear)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from envs.core.batch import BatchState, batch_field, shared_field
from envs.task import Block, LogScale, ObservationLayout

LAYOUT = ObservationLayout(
    (
        Block("speed", "vehicle speed", "m/s", 20.0, 5.0),
        Block("wheel", "wheel speeds", "m/s", 20.0, 5.0, "A"),
        Block("error", "position error", "m", LogScale(1e-9, 7.0), 1.0),
        Block("extra", "optional block", "–", "S", 2.0, "F"),
    ),
    sizes={"A": ("vehicle", "drive"), "F": ("features",), "S": ("scale_key", "drive")},
)


def test_a_resolved_layout_writes_scaled_clipped_rows_and_decodes_them_back():
    layout = LAYOUT.resolve(A=2, F=1, S=0.5)
    assert layout.size == 5 and layout.space().shape == (5,)
    assert list(layout.high) == [5.0, 5.0, 5.0, 1.0, 2.0]
    obs = layout.zeros(3)
    speed, wheel = np.array([10.0, 200.0, -4.0]), np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    error, extra = np.array([1e-6, -1e-3, 0.0]), np.array([0.25, 0.5, -9.0])
    layout.write(obs, np.arange(3), speed=speed, wheel=wheel, error=error, extra=extra)
    assert obs[0, 0] == pytest.approx(0.5) and obs[1, 0] == 5.0  # 200/20 = 10 clipped to the bound 5
    assert obs[2, 4] == -2.0  # -9/0.5 = -18 clipped
    decoded = layout.decode(obs)
    assert decoded["speed"][[0, 2]] == pytest.approx([10.0, -4.0])
    assert decoded["wheel"].shape == (3, 2) and decoded["wheel"] == pytest.approx(wheel, rel=1e-6)
    assert decoded["error"] == pytest.approx(error, rel=1e-5, abs=1e-15)
    assert decoded["extra"][:2] == pytest.approx([0.25, 0.5])


def test_writing_rows_leaves_the_others_and_a_missing_block_is_refused():
    layout = LAYOUT.resolve(A=1, F=0, S=1.0)
    assert [b.name for b in layout.blocks] == ["speed", "wheel", "error"]  # width 0 switches a block off
    assert layout.decode(layout.zeros(2))["wheel"].shape == (2, 1)  # symbolic width A = 1 stays a column
    obs = np.full((3, layout.size), 0.25, dtype=np.float32)
    layout.write(obs, np.array([1]), speed=np.array([20.0]), wheel=np.array([[40.0]]), error=np.zeros(1))
    assert obs[1].tolist() == [1.0, 2.0, 0.0] and obs[0].tolist() == obs[2].tolist() == [0.25] * 3
    with pytest.raises(ValueError, match="needs exactly"):
        layout.write(obs, slice(None), speed=np.zeros(3), wheel=np.zeros(3))


def test_the_keywords_and_the_table_come_from_the_layout():
    assert LAYOUT.keywords == ("vehicle", "drive", "features", "scale_key")
    assert LAYOUT.resolve(A=2, F=0, S=1.0).keywords == LAYOUT.keywords  # a resolved layout keeps them
    moved = ObservationLayout(LAYOUT.blocks, LAYOUT.sizes, extra_keywords=("window", "drive"))
    assert moved.keywords == ("vehicle", "drive", "features", "scale_key", "window")
    table = LAYOUT.table().splitlines()
    assert table[0].startswith("| Observation | Name | Width |")
    assert "| wheel speeds | `wheel` | A | m/s | / 20 | ±5 |" in table
    assert "| optional block | `extra` | F | – | / S | ±2 |" in table
    assert "sgn(x) log10(1 + abs(x)/1e-09) / 7" in LAYOUT.table()
    assert all(line.count("|") == 7 for line in LAYOUT.table().splitlines())  # no "|" inside a cell
    with pytest.raises(ValueError, match="not declared"):
        ObservationLayout((Block("x", "x", "m", 1.0, 1.0, "N"),))
    with pytest.raises(ValueError, match="needs values"):
        LAYOUT.resolve(A=1)
    with pytest.raises(ValueError, match="distinct"):
        ObservationLayout((Block("x", "x", "m"), Block("x", "y", "m")))


@dataclass
class Window(BatchState):
    start: np.ndarray = batch_field(fill=np.nan)
    slip: np.ndarray = batch_field(("axles",))
    count: np.ndarray = batch_field(dtype=np.int64)
    magic: bool = shared_field(True)


def test_batch_state_rows():
    window = Window.zeros(4, axles=2)
    assert window.slip.shape == (4, 2) and np.isnan(window.start).all() and window.count.dtype == np.int64
    window.slip[:] = np.arange(8.0).reshape(4, 2)
    window.start[:] = 1.0
    window.magic = False
    rows = window.take(np.array([3, 1]))
    assert rows.slip.tolist() == [[6.0, 7.0], [2.0, 3.0]] and rows.magic is False
    rows.slip[0] = -1.0  # a copy
    assert window.slip[3, 0] == 6.0
    window.assign(np.array([0]), rows.take(np.array([0])))
    assert window.slip[0].tolist() == [-1.0, -1.0] and window.slip[3].tolist() == [6.0, 7.0]
    window.clear(np.array([0, 2]))
    assert np.isnan(window.start[[0, 2]]).all() and window.start[1] == 1.0
    assert window.slip[[0, 2]].tolist() == [[0.0, 0.0], [0.0, 0.0]] and window.slip[1].tolist() == [2.0, 3.0]
    assert window.magic is False
