"""Batch state: a dataclass of (N, …) arrays, one row per environment, with the row operations
every task and plant needs (zeros, take, assign, clear) written once.

A field's trailing shape and fill value are declared with `batch_field`; a trailing size may be
a name given to `zeros`, e.g. `batch_field(("axles",))` and `State.zeros(n, axles=2)`:

    @dataclass
    class Window(BatchState):
        t_start: np.ndarray = batch_field(fill=np.nan)
        slip: np.ndarray = batch_field(("axles",))

A field that is not per row (a flag of the whole batch) is declared with `shared_field(default)`:
`take` copies it, `zeros` leaves it at its default, `assign` and `clear` leave it alone.
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

import numpy as np

Self = TypeVar("Self", bound="BatchState")


def batch_field(shape: tuple[int | str, ...] = (), fill: float = 0.0, dtype: Any = np.float64) -> Any:
    """A batch-state field: an (N, *shape) array of `dtype`, `fill` after `zeros` and `clear`."""
    return dataclasses.field(metadata={"shape": tuple(shape), "fill": fill, "dtype": dtype})


def shared_field(default: Any) -> Any:
    """A field of the whole batch (not per row), e.g. a flag recording which models its rows use."""
    return dataclasses.field(default=default, metadata={"batched": False})


class BatchState:
    """Mixin for dataclasses whose fields are (N, …) arrays (see the module docstring)."""

    @classmethod
    def zeros(cls: type[Self], num_envs: int, **sizes: int) -> Self:
        """A batch of `num_envs` rows, every field at its fill value; `sizes` names trailing sizes."""
        arrays = {}
        for field in _batched(cls):
            meta = field.metadata
            shape = tuple(sizes[s] if isinstance(s, str) else s for s in meta.get("shape", ()))
            arrays[field.name] = np.full((num_envs, *shape), meta.get("fill", 0.0), dtype=meta.get("dtype", np.float64))
        return cls(**arrays)

    def take(self: Self, index: Any) -> Self:
        """A copy holding rows `index`."""
        shared = {
            f.name: getattr(self, f.name) for f in dataclasses.fields(self) if not f.metadata.get("batched", True)
        }
        return type(self)(**{name: np.array(value[index]) for name, value in self._arrays()}, **shared)

    def assign(self, index: Any, rows: "BatchState") -> None:
        """Write `rows` (a batch of the same type: len(index) rows, or one row for an integer index)
        into rows `index`."""
        for name, value in self._arrays():
            value[index] = getattr(rows, name)

    def clear(self, index: Any) -> None:
        """Rows `index` back to each field's fill value."""
        for field in _batched(self):
            getattr(self, field.name)[index] = field.metadata.get("fill", 0.0)

    def _arrays(self) -> list[tuple[str, np.ndarray]]:
        return [(field.name, getattr(self, field.name)) for field in _batched(self)]


def _batched(state: Any) -> list[dataclasses.Field]:
    return [field for field in dataclasses.fields(state) if field.metadata.get("batched", True)]
