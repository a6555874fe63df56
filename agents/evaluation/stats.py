"""Aggregate statistics of bound-normalised scores over runs and conditions, after Agarwal et al. (2021), "Deep
reinforcement learning at the edge of the statistical precipice" (NeurIPS), computed by their library rliable
(``pip install "aalc-gym[benchmark]"``): its stratified bootstrap and estimators, and for the probability of
improvement its formula by rank sums (:func:`improvement`: rliable runs a Mann-Whitney test per task and resample,
minutes for a comparison's entries).

A score matrix is (runs, tasks): a task is a comparison condition, a run a training seed of a learned entry or,
for an entry without several training seeds (a classical design, one learned run), an episode seed. The scores
are bound-normalised (:mod:`aalc_gym.score`: passive 0, the clairvoyant bound 1). The estimates:

- the interquartile mean (IQM): the mean of the middle half of all runs x tasks scores;
- the optimality gap: the mean shortfall below 1 (the bound), ``mean(max(1 - score, 0))``;
- the probability of improvement P(X > Y): per task the chance that a run of X scores above a run of Y (the
  Mann-Whitney U statistic over the runs' pairs, ties half), averaged over the tasks;
- the performance profile: the fraction of all runs x tasks scores above each threshold tau.

Each comes with a 95% percentile confidence interval from the stratified bootstrap (runs resampled with
replacement within each task; for P(X > Y), X's and Y's runs independently). rliable 1.2 draws the bootstrap's
indices from numpy's global generator, so each estimate seeds it with its ``seed`` for the call and restores
its state after: the same seed gives the same interval.

``python -m agents.evaluation.stats DIR/episodes.csv`` (the per-episode rows of ``evaluate.py compare``,
:mod:`agents.evaluation.episodes`) prints them per entry and writes the performance profile.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aalc_gym.extras import hint
from aalc_gym.validation import argument_number, integer, show

from ..common import markdown
from ..common.files import staged_files

DEFAULT_REPS = 2000
"""Bootstrap resamples per estimate (rliable's default for the performance profile)."""

CONFIDENCE = 0.95
"""Coverage of the confidence intervals."""

PROFILE_FILE = "performance_profile.png"

MAX_REPS = 20_000
"""Most bootstrap resamples per estimate (ten times the default): each one takes time in proportion to the
scores resampled."""

MAX_RESAMPLED = 10**8
"""Most scores one estimate may resample (resamples x scores): a minute or so on a loaded machine."""

MAX_CONTROLLERS = 500
"""Most controllers (distinct ``controller`` values) an ``episodes.csv`` read for statistics may hold; a comparison
fields about ten, a leaderboard's plant a few dozen (one per training run)."""
MAX_CONDITIONS = 500
"""Most conditions (tasks) it may hold; the comparison runs five (Table 2) or the ``--condition``s given."""
MAX_RUNS = 10_000
"""Most runs (training seeds, or episode seeds) of one entry in one condition: 7200 s of sea, the comparison's
longest, is 120 episodes."""


@dataclass(frozen=True)
class Interval:
    """A point estimate and the ends of its confidence interval (dimensionless, as the scores)."""

    estimate: float
    low: float
    high: float

    def __str__(self) -> str:
        return f"{self.estimate:.3f} [{self.low:.3f}, {self.high:.3f}]"


def check_scores(name: str, scores: Any, tasks: int | None = None) -> np.ndarray:
    """``scores`` as a float (runs, tasks) matrix; ValueError naming ``name`` for one that is not 2-D, is empty,
    holds a value that is not finite (its run and task), or has other than ``tasks`` columns."""
    matrix = np.asarray(scores, dtype=float)
    if matrix.ndim != 2:
        raise ValueError(f"{name}: a score matrix is (runs, tasks), got shape {matrix.shape}")
    if matrix.size == 0:
        raise ValueError(f"{name}: the score matrix is empty (shape {matrix.shape}); it needs a run and a task")
    bad = np.argwhere(~np.isfinite(matrix))
    if bad.size:
        run, task = bad[0]
        raise ValueError(f"{name}: scores must be finite, got {float(matrix[run, task])!r} at run {run}, task {task}"
                         f" ({len(bad)} such)")
    if tasks is not None and matrix.shape[1] != tasks:
        raise ValueError(f"{name}: {matrix.shape[1]} tasks (shape {matrix.shape}), the other entries have {tasks}")
    return matrix


def check_entries(scores: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The checked matrices of ``scores`` (entry -> (runs, tasks)), all with the first one's tasks."""
    if not scores:
        raise ValueError("no entries: the statistics need at least one score matrix")
    matrices: dict[str, np.ndarray] = {}
    for name, matrix in scores.items():
        matrices[name] = check_scores(name, matrix, next(iter(matrices.values())).shape[1] if matrices else None)
    return matrices


def check_bootstrap(seed: Any, reps: Any) -> tuple[int, int]:
    """The bootstrap's ``seed`` (0 to 2**32 - 1) and resamples ``reps`` (1 to :data:`MAX_REPS`), checked before
    rliable is imported."""
    return integer("seed", seed, 0, 2**32 - 1), integer("reps", reps, 1, MAX_REPS)


@contextmanager
def _seeded(seed: int) -> Iterator[None]:
    """numpy's global generator seeded with ``seed`` (rliable's bootstrap draws from it), restored after."""
    state = np.random.get_state()  # noqa: NPY002  (rliable's generator, not ours)
    np.random.seed(seed)  # noqa: NPY002
    try:
        yield
    finally:
        np.random.set_state(state)  # noqa: NPY002


def check_work(scores: Mapping[str, Any], reps: int) -> None:
    """Refuse an estimate that would resample more than :data:`MAX_RESAMPLED` scores (``reps`` times all the
    scores of ``scores``' matrices, or of their pairs), naming the largest ``reps`` it could take."""
    count = sum(np.size(m) for value in scores.values() for m in (value if isinstance(value, tuple) else (value,)))
    if reps * count > MAX_RESAMPLED:
        raise ValueError(f"reps {reps} x {count} scores: {reps * count:.3g} resampled, more than the "
                         f"{MAX_RESAMPLED:.0e} an estimate may take; give reps at most {max(MAX_RESAMPLED // count, 1)}"
                         f" or fewer runs")


def _estimates(scores: Mapping[str, Any], func: Callable, seed: int, reps: int) -> dict[str, list[Interval]]:
    """rliable's point estimates and intervals of ``func`` on each of ``scores`` (checked, as ``seed``, ``reps``)."""
    check_work(scores, reps)
    from rliable import library

    with _seeded(seed):
        points, intervals = library.get_interval_estimates(dict(scores), func, reps=reps,
                                                           confidence_interval_size=CONFIDENCE)
    return {name: [Interval(float(p), float(lo), float(hi))
                   for p, lo, hi in zip(np.atleast_1d(points[name]), *np.reshape(intervals[name], (2, -1)),
                                        strict=True)]
            for name in scores}


@dataclass(frozen=True)
class Aggregates:
    """An entry's interquartile mean and optimality gap (to 1) over its runs and tasks, with their intervals."""

    iqm: Interval
    optimality_gap: Interval


def aggregates(scores: Mapping[str, Any], seed: int = 0, reps: int = DEFAULT_REPS) -> dict[str, Aggregates]:
    """The :class:`Aggregates` of each entry of ``scores`` (entry -> (runs, tasks) bound-normalised scores, the
    same tasks for all), ``reps`` bootstrap resamples seeded with ``seed``."""
    matrices, (seed, reps) = check_entries(scores), check_bootstrap(seed, reps)
    from rliable import metrics

    def both(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_iqm(x), metrics.aggregate_optimality_gap(x, gamma=1)])

    return {name: Aggregates(*pair) for name, pair in _estimates(matrices, both, seed, reps).items()}


def probability_of_improvement(x: Any, y: Any, seed: int = 0, reps: int = DEFAULT_REPS) -> Interval:
    """P(X > Y) of the (runs, tasks) score matrices ``x`` and ``y`` (the same tasks, any numbers of runs), with its
    interval from ``reps`` resamples of each entry's runs seeded with ``seed``."""
    pair = (check_scores("x", x), check_scores("y", y))
    check_scores("y", pair[1], pair[0].shape[1])
    seed, reps = check_bootstrap(seed, reps)
    return _estimates({"x > y": pair}, improvement, seed, reps)["x > y"][0]


def improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) of two (runs, tasks) matrices: per task the share of run pairs in which X scores above Y, ties
    half (the Mann-Whitney U statistic over m n, as rliable's ``metrics.probability_of_improvement``), averaged
    over the tasks. U is computed from the midranks of the pooled runs, U = R_x - m (m + 1) / 2 (time
    (m + n) log(m + n) and memory m + n per task, where the pairs' m x n comparison would take m n)."""
    from scipy.stats import rankdata

    m, n = x.shape[0], y.shape[0]
    ranks = rankdata(np.concatenate([x, y]), axis=0)  # ties share their mean rank: each tied pair counts half
    u = ranks[:m].sum(axis=0) - m * (m + 1) / 2
    return float(np.mean(u / (m * n)))


def performance_profile(scores: Mapping[str, Any], path: str | Path | None = None, taus: Sequence[float] | None = None,
                        seed: int = 0, reps: int = DEFAULT_REPS) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The thresholds ``taus`` (default 0 to 1 in steps of 0.02; dimensionless) and each entry's profile,
    (3, len(taus)): the fraction of its runs x tasks scores above each tau and that fraction's interval (low,
    high); drawn to ``path`` (a PNG, matplotlib) if given."""
    matrices, (seed, reps) = check_entries(scores), check_bootstrap(seed, reps)
    tau = np.linspace(0.0, 1.0, 51) if taus is None else np.asarray(taus, dtype=float)
    if tau.ndim != 1 or tau.size == 0 or not np.all(np.isfinite(tau)):
        raise ValueError(f"taus must be finite thresholds in a 1-D sequence, got {show(tau.tolist())}")
    check_work(matrices, reps)
    from rliable import library

    with _seeded(seed):
        profiles, intervals = library.create_performance_profile(matrices, tau, reps=reps,
                                                                 confidence_interval_size=CONFIDENCE)
    out = {name: np.vstack([profiles[name], intervals[name]]) for name in matrices}
    if path is not None:
        _plot_profile(tau, profiles, intervals, Path(path))
    return tau, out


def _plot_profile(tau: np.ndarray, profiles: dict, intervals: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rliable import plot_utils

    fig, ax = plt.subplots(figsize=(7, 4))
    plot_utils.plot_performance_profiles(profiles, tau, performance_profile_cis=intervals, ax=ax,
                                         xlabel=r"bound-normalised score $\tau$",
                                         ylabel=r"fraction of scores $> \tau$")
    ax.legend(loc="lower left", fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# -- from the comparison's per-episode rows -------------------------------------------------------------------


def score_matrices(rows: Iterable[Mapping[str, str]], entries: Mapping[str, str] | None = None,
                   ) -> tuple[list[str], dict[str, np.ndarray]]:
    """The tasks (condition labels, in first-seen order) and each entry's (runs, tasks) scores from the rows of
    ``episodes.csv`` (:mod:`agents.evaluation.episodes`). An entry is a controller, or the controllers ``entries`` maps
    to
    one name (the policies of several training runs, e.g. ``{"ppo:seed_0": "ppo", "ppo:seed_1": "ppo"}``). An
    entry with several training seeds has one run per seed (its mean score over the episodes of each condition),
    any other one run per episode seed. ValueError for rows without a score (a comparison without the bound) or
    an entry without a score in every condition."""
    from .episodes import condition_label

    entries = entries or {}
    cells: dict[str, dict[str, dict[str, list[float]]]] = {}  # entry -> task -> run -> scores
    tasks: dict[str, None] = {}  # in first-seen order
    controllers: set[str] = set()
    for row in rows:
        if row["bns"] == "":
            raise ValueError(f"{row['controller']} in {condition_label(row)}: no bound-normalised score (the "
                             f"comparison ran without the clairvoyant bound)")
        task = condition_label(row)
        tasks.setdefault(task)
        controllers.add(row["controller"])
        if len(tasks) > MAX_CONDITIONS:
            raise ValueError(f"more than {MAX_CONDITIONS} conditions (the statistics take 1 to {MAX_CONDITIONS}), "
                             f"at {task}")
        if len(controllers) > MAX_CONTROLLERS:
            raise ValueError(f"more than {MAX_CONTROLLERS} controllers (the statistics take 1 to "
                             f"{MAX_CONTROLLERS}), at {show(row['controller'], 60)}")
        entry = cells.setdefault(entries.get(row["controller"], row["controller"]), {})
        runs = entry.setdefault(task, {})
        key = f"{row['training_seed']}/{row['episode_seed']}"
        if key not in runs and len(runs) >= MAX_RUNS:
            raise ValueError(f"{row['controller']} in {task}: more than {MAX_RUNS} runs (training and episode "
                             f"seeds): more than the statistics take")
        runs.setdefault(key, []).append(score(row))
    matrices = {}
    for name, by_task in cells.items():
        missing = [t for t in tasks if t not in by_task]
        if missing:
            raise ValueError(f"{name}: no scores in {', '.join(missing)}")
        seeds = {key.split("/")[0] for runs in by_task.values() for key in runs}
        per_run = []
        for task in tasks:
            pooled: dict[str, list[float]] = {}
            for key, values in by_task[task].items():
                pooled.setdefault(key.split("/")[0] if len(seeds) > 1 else key, []).extend(values)
            per_run.append([float(np.mean(v)) for _, v in sorted(pooled.items())])
        if len({len(r) for r in per_run}) != 1:
            raise ValueError(f"{name}: unequal numbers of runs across the conditions ({[len(r) for r in per_run]})")
        matrices[name] = np.array(per_run).T
    return list(tasks), matrices


def score(row: Mapping[str, str]) -> float:
    """A row's ``bns``, a number; ValueError naming its controller otherwise."""
    try:
        return float(row["bns"])
    except ValueError:
        raise ValueError(f"{row['controller']}: bns must be a number, got {show(row['bns'], 40)}") from None


def report(rows: Iterable[Mapping[str, str]], against: str = "probe_lqr", out: str | Path | None = None,
           seed: int = 0, reps: int = DEFAULT_REPS, entries: Mapping[str, str] | None = None) -> str:
    """A Markdown table of each entry's runs, IQM, optimality gap and P(entry > ``against``) over the
    conditions of ``rows`` (``episodes.csv``; ``entries`` as :func:`score_matrices`); with ``out``, the
    performance profile written there as :data:`PROFILE_FILE`."""
    seed, reps = check_bootstrap(seed, reps)
    tasks, matrices = score_matrices(rows, entries)
    if against not in matrices:
        raise ValueError(f"against {against!r}: not an entry of the comparison; entries: {', '.join(matrices)}")
    stats = aggregates(matrices, seed, reps)
    entry_rows = []
    for name, matrix in matrices.items():
        better = probability_of_improvement(matrix, matrices[against], seed, reps)
        entry_rows.append([name, matrix.shape[0], stats[name].iqm, stats[name].optimality_gap, better])
    lines = [f"{len(tasks)} conditions; 95% stratified-bootstrap intervals ({reps} resamples, seed {seed})", "",
             *markdown.table(["entry", "runs", "IQM", "optimality gap", f"P(entry > {against})"], entry_rows)]
    if out is not None:
        with staged_files(out) as stage:
            performance_profile(matrices, stage / PROFILE_FILE, seed=seed, reps=reps)
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    from ..common.files import check_output_folder
    from .episodes import iter_episodes

    parser = argparse.ArgumentParser(prog="python -m agents.evaluation.stats", description=__doc__.split("\n\n")[0])
    parser.add_argument("episodes", help="episodes.csv of evaluate.py compare")
    parser.add_argument("--against", default="probe_lqr", help="the entry of P(entry > against)")
    parser.add_argument("--out", help=f"folder for {PROFILE_FILE} (default: none written)")
    parser.add_argument("--seed", type=argument_number, default=0, help="the bootstrap's seed")
    parser.add_argument("--reps", type=argument_number, default=DEFAULT_REPS, help="bootstrap resamples")
    parser.add_argument("--entry", action="append", default=[], metavar="NAME=CONTROLLER,CONTROLLER,...",
                        help="pool the controllers (training runs) into one entry NAME; repeatable")
    args = parser.parse_args(argv)
    try:
        out = None if args.out is None else check_output_folder(args.out)
        entries = pooled(args.entry)
        with hint(exit=True):
            print(report(iter_episodes(args.episodes), args.against, out, args.seed, args.reps, entries), end="")
    except (OSError, ValueError, TypeError) as err:
        parser.error(str(err))


def pooled(options: Sequence[str]) -> dict[str, str]:
    """controller -> entry of the ``--entry NAME=CONTROLLER,...`` options."""
    entries: dict[str, str] = {}
    for text in options:
        name, sep, controllers = text.partition("=")
        members = [c for c in controllers.split(",") if c]
        if not sep or not name or not members:
            raise ValueError(f"--entry {text!r}: expected NAME=CONTROLLER,CONTROLLER,...")
        for controller in members:
            if controller in entries:
                raise ValueError(f"--entry: {controller!r} is pooled twice ({entries[controller]!r}, {name!r})")
            entries[controller] = name
    return entries


if __name__ == "__main__":
    main()
