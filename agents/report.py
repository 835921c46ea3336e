"""The leaderboard's report from a campaign's saved scorings (docs/leaderboard.md): scores.csv (one row
per episode), aggregate.csv (per env, test set and controller: mean and IQM of the normalized score
with 95 % bootstrap intervals over training runs × episodes, the probability of improvement over
each baseline, the median of the primary metric), leaderboard.md and plots."""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.campaign import env_score, read_record, scorings_of, stem, trials_of, write_text
from agents.statistics import bootstrap_interval, improvement_interval
from agents.suite import Suite

LIMIT = "physical limit"


@dataclass
class Entry:
    """One controller on one test set: its (runs, episodes) metrics, returns and scores."""

    env_id: str
    test_set: str
    controller: str
    learned: bool
    privileged: bool
    training_seeds: list[int | None]
    seed: int
    metrics: dict[str, np.ndarray]  # name → (runs, episodes)
    returns: np.ndarray  # (runs, episodes)
    scores: np.ndarray | None = None  # (runs, episodes)


def load_entries(suite: Suite, out: Path) -> list[Entry]:
    """Every saved scoring of the suite, learned agents' seeds stacked as rows, scored per episode."""
    grouped: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for item in scorings_of(suite, out):
        try:
            saved = json.loads(item.path(out).read_text())
        except (OSError, ValueError):
            continue
        grouped.setdefault((item.env_id, item.test_set.name, item.controller), []).append(saved)
    entries = []
    for (env_id, test_set, controller), runs in grouped.items():
        names = list(dict.fromkeys(name for run in runs for name in run["metrics"]))
        episodes = len(runs[0]["returns"])
        metrics = {
            name: np.array([run["metrics"].get(name, [np.nan] * episodes) for run in runs], dtype=float)
            for name in names
        }
        entries.append(
            Entry(
                env_id,
                test_set,
                controller,
                learned=runs[0]["training_seed"] is not None,
                privileged=bool(runs[0]["privileged"]),
                training_seeds=[run["training_seed"] for run in runs],
                seed=int(runs[0]["seed"]),
                metrics=metrics,
                returns=np.array([run["returns"] for run in runs], dtype=float),
            )
        )
    for entry in entries:
        score = env_score(entry.env_id)
        reference = next(
            (
                e
                for e in entries
                if (e.env_id, e.test_set, e.controller) == (entry.env_id, entry.test_set, score.reference)
            ),
            None,
        )
        if score.reference is None or reference is not None:
            ref = None if reference is None else {k: v[0] for k, v in reference.metrics.items()}
            entry.scores = np.stack(
                [score({k: v[r] for k, v in entry.metrics.items()}, ref) for r in range(len(entry.returns))]
            )
    return entries


def write_scores_csv(entries: list[Entry], path: Path) -> None:
    """One row per episode (and training run)."""
    metric_names = list(dict.fromkeys(name for entry in entries for name in entry.metrics))
    columns = ["env_id", "test_set", "controller", "training_seed", "episode", "seed", *metric_names, "return", "score"]
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(columns)
    for entry in entries:
        for r, training_seed in enumerate(entry.training_seeds):
            for e in range(entry.returns.shape[1]):
                values = [entry.metrics[name][r, e] if name in entry.metrics else np.nan for name in metric_names]
                score = entry.scores[r, e] if entry.scores is not None else np.nan
                writer.writerow(
                    [entry.env_id, entry.test_set, entry.controller, "" if training_seed is None else training_seed]
                    + [e, entry.seed + e, *values, entry.returns[r, e], score]
                )
    write_text(path, buffer.getvalue())


def aggregate_rows(entries: list[Entry]) -> list[dict[str, Any]]:
    """Per env, test set and controller: the score statistics and P(improvement) over each baseline."""
    rows = []
    for entry in entries:
        score = env_score(entry.env_id)
        row: dict[str, Any] = {
            "env_id": entry.env_id,
            "test_set": entry.test_set,
            "controller": entry.controller,
            "learned": entry.learned,
            "privileged": entry.privileged,
            "runs": len(entry.training_seeds),
            "episodes": entry.returns.shape[1],
            f"median_{score.metric}": float(np.nanmedian(entry.metrics[score.metric])),
        }
        if entry.scores is not None and np.isfinite(entry.scores).all():
            mean, iqm = bootstrap_interval(entry.scores, "mean"), bootstrap_interval(entry.scores, "iqm")
            row.update(mean=mean.value, mean_low=mean.low, mean_high=mean.high)
            row.update(iqm=iqm.value, iqm_low=iqm.low, iqm_high=iqm.high)
            for other in entries:
                if (other.env_id, other.test_set) != (entry.env_id, entry.test_set) or other.learned:
                    continue
                if other.controller == entry.controller or other.scores is None:
                    continue
                p = improvement_interval(entry.scores, other.scores)
                row[f"p_improve_{other.controller}"] = p.value
                row[f"p_improve_{other.controller}_low"], row[f"p_improve_{other.controller}_high"] = p.low, p.high
        rows.append(row)
    return rows


