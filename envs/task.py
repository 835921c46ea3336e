"""The task contract (docs/design.md#task-contract): what the single and the vector env call, the staged
step every task runs, and the observation layout each task declares once.

A *task* is batched numpy logic over N rows. `Task` is the protocol `envs.batched` relies on;
`StagedTask` is the base every task derives from: it owns the step loop, split into the stages
of Gymnasium's functional env and highway-env's hooks,

    advance(action) -> record          physics over one control period (actuators, substeps)
    reward_terms(action, record)       {"reward_<term>": (N,)}; the reward is their sum
    terminated(record)                 (N,) bool; truncation is steps >= max_steps where not terminated
    observe(index, record)             write rows `index` of `obs` (record None at reset)
    accumulate(record)                 episode metrics' running sums and peaks

An `ObservationLayout` lists the observation's blocks (name, width, scale, bound, unit, meaning).
It builds the observation space and its bounds, writes scaled rows, decodes observations back
to physical units for the baselines (`decode`), renders the docstring's table, and names the
keywords that change the observation's size (`keywords`), with which `evaluate.py` rebuilds a
trained agent's env.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from gymnasium import spaces

from envs.core import rng

Arrays = dict[str, np.ndarray]


@runtime_checkable
class Task(Protocol):
    """What `envs.batched.TaskEnv` and `TaskVectorEnv` call on a task."""

    num_envs: int
    config: dict[str, Any]
    dt: float
    steps: np.ndarray
    obs: np.ndarray
    observation_layout: "ObservationLayout"
    single_action_space: spaces.Box
    single_observation_space: spaces.Box
    primary_metric: tuple[str, float]

    def seed(self, index: np.ndarray, seeds: np.ndarray) -> None: ...
    def reset(self, index: np.ndarray) -> None: ...
    def step(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Arrays]: ...
    def step_info(self) -> Arrays: ...
    def episode_metrics(self, index: np.ndarray) -> Arrays: ...
    def trace_signals(self) -> Arrays: ...
    def render_frame(self, i: int) -> np.ndarray: ...


class StagedTask:
    """Base of every task: the staged step, per-row random streams, truncation after `max_steps`.

    Subclasses set `num_envs`, `config`, `dt`, `max_steps` (a number or one per row),
    `observation_layout` (a layout with its sizes resolved), `obs`, `steps`, `streams` (or override
    `seed`) and the spaces, and implement the stages.
    """

    num_envs: int
    max_steps: int
    steps: np.ndarray
    streams: np.ndarray
    obs: np.ndarray

    def seed(self, index: np.ndarray, seeds: np.ndarray) -> None:
        """Restart the random streams of rows `index` from `seeds` (uint64)."""
        self.streams[index] = rng.seed_states(seeds)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Arrays]:
        """Advance all rows by one control period; (obs, reward, terminated, truncated, reward terms)."""
        action = np.minimum(np.maximum(action, -1.0), 1.0)
        record = self.advance(action)
        self.steps += 1
        reward_terms = self.reward_terms(action, record)
        terminated = self.terminated(record)
        truncated = (self.steps >= self.max_steps) & ~terminated  # an episode that ended by itself is not cut
        self.observe(slice(None), record)
        self.accumulate(record)
        return self.obs, total(reward_terms), terminated, truncated, reward_terms

    def advance(self, action: np.ndarray) -> Any:
        raise NotImplementedError

    def reward_terms(self, action: np.ndarray, record: Any) -> Arrays:
        raise NotImplementedError

    def terminated(self, record: Any) -> np.ndarray:
        """No termination unless the task says so."""
        return np.zeros(self.num_envs, dtype=bool)

    def observe(self, index: Any, record: Any) -> None:
        raise NotImplementedError

    def accumulate(self, record: Any) -> None:
        """Nothing to accumulate unless the task says so."""


def total(reward_terms: Arrays) -> np.ndarray:
    """The reward: the terms' sum in insertion order (a + b + …, as a task would write it by hand)."""
    terms = iter(reward_terms.values())
    reward = next(terms)
    for term in terms:
        reward = reward + term
    return reward


@dataclass(frozen=True)
class LogScale:
    """Signed logarithmic scaling: x ↦ sgn(x) log10(1 + |x|/unit) / decades, for signals that
    span decades (stick-slip errors from nanometres to millimetres)."""

    unit: float
    decades: float

    def encode(self, value: np.ndarray) -> np.ndarray:
        return np.sign(value) * np.log10(1.0 + np.abs(value) / self.unit) / self.decades

    def decode(self, scaled: np.ndarray) -> np.ndarray:
        return np.sign(scaled) * self.unit * (10.0 ** (np.abs(scaled) * self.decades) - 1.0)

    def __str__(self) -> str:
        # No "|" (the docstring tables are Markdown): x ↦ sgn(x)·log10(1 + abs(x)/unit)/decades.
        return f"sgn(x) log10(1 + abs(x)/{self.unit:g}) / {self.decades:g}"


