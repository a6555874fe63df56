"""Learning curves of the benchmark's stored runs: the bound-normalised score (BNS) of every checkpoint on the
Table 2 conditions, against env steps and against training seconds, over the seeds with 95% intervals.

    python benchmarks/learning_curves.py                         # agents/benchmark/ideal, 4 episodes per row
    python benchmarks/learning_curves.py --plant valve --episodes 10 --out /tmp/curves
    python benchmarks/learning_curves.py --from-csv docs/benchmark/learning_curves_ideal.csv --out /tmp/curves

For each algorithm with complete run folders ``RUNS/<plant>/<algo>_seed<k>`` (``benchmarks/leaderboard.py
--retrain`` writes them), each checkpoint (``checkpoints/<steps>``, with the training seconds it was saved at)
and the final policy are rolled out on the first ``--episodes`` of the comparison's episode seeds in every
Table 2 row (:func:`agents.evaluation.rollouts.run_episodes`, the plant's env) and each episode is scored against the
stored
passive and bound costs of the same waves (:func:`aalc_gym.score.reference`: no bound is solved). A point of a
curve is the interquartile mean over the seeds and rows of the seeds' mean scores per row, with its 95%
stratified-bootstrap interval (:func:`agents.evaluation.stats.aggregates`), at the checkpoint's steps and the seeds'
mean
seconds. The steps and seconds to BNS 0.9 are those of the first checkpoint whose IQM reaches 0.9.

Writes (default ``OUT``: ``reports/benchmark``) ``OUT/learning_curves_<plant>.csv`` (one row per run, checkpoint and
Table 2 row) and ``OUT/learning_curves_<plant>.png`` (BNS against steps and against seconds, the intervals as
bands, a row of panels per algorithm family, LQR and the probe LQR as lines when ``OUT/episodes_<plant>.csv``
holds them) and prints each algorithm's curve and its steps and seconds to 0.9. Deterministic for the same run
folders. ``--from-csv`` redraws the figure from a stored CSV alone.
"""

from __future__ import annotations

import argparse
import csv
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aalc_gym.score import reference, references
from agents.cli import add_workers
from agents.common.plants import plant_kwargs
from agents.common.progress import ProgressLog
from agents.controllers.policy import SB3Policy
from agents.evaluation.rollouts import EPISODE_S, rollouts, table2_conditions
from agents.evaluation.stats import Interval, aggregates
from agents.runs.run_folder import read_status
from agents.training.train import CHECKPOINTS_DIR

ROOT = Path(__file__).resolve().parents[1]
TARGET = 0.9
"""The score whose first crossing is reported (steps and seconds to it)."""
COLUMNS = ("algo", "run", "timesteps", "train_seconds", "row", "bns")


@dataclass(frozen=True)
class Point:
    """One checkpoint step of an algorithm's curve: its steps, the seeds' mean training seconds (s) and the IQM of
    the BNS over seeds and rows with its interval."""

    timesteps: int
    seconds: float
    score: Interval


def prior(run: Path) -> Path | None:
    """The run folder whose policy ``run`` started from (``init_from`` in its status, a path relative to the
    repository's root unless absolute), if it is there to read; None for a run that started afresh."""
    init = (read_status(run) or {}).get("init_from")
    if not init:
        return None
    path = Path(init) if Path(init).is_absolute() else ROOT / init
    return path if (read_status(path) or {}).get("status") == "complete" else None


def spent(run: Path) -> tuple[int, float]:
    """The env steps and seconds of training of ``run``'s own status, plus those of its :func:`prior` run."""
    status, before = read_status(run) or {}, prior(run)
    steps, seconds = int(status.get("timesteps", 0)), float(status.get("train_seconds", np.nan))
    if before is not None:
        first = read_status(before) or {}
        steps, seconds = steps + int(first["timesteps"]), seconds + float(first["train_seconds"])
    return steps, seconds


def checkpoints(run: Path) -> list[Path]:
    """The policy folders of a run in training order: the policy it started from (:func:`prior`), its
    checkpoints, then the final policy (unless a checkpoint holds the same step)."""
    saved = sorted((run / CHECKPOINTS_DIR).glob("[0-9]" * 9))
    last = int(saved[-1].name) if saved else -1
    before, final = prior(run), (read_status(run) or {}).get("timesteps") != last
    return [*([before] if before else []), *saved, *([run] if final else [])]


