"""The README's results table: BNS with intervals for the passive craft, the best classical designs, a few
learned entries and the clairvoyant bound, on the ideal actuator and the central vent valve, from the
benchmark's episodes.

    python benchmarks/readme_table.py                        # print it, from docs/benchmark/episodes_*.csv
    python benchmarks/readme_table.py --write README.md      # replace the README's table with it
    python benchmarks/readme_table.py --data reports/benchmark      # after a leaderboard.py run (its default --out)

Reads ``DATA/episodes_ideal.csv`` and ``DATA/episodes_valve.csv`` (``benchmarks/leaderboard.py`` writes them)
and computes what the leaderboard's table prints (:mod:`agents.evaluation.stats`: the interquartile mean over the
Table 2 conditions and runs, its 95% stratified-bootstrap interval, the leaderboard's seed and resamples, the
runs of a learned entry pooled by the name before its ``:``), so the figures are the benchmark page's. Rows: the
passive craft; LQR, the probe LQR and the :data:`BEST_DESIGNS` other classical designs (entries not trained) of
the highest BNS on the ideal actuator, in the benchmark's order; the learned entries of :data:`LEARNED` and the
best learned entry on the ideal actuator; the bound. ``--write`` replaces
the lines between :data:`BEGIN` and :data:`END` of the file. Deterministic.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from agents.evaluation.episodes import read_episodes
from agents.evaluation.stats import DEFAULT_REPS, Interval, aggregates, score_matrices

ROOT = Path(__file__).resolve().parents[1]
PLANTS = {"ideal": "ideal actuator", "valve": "central vent valve"}
"""The table's columns: plant -> heading."""
REFERENCES = ("lqr", "probe_lqr")
"""The classical designs always shown (the README defines them)."""
BEST_DESIGNS = 2
"""How many other classical designs are shown: those of the highest BNS on the ideal actuator."""
LEARNED = ("ppo (shipped)", "ppo", "sac", "tqc_tuned", "imitation_ppo")
"""The learned entries always shown: the shipped policy, the default recipes of PPO and SAC, the best tuned
off-policy entry, the imitation of the probe LQR followed by PPO."""
LABELS = {
    "passive": "passive craft",
    "lqr": "LQR (full state)",
    "probe_lqr": "probe LQR",
    "rate_probe_lqr": "probe LQR, rate-penalised",
    "probe_mpc": "probe MPC",
    "probe_lqr_long": "probe LQR, long predictor",
    "probe_mpc_long": "probe MPC, long predictor, tuned",
    "probe_lqr_estimated": "probe LQR, sea estimated from the probe",
    "ppo (shipped)": "PPO, shipped policy",
    "ppo": "PPO (`agents/ppo.yaml`)",
    "sac": "SAC (`agents/sac.yaml`)",
    "tqc_tuned": "TQC, tuned",
    "imitation_ppo": "probe LQR imitated, then PPO",
    "clairvoyant": "clairvoyant bound",
}
"""How the README names an entry (others by their benchmark name)."""
BEGIN = "<!-- results table: python benchmarks/readme_table.py --write README.md -->"
END = "<!-- end of the results table -->"
BOOTSTRAP_SEED = 0
"""The leaderboard's ``--bootstrap-seed`` default."""


def entry(controller: str) -> str:
    """The benchmark entry of a controller of ``episodes.csv``: a run ``algo:algo_seed<k>`` pools into ``algo``."""
    return controller.split(":", 1)[0]


@dataclass(frozen=True)
class Score:
    """An entry's BNS on one plant, as the leaderboard computes it."""

    iqm: Interval  # the interquartile mean over the conditions and runs, and its 95% interval
    seeds: int  # training seeds, 0 for an entry that was not trained