def write_aggregate_csv(rows: list[dict[str, Any]], path: Path) -> None:
    columns = list(dict.fromkeys(key for row in rows for key in row))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, columns, restval="")
    writer.writeheader()
    writer.writerows(rows)
    write_text(path, buffer.getvalue())


def _interval(row: dict[str, Any], key: str) -> str:
    if key not in row:
        return "–"
    return f"{row[key]:.3f} [{row[key + '_low']:.3f}, {row[key + '_high']:.3f}]"


def markdown(suite: Suite, entries: list[Entry], rows: list[dict[str, Any]], out: Path) -> str:
    """A table per env and test set, best first; the limit row; privileged controllers marked; the
    learned agents' aggregate across envs; the trials' records (wall time, timesteps, failures)."""
    lines = [f"# Leaderboard: suite `{suite.name}`", ""]
    lines += [
        "Scores: 0 = the env's reference controller, 1 = the physical limit, per episode (see each env's "
        "`SCORE`). Intervals: 95 % bootstrap over training runs × episodes. P(>best baseline): probability "
        "that the controller beats the best non-privileged baseline on the same episode.",
        "",
    ]
    for plan in suite.envs:
        score = env_score(plan.env_id)
        for test_set in plan.test_sets:
            group = [r for r in rows if (r["env_id"], r["test_set"]) == (plan.env_id, test_set.name)]
            if not group:
                continue
            fair = [r for r in group if not r["learned"] and not r["privileged"] and "mean" in r]
            best = max(fair, key=lambda r: r["mean"])["controller"] if fair else None
            lines += [
                f"## {plan.env_id} — `{test_set.name}` ({test_set.episodes} episodes from seed {test_set.seed}"
                f"{', ' + repr(test_set.env_kwargs) if test_set.env_kwargs else ''})",
                "",
                f"| controller | runs | score mean | score IQM | P(> {best}) | median {score.metric} |",
                "|---|---|---|---|---|---|",
            ]
            for row in sorted(group, key=lambda r: -r.get("mean", -np.inf)):
                label = row["controller"] + (" (privileged oracle)" if row["privileged"] else "")
                label += " (learned)" if row["learned"] else ""
                p = _interval(row, f"p_improve_{best}") if row["learned"] and best else "–"
                lines.append(
                    f"| {label} | {row['runs']} | {_interval(row, 'mean')} | {_interval(row, 'iqm')} | {p} "
                    f"| {row[f'median_{score.metric}']:.4g} |"
                )
            lines.append(f"| {LIMIT} | – | 1 | 1 | – | – |")
            lines.append("")
    lines += across_envs(entries)
    lines += trial_table(suite, out)
    return "\n".join(lines) + "\n"


def across_envs(entries: list[Entry]) -> list[str]:
    """Each learned algo's mean and IQM over all envs and test sets (episodes pooled, runs kept)."""
    algos = sorted({e.controller for e in entries if e.learned and e.scores is not None})
    if not algos:
        return []
    lines = [
        "## Learned agents across envs",
        "",
        "| algo | env × test sets | score mean | score IQM |",
        "|---|---|---|---|",
    ]
    for algo in algos:
        parts = [e.scores for e in entries if e.controller == algo and e.scores is not None]
        runs = min(p.shape[0] for p in parts)
        pooled = np.concatenate([p[:runs] for p in parts], axis=1)
        mean, iqm = bootstrap_interval(pooled, "mean"), bootstrap_interval(pooled, "iqm")
        lines.append(
            f"| {algo} | {len(parts)} | {mean.value:.3f} [{mean.low:.3f}, {mean.high:.3f}] "
            f"| {iqm.value:.3f} [{iqm.low:.3f}, {iqm.high:.3f}] |"
        )
    return lines + [""]