def checkpoint_points(runs: dict[str, list[Path]]) -> list[tuple[str, Path, Path, tuple[int, float]]]:
    """Every checkpoint of ``runs`` (algorithm -> run folders): its algorithm, run, folder and the env steps and
    seconds of training at it (counted from the start of the run a run continues)."""
    points = []
    for algo, folders in runs.items():
        for run in folders:
            for folder in checkpoints(run):
                status = read_status(folder) or {}
                steps, seconds = int(status["timesteps"]), float(status["train_seconds"])
                before = prior(run)
                if before is not None and folder != before:
                    more = spent(before)
                    steps, seconds = steps + more[0], seconds + more[1]
                points.append((algo, run, folder, (steps, seconds)))
    return points


def score_rows(plant: str, runs: dict[str, list[Path]], episodes: int, progress: bool = True,
               workers: int = 1) -> list[dict]:
    """The mean BNS per Table 2 row of every checkpoint of ``runs`` (algorithm -> run folders) on ``plant``, over
    the first ``episodes`` reference episode seeds: rows of :data:`COLUMNS`. ``workers``: processes that share
    the rollouts (:func:`agents.evaluation.rollouts.rollouts`)."""
    seeds = references()["seeds"][:episodes]
    conditions, env = table2_conditions(), plant_kwargs(plant)
    found = checkpoint_points(runs)
    points = [(algo, run, folder) for algo, run, folder, _ in found]
    spent_at = [at for *_, at in found]
    policies = []
    for _, _, folder in points:
        with warnings.catch_warnings():  # a checkpoint is an unfinished run, as expected here
            warnings.filterwarnings("ignore", message=".*is an unfinished run")
            policies.append(SB3Policy.from_run(folder))
    log = ProgressLog("learning curves", len(points) * len(conditions), "rollouts", show=progress)
    bns = {}
    for (i, j), records in rollouts(policies, conditions, seeds, EPISODE_S, env, workers):
        c = conditions[i]
        bns[i, j] = np.mean([reference(plant, c.row, s).score(cost)
                             for s, cost in zip(seeds, records.episode_quadratic_costs(), strict=True)])
        log.advance(note=f"{points[j][1].name} at {spent_at[j][0]:,} steps, row {c.row}")
    return [{"algo": algo, "run": run.name, "timesteps": spent_at[j][0], "train_seconds": spent_at[j][1],
             "row": c.row, "bns": float(bns[i, j])}
            for j, (algo, run, _) in enumerate(points) for i, c in enumerate(conditions)]


def curves(rows: list[dict], seed: int = 0, reps: int = 2000) -> dict[str, list[Point]]:
    """Per algorithm its :class:`Point` at every checkpoint step that all its runs reached and, if its runs ended
    at different steps (on a time budget), one more at their final policies (the mean of their steps)."""
    out: dict[str, list[Point]] = {}
    for algo in dict.fromkeys(r["algo"] for r in rows):
        mine = [r for r in rows if r["algo"] == algo]
        runs = sorted({r["run"] for r in mine})
        final = {run: max(r["timesteps"] for r in mine if r["run"] == run) for run in runs}
        groups = [[r for r in mine if r["timesteps"] == step]
                  for step in sorted(set.intersection(*({r["timesteps"] for r in mine if r["run"] == run}
                                                        for run in runs)))]
        if len(set(final.values())) > 1:
            groups.append([r for r in mine if r["timesteps"] == final[r["run"]]])
        out[algo] = [point(group, runs, algo, seed, reps) for group in groups]
    return out


def point(group: list[dict], runs: list[str], algo: str, seed: int, reps: int) -> Point:
    """The :class:`Point` of the rows ``group`` (one checkpoint of each of ``runs``, five rows each)."""
    matrix = np.array([[r["bns"] for r in sorted(group, key=lambda r: r["row"]) if r["run"] == run] for run in runs])
    steps = round(float(np.mean([r["timesteps"] for r in group])))
    seconds = float(np.mean([r["train_seconds"] for r in group]))
    return Point(steps, seconds, aggregates({algo: matrix}, seed, reps)[algo].iqm)


def time_to(points: list[Point], target: float = TARGET) -> Point | None:
    """The first point whose score reaches ``target``, or None."""
    return next((p for p in points if p.score.estimate >= target), None)