@dataclass(frozen=True)
class Block:
    """One block of an observation: `width` entries of one signal.

    `width` and `scale` may be names resolved per env (e.g. "A" driven axles; a width that resolves
    to 0 switches the block off); the stored value is
    value / scale (or `scale.encode(value)` for a LogScale), clipped to ±bound.
    """

    name: str
    meaning: str
    unit: str
    scale: float | str | LogScale = 1.0
    bound: float = 1.0
    width: int | str = 1

    def scale_text(self) -> str:
        if isinstance(self.scale, LogScale):
            return str(self.scale)
        return "1" if self.scale == 1.0 else f"/ {self.scale:g}" if isinstance(self.scale, float) else f"/ {self.scale}"

    def encode(self, value: np.ndarray) -> np.ndarray:
        """Physical values → the block's scaled entries (before the float32 store and the clip)."""
        if isinstance(self.scale, LogScale):
            return self.scale.encode(value)
        return value / self.scale if self.scale != 1.0 else value

    def decode(self, scaled: np.ndarray) -> np.ndarray:
        """The block's scaled entries → physical values."""
        if isinstance(self.scale, LogScale):
            return self.scale.decode(scaled)
        return scaled * self.scale if self.scale != 1.0 else scaled


def _symbols(blocks: tuple[Block, ...]) -> set[str]:
    """The symbolic widths and scales of `blocks` (what `resolve` needs values for)."""
    return {b.width for b in blocks if isinstance(b.width, str)} | {b.scale for b in blocks if isinstance(b.scale, str)}


class ObservationLayout:
    """An observation as an ordered list of blocks (see the module docstring).

    `sizes` maps each symbolic width or scale (e.g. "A") to the keywords that set it;
    `extra_keywords` names keywords that change what a block means without changing its width or
    scale (where a scan's points lie). `resolve` gives a layout whose widths and scales are numbers,
    which builds and decodes observations and keeps `sizes`, so that its `keywords` are the same.
    """

    def __init__(
        self,
        blocks: tuple[Block, ...],
        sizes: dict[str, tuple[str, ...]] | None = None,
        extra_keywords: tuple[str, ...] = (),
        vectors: frozenset = frozenset(),
    ):
        self.blocks = blocks
        self.sizes = dict(sizes or {})
        self.extra_keywords = tuple(extra_keywords)  # change what a block means, not its width or scale
        self.vectors = vectors  # blocks of symbolic width: decoded as (N, width) even when width is 1
        names = [block.name for block in blocks]
        if len(set(names)) != len(names):
            raise ValueError(f"observation blocks must have distinct names: {names}")
        symbols = _symbols(blocks)
        if not symbols <= set(self.sizes):
            raise ValueError(f"observation layout: {sorted(symbols - set(self.sizes))} are not declared in sizes")
        self._slices: dict[str, slice] = {}
        if not symbols:
            self._resolve_slices()

    @property
    def keywords(self) -> tuple[str, ...]:
        """The env keywords that change the observation (its size, scaling or meaning), in declaration order."""
        seen: dict[str, None] = {}
        for keys in self.sizes.values():
            seen.update(dict.fromkeys(keys))
        seen.update(dict.fromkeys(self.extra_keywords))
        return tuple(seen)

    def resolve(self, **values: float) -> "ObservationLayout":
        """The layout with symbolic widths and scales replaced by `values` (e.g. A=2)."""
        missing = _symbols(self.blocks) - set(values)
        if missing:
            raise ValueError(f"observation layout needs values for {sorted(missing)}")

        def number(x: Any) -> Any:
            return values[x] if isinstance(x, str) else x

        blocks = tuple(
            Block(b.name, b.meaning, b.unit, number(b.scale), b.bound, int(number(b.width))) for b in self.blocks
        )
        vectors = frozenset(b.name for b in self.blocks if isinstance(b.width, str))
        kept = tuple(b for b in blocks if b.width > 0)  # width 0: a block switched off
        return ObservationLayout(kept, self.sizes, self.extra_keywords, vectors)

    def _resolve_slices(self) -> None:
        start = 0
        for block in self.blocks:
            self._slices[block.name] = slice(start, start + block.width)
            start += block.width
        self.size = start
        self.high = np.concatenate([np.full(b.width, b.bound, dtype=np.float32) for b in self.blocks])
        self.low = -self.high

    def space(self) -> spaces.Box:
        return spaces.Box(self.low, self.high, dtype=np.float32)

    def zeros(self, num_envs: int) -> np.ndarray:
        return np.zeros((num_envs, self.size), dtype=np.float32)

    def slice(self, name: str) -> slice:
        return self._slices[name]

    def write(self, obs: np.ndarray, index: Any, **values: Any) -> None:
        """Scale and write every block's physical `values` into rows `index`, then clip them."""
        if values.keys() != self._slices.keys():
            raise ValueError(f"observation write needs exactly {list(self._slices)}, got {list(values)}")
        for block in self.blocks:
            value = block.encode(values[block.name])
            if block.width == 1:  # a column: (n,) or (n, 1) values
                obs[index, self._slices[block.name].start] = value[:, 0] if np.ndim(value) == 2 else value
            else:
                obs[index, self._slices[block.name]] = value
        if isinstance(index, slice):  # a view: clip in place
            rows = obs[index]
            np.minimum(rows, self.high, out=rows)
            np.maximum(rows, self.low, out=rows)
        else:
            obs[index] = np.clip(obs[index], self.low, self.high)

    def decode(self, obs: np.ndarray) -> Arrays:
        """Observations (N, size) → {block: physical values}: (N,) for a block of width 1, (N, width) for
        the others and for every block of symbolic width (an A-axle block stays (N, A) when A = 1)."""
        obs = np.asarray(obs, dtype=np.float64)
        out = {}
        for block in self.blocks:
            part = block.decode(obs[:, self._slices[block.name]])
            out[block.name] = part[:, 0] if block.width == 1 and block.name not in self.vectors else part
        return out

    def carried(self, name: str, value: np.ndarray) -> np.ndarray:
        """Block `name`'s physical values as an observation carries them: encoded, stored as float32, clipped to
        ±bound and decoded (what a controller reading the observation sees, without writing one)."""
        block = next(b for b in self.blocks if b.name == name)
        stored = np.clip(np.float32(block.encode(value)), -block.bound, block.bound)
        return block.decode(np.asarray(stored, dtype=np.float64))

    def table(self) -> str:
        """The docstring's observation table (Markdown), in vector order."""
        rows = ["| Observation | Name | Width | Unit | Scaling | Bound |", "|---|---|---|---|---|---|"]
        for b in self.blocks:
            rows.append(f"| {b.meaning} | `{b.name}` | {b.width} | {b.unit} | {b.scale_text()} | ±{b.bound:g} |")
        return "\n".join(rows)