def trial_table(suite: Suite, out: Path) -> list[str]:
    lines = [
        "## Training runs",
        "",
        "| trial | status | timesteps | wall time [s] | machine |",
        "|---|---|---|---|---|",
    ]
    for trial in trials_of(suite):
        record = read_record(trial.record_path(out))
        if record is None:
            lines.append(f"| {trial.name} | not run or interrupted | – | – | – |")
            continue
        status = record["status"] if record["status"] == "finished" else f"**failed**: {record.get('error')}"
        lines.append(
            f"| {trial.name} | {status} | {record.get('timesteps')} | {record.get('wall_time_s')} "
            f"| {record.get('machine')} |"
        )
    return lines + [""]


def plot(suite: Suite, entries: list[Entry], rows: list[dict[str, Any]], out: Path) -> list[Path]:
    """Per-env score intervals, performance profiles and the learning curves of the trials."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    folder = out / "plots"
    folder.mkdir(parents=True, exist_ok=True)
    for plan in suite.envs:
        group = [r for r in rows if r["env_id"] == plan.env_id and "mean" in r]
        if not group:
            continue
        fig, ax = plt.subplots(figsize=(7, 0.4 * len(group) + 1.2))
        labels = [f"{r['controller']} · {r['test_set']}" for r in group]
        y = np.arange(len(group))
        ax.errorbar(
            [r["iqm"] for r in group],
            y,
            xerr=[[r["iqm"] - r["iqm_low"] for r in group], [r["iqm_high"] - r["iqm"] for r in group]],
            fmt="o",
        )
        ax.set_yticks(y, labels)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.axvline(1.0, color="0.3", lw=0.8, ls="--")
        ax.set_xlabel("normalized score (IQM, 95 % interval)")
        ax.set_title(plan.env_id)
        written.append(_save(fig, folder / f"{stem(plan.env_id)}_scores.png"))
        written.append(performance_profile(plt, plan.env_id, entries, folder))
        curve = learning_curves(plt, suite, plan.env_id, out, folder)
        if curve is not None:
            written.append(curve)
    return written


def performance_profile(plt: Any, env_id: str, entries: list[Entry], folder: Path) -> Path:
    """Fraction of (run, episode) scores above τ, per controller (Agarwal et al. 2021)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    tau = np.linspace(-1.0, 1.5, 251)
    for entry in entries:
        if entry.env_id != env_id or entry.scores is None:
            continue
        values = entry.scores.ravel()
        ax.plot(tau, [(values > t).mean() for t in tau], label=f"{entry.controller} · {entry.test_set}")
    ax.set_xlabel("normalized score τ")
    ax.set_ylabel("fraction of episodes with score > τ")
    ax.legend(fontsize=7)
    ax.set_title(f"{env_id}: performance profile")
    return _save(fig, folder / f"{stem(env_id)}_profile.png")


def learning_curves(plt: Any, suite: Suite, env_id: str, out: Path, folder: Path) -> Path | None:
    """Mean return of the periodic evaluations (their own seeds, never the test seeds) per trial."""
    fig, ax = plt.subplots(figsize=(6, 4))
    drawn = False
    for trial in trials_of(suite):
        path = trial.run_dir(out) / "evaluations.csv"
        if trial.env_id != env_id or not path.is_file():
            continue
        rows = list(csv.DictReader(io.StringIO(path.read_text())))
        if rows:
            ax.plot([int(r["timesteps"]) for r in rows], [float(r["mean_return"]) for r in rows], label=trial.name)
            drawn = True
    if not drawn:
        plt.close(fig)
        return None
    ax.set_xlabel("timesteps")
    ax.set_ylabel("evaluation mean return")
    ax.legend(fontsize=6)
    ax.set_title(f"{env_id}: sample efficiency")
    return _save(fig, folder / f"{stem(env_id)}_learning.png")


def _save(fig: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    from agents.sb3 import atomic_write

    fig.tight_layout()
    atomic_write(path, lambda p: fig.savefig(p, format="png", dpi=90))
    plt.close(fig)
    return path


def write_report(suite: Suite, out: Path, plots: bool = True) -> list[Path]:
    """scores.csv, aggregate.csv, leaderboard.md (and plots) under `out` from its saved scorings."""
    entries = load_entries(suite, out)
    rows = aggregate_rows(entries)
    write_scores_csv(entries, out / "scores.csv")
    write_aggregate_csv(rows, out / "aggregate.csv")
    write_text(out / "leaderboard.md", markdown(suite, entries, rows, out))
    written = [out / "scores.csv", out / "aggregate.csv", out / "leaderboard.md"]
    if plots:
        written += plot(suite, entries, rows, out)
    return written