def reached(points: list[Point], target: float = TARGET) -> str:
    """``steps / seconds`` of :func:`time_to`, or ``not reached`` with the best score."""
    p = time_to(points, target)
    if p is None:
        return f"not reached (best {max(q.score.estimate for q in points):.3f})" if points else "no checkpoints"
    return f"{p.timesteps / 1e6:.2f}M steps, {p.seconds:.0f} s"


FAMILIES = (("PPO and RecurrentPPO", ("ppo",)), ("SAC and TQC", ("sac", "tqc")),
            ("CrossQ and imitation", ("crossq", "dagger", "imitation")))
"""The figure's panels: the entries whose names start with one of the prefixes (the last panel takes the rest)."""
REFERENCES = ("lqr", "probe_lqr")
"""The classical designs drawn as horizontal lines, from ``episodes_<plant>.csv`` beside the curves."""
STYLES = [(colour, ("-", "--", ":")[k % 3], ("o", "s", "^", "D")[k % 4]) for k, colour in
          enumerate(("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink"))]
"""An entry's colour, dash and marker, by its place in its panel (seven entries at most are told apart)."""


def family(algo: str) -> int:
    """The panel of entry ``algo`` (an index of :data:`FAMILIES`)."""
    return next((i for i, (_, prefixes) in enumerate(FAMILIES) if algo.startswith(prefixes)), len(FAMILIES) - 1)


def reference_scores(path: Path) -> dict[str, float]:
    """The BNS IQM over episodes and rows of the :data:`REFERENCES` in a comparison's ``episodes.csv`` (none if the
    file is absent)."""
    if not path.exists():
        return {}
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["controller"] in REFERENCES]
    out = {}
    for name in REFERENCES:
        mine = [r for r in rows if r["controller"] == name]
        if mine:
            seeds, conds = sorted({r["episode_seed"] for r in mine}), sorted({int(r["row"]) for r in mine})
            cell = {(r["episode_seed"], int(r["row"])): float(r["bns"]) for r in mine}
            matrix = np.array([[cell[(e, c)] for c in conds] for e in seeds])
            out[name] = aggregates({name: matrix}, 0, 200)[name].iqm.estimate
    return out