def public_data(name: str, doc: str) -> property:
    """A read-only env attribute forwarding the task's public (non-privileged) data `name`."""
    return property(lambda env: getattr(env.task, name), doc=doc)


#: Smallest span of a log score [decades]: a reference already at the floor would divide by zero.
LOG_SPAN_MIN = 0.1


@dataclass(frozen=True)
class Score:
    """An env's normalized score: its primary metric mapped per episode to 0 at a named reference
    controller and 1 at the physical limit, so that campaigns can aggregate across envs.

    `kind="linear"`: (m − m_ref) / max(m_lim − m_ref, floor) (for a lower-is-better metric the
    signs flip), where m_ref is `reference`'s metric on the same episode (or `reference_value`
    when `reference` is None: the metric is already relative, e.g. an improvement over a passive
    twin) and m_lim is the episode metric named `limit` (the oracle's) or the number `limit`.
    `floor` (in the metric's unit) keeps the span finite where the reference is at the limit.
    `kind="log"` (a lower-is-better error with no finite limit): log10(m_ref / m) / log10(m_ref /
    floor): 1 when the error reaches `floor`, the stated resolution of the task.
    """

    metric: str
    reference: str | None
    limit: str | float
    kind: str = "linear"
    floor: float = 0.0
    higher_is_better: bool = True
    reference_value: float = 0.0
    why: str = ""

    @property
    def primary(self) -> tuple[str, float]:
        """(metric, +1 if higher is better else −1): the task's `primary_metric`, what scoreboards rank by."""
        return self.metric, 1.0 if self.higher_is_better else -1.0

    def __call__(self, metrics: Arrays, reference: Arrays | None = None) -> np.ndarray:
        """Per-episode scores from the episode metrics of a controller and of the reference."""
        value = np.asarray(metrics[self.metric], dtype=np.float64)
        if self.reference is None:
            ref = np.full_like(value, self.reference_value)
        else:
            if reference is None:
                raise ValueError(f"the score of {self.metric} needs the reference controller {self.reference!r}")
            ref = np.asarray(reference[self.metric], dtype=np.float64)
        if self.kind == "log":
            tiny = np.finfo(np.float64).tiny
            span = np.maximum(np.log10(np.maximum(ref, tiny) / self.floor), LOG_SPAN_MIN)
            return np.log10(np.maximum(ref, tiny) / np.maximum(value, tiny)) / span
        limit = np.asarray(metrics[self.limit] if isinstance(self.limit, str) else self.limit, dtype=np.float64)
        sign = 1.0 if self.higher_is_better else -1.0
        return sign * (value - ref) / np.maximum(sign * (limit - ref), self.floor)