def plant_scores(rows: list[dict[str, str]], reps: int) -> dict[str, Score]:
    """Each entry's :class:`Score` from the rows of a plant's ``episodes.csv``, in the rows' order."""
    pool = {r["controller"]: entry(r["controller"]) for r in rows}
    _, matrices = score_matrices(rows, pool)
    stats = aggregates(matrices, BOOTSTRAP_SEED, reps)  # all entries in the leaderboard's order: the same draws
    seeds: dict[str, set[str]] = {}
    for r in rows:
        if r["training_seed"] != "":
            seeds.setdefault(pool[r["controller"]], set()).add(r["controller"])
    return {name: Score(stats[name].iqm, len(seeds.get(name, ()))) for name in matrices}


def table(data: Path, reps: int = DEFAULT_REPS) -> str:
    """The README's table (Markdown, with its caption line) from the episodes under ``data``."""
    rows = {plant: read_episodes(data / f"episodes_{plant}.csv") for plant in PLANTS}
    scores = {plant: plant_scores(part, reps) for plant, part in rows.items()}
    ideal = scores["ideal"]
    designs = [n for n, s in ideal.items() if not s.seeds and n not in ("passive", "clairvoyant", *REFERENCES)]
    best_designs = sorted(designs, key=lambda n: -ideal[n].iqm.estimate)[:BEST_DESIGNS]
    classical = [n for n in ideal if n in REFERENCES or n in best_designs]
    best = max((n for n, s in ideal.items() if s.seeds), key=lambda n: ideal[n].iqm.estimate)
    names = ["passive", *classical, *[n for n in LEARNED if n in ideal], *([best] if best not in LEARNED else []),
             "clairvoyant"]
    lines = ["| entry | seeds | " + " | ".join(PLANTS.values()) + " |", "|---|---|" + "---|" * len(PLANTS)]
    for n in names:
        seeds = "/".join(sorted({str(scores[p][n].seeds or "-") for p in PLANTS if n in scores[p]}))
        cells = [str(scores[p][n].iqm) if n in scores[p] else "-" for p in PLANTS]
        lines.append(f"| {LABELS.get(n, n)} | {seeds} | " + " | ".join(cells) + " |")
    episodes = sorted({len({r["episode_seed"] for r in part}) for part in rows.values()})
    caption = (f"BNS: IQM over the Table 2 conditions and runs [95% stratified-bootstrap interval]; "
               f"{'/'.join(map(str, episodes))} episodes of 60 s per condition; `python benchmarks/readme_table.py` "
               f"on the [benchmark](docs/benchmark.md)'s episodes:")
    return caption + "\n\n" + "\n".join(lines) + "\n"


def replace(text: str, block: str) -> str:
    """``text`` with the lines between its :data:`BEGIN` and :data:`END` lines replaced by ``block``."""
    lines = text.splitlines(keepends=True)
    marks = [i for i, line in enumerate(lines) if line.strip() in (BEGIN, END)]
    if len(marks) != 2 or lines[marks[0]].strip() != BEGIN:
        raise ValueError(f"expected one line {BEGIN!r} and, after it, one line {END!r}")
    return "".join(lines[: marks[0] + 1]) + block + "".join(lines[marks[1]:])


def current(text: str) -> str:
    """The block between the :data:`BEGIN` and :data:`END` lines of ``text``."""
    lines = text.splitlines(keepends=True)
    marks = [i for i, line in enumerate(lines) if line.strip() in (BEGIN, END)]
    if len(marks) != 2:
        raise ValueError(f"expected one line {BEGIN!r} and one line {END!r}")
    return "".join(lines[marks[0] + 1: marks[1]])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--data", type=Path, default=ROOT / "docs" / "benchmark",
                   help="folder of episodes_ideal.csv and episodes_valve.csv")
    p.add_argument("--reps", type=int, default=DEFAULT_REPS, help="bootstrap resamples (the leaderboard's)")
    p.add_argument("--write", type=Path, metavar="MARKDOWN", help="replace the table of this file")
    args = p.parse_args(argv)
    try:
        block = table(args.data, args.reps)
        if args.write is not None:
            args.write.write_text(replace(args.write.read_text(encoding="utf-8"), block), encoding="utf-8")
            print(f"wrote the results table of {args.write}")
        else:
            print(block, end="")
    except (OSError, ValueError) as err:
        p.error(str(err))
    return 0


if __name__ == "__main__":
    sys.exit(main())