def plot(curve: dict[str, list[Point]], path: Path, plant: str, lines: dict[str, float] | None = None) -> None:
    """BNS against steps (left) and seconds (right), one row of panels per family of :data:`FAMILIES`, each entry
    in its own colour, dash and marker, the classical designs ``lines`` (name -> BNS) as grey lines, the legends
    beside the panels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(FAMILIES), 2, figsize=(12, 3.6 * len(FAMILIES)), sharey=True, squeeze=False)
    drawn = [0] * len(FAMILIES)
    for algo, points in curve.items():
        i = family(algo)
        colour, dash, marker = STYLES[drawn[i] % len(STYLES)]
        drawn[i] += 1
        est = [p.score.estimate for p in points]
        low, high = [p.score.low for p in points], [p.score.high for p in points]
        for ax, x in zip(axes[i], ([p.timesteps / 1e6 for p in points], [p.seconds for p in points]), strict=True):
            ax.plot(x, est, color=colour, ls=dash, marker=marker, ms=5, mfc="none", label=algo)
            ax.fill_between(x, low, high, color=colour, alpha=0.15)
    for i, (title, _) in enumerate(FAMILIES):
        for ax, label in zip(axes[i], ("env steps (millions, log scale)", "training wall time (s, 2 CPU cores)"),
                             strict=True):
            ax.axhline(TARGET, color="grey", lw=0.8, ls="--", label=f"BNS {TARGET}")
            for k, (name, score) in enumerate((lines or {}).items()):
                ax.axhline(score, color="black", lw=1.0, ls=("-.", (0, (1, 1)))[k % 2], label=f"{name} (classical)")
            ax.set_xlabel(label)
            ax.grid(alpha=0.3)
        axes[i][0].set_xscale("log")  # the on-policy runs take ten times the steps of the off-policy ones
        axes[i][0].set_ylabel("BNS (IQM over seeds, 95% CI)")
        axes[i][0].set_title(title, loc="left")
        axes[i][1].legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small", frameon=False)
    fig.suptitle(f"Learning curves on the Table 2 rows, plant {plant}")
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def write(rows: list[dict], curve: dict[str, list[Point]], out: Path, plant: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / f"learning_curves_{plant}.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS)
        writer.writeheader()
        writer.writerows({**r, "train_seconds": f"{r['train_seconds']:.1f}", "bns": repr(r["bns"])} for r in rows)
    plot(curve, out / f"learning_curves_{plant}.png", plant, reference_scores(out / f"episodes_{plant}.csv"))


def read_rows(path: Path) -> list[dict]:
    """The rows of a ``learning_curves_<plant>.csv`` that :func:`write` wrote."""
    with open(path, newline="") as f:
        return [{"algo": r["algo"], "run": r["run"], "timesteps": int(r["timesteps"]),
                 "train_seconds": float(r["train_seconds"]), "row": int(r["row"]), "bns": float(r["bns"])}
                for r in csv.DictReader(f)]


def stored_rows(path: Path, runs: dict[str, list[Path]]) -> list[dict]:
    """The rows of an earlier :func:`score_rows` of ``runs``, read from ``path`` (:func:`write`'s CSV; the scores
    depend on the checkpoints, the env and the stored reference episodes alone). ValueError unless they score
    exactly the checkpoints of ``runs`` (each algorithm, run and step at every Table 2 row) at the same seconds of
    training."""
    rows = read_rows(path)
    want = {(algo, run.name, steps, round(seconds, 1), c.row) for algo, run, _, (steps, seconds)
            in checkpoint_points(runs) for c in table2_conditions()}
    have = {(r["algo"], r["run"], r["timesteps"], r["train_seconds"], r["row"]) for r in rows}
    if have != want or len(rows) != len(want):
        missing, extra = sorted(want - have), sorted(have - want)
        raise ValueError(f"{path} does not score the stored runs' checkpoints: {len(missing)} missing (first: "
                         f"{missing[:1]}), {len(extra)} not stored (first: {extra[:1]}); score them again")
    return rows


def stored_and_new(path: Path, runs: dict[str, list[Path]]) -> tuple[list[dict], dict[str, list[Path]]]:
    """The rows ``path`` holds, :func:`stored_rows` of the algorithms of ``runs`` it scores (ValueError unless
    exactly), and the runs of those it does not score at all, to be scored."""
    scored = {r["algo"] for r in read_rows(path)}
    old = {algo: folders for algo, folders in runs.items() if algo in scored}
    return stored_rows(path, old), {algo: folders for algo, folders in runs.items() if algo not in scored}


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from benchmark_runs import RUNS, learned_runs  # the benchmark's run folders

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--plant", default="ideal", help="the plant of the runs (RUNS/<plant>) and of the rollouts")
    p.add_argument("--runs", type=Path, default=RUNS, help="the stored run folders, RUNS/<plant>/<algo>_seed<k>")
    p.add_argument("--episodes", type=int, default=4, help="reference episodes (60 s) per Table 2 row, 1-10")
    add_workers(p)
    p.add_argument("--out", type=Path, default=Path("reports") / "benchmark",
                   help="folder of the CSV and the plot (--out docs/benchmark: the repository's page's)")
    p.add_argument("--from-csv", type=Path, metavar="CSV",
                   help="redraw the figure from a stored learning_curves_<plant>.csv (its plant: --plant) into "
                   "--out, with the classical lines of episodes_<plant>.csv beside it, without rolling out")
    args = p.parse_args(argv)
    if args.from_csv is not None:
        if not args.from_csv.is_file():
            p.error(f"--from-csv: no such file: {args.from_csv}")
        curve = curves(read_rows(args.from_csv))
        args.out.mkdir(parents=True, exist_ok=True)
        figure = args.out / f"learning_curves_{args.plant}.png"
        plot(curve, figure, args.plant, reference_scores(args.from_csv.with_name(f"episodes_{args.plant}.csv")))
        print(f"wrote {figure}")
        return 0
    if not 1 <= args.episodes <= len(references()["seeds"]):
        p.error(f"--episodes must be 1 to {len(references()['seeds'])}, got {args.episodes}")
    runs = learned_runs(args.plant, args.runs)
    if not runs:
        p.error(f"no complete run folders under {args.runs / args.plant}")
    rows = score_rows(args.plant, runs, args.episodes, workers=args.workers)
    curve = curves(rows)
    write(rows, curve, args.out, args.plant)
    for algo, points in curve.items():
        print(f"\n{algo} ({len(runs[algo])} seeds): steps, mean seconds, BNS IQM [95% CI]")
        for q in points:
            print(f"  {q.timesteps:>10,}  {q.seconds:7.1f} s  {q.score}")
        print(f"  to BNS {TARGET}: {reached(points)}")
    print(f"\nwrote {args.out / f'learning_curves_{args.plant}.csv'} and .png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
