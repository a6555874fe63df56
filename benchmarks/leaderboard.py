"""The benchmark page: every entry's bound-normalised score (BNS) with confidence intervals, on each plant.

    python benchmarks/leaderboard.py                         # reports/benchmark/benchmark.md from the stored runs
    python benchmarks/leaderboard.py --out docs              # the repository's docs/benchmark.md, refreshed
    python benchmarks/leaderboard.py --curves docs/benchmark --out docs   # the same, its runs' curves as stored
    python benchmarks/leaderboard.py --plants ideal --sea-time 60 --out /tmp/board   # a quick look
    python benchmarks/leaderboard.py --retrain sac --seeds 0 1 2 --runs runs/board   # train those runs first
                                                             # (5 min each), into --runs, named always

Entries, on every plant: the passive craft, the classical designs of
:func:`agents.controllers.classical.classical_controllers`,
the shipped policies (``ppo``, ``imitation_ppo``), every run folder under ``--runs`` (``RUNS/<plant>/<algo>_seed<k>``,
as ``--retrain`` writes them: ``train.py --algo ALGO --time-budget`` on the plant's training id; one entry per
algorithm, its seeds pooled) and the clairvoyant bound (``--retrain`` trains into the ``--runs`` given: the stored
runs, ``agents/benchmark``, are replaced only if that is named). Each plant is compared six times on the comparison's
held-out episode seeds (:func:`agents.evaluation.comparison.compare`): at the Table 2 conditions; at them with the
sensor noise
at 1, 2 and 4 times its documented figures (the plants' own sensors are exact); at them with a true craft drawn
per episode off the nominal one (``model_error_band`` 0.2: every controller designed on the nominal model,
the bound on the true craft); and at
the held-out conditions (:data:`aalc_gym.envs.HELD_OUT`: 47.5 and 50 kn, sea state 3, the JONSWAP spectrum). The
statistics are those of :mod:`agents.evaluation.stats` (rliable's IQM, optimality gap and stratified bootstrap, seeded).
Every argument is checked before anything runs. Writes, together once every figure is computed (a failure leaves
the earlier files as they were; default ``OUT``: ``reports/benchmark`` in the working folder), ``OUT/benchmark.md``,
``OUT/benchmark/episodes_<plant>.csv`` (every episode, :mod:`agents.evaluation.episodes`;
suffixed as :data:`VARIANTS` for the others) and
``OUT/benchmark/profile_<plant>.png``; for the stored runs, the learning curves of ``benchmarks/learning_curves.py``
(``OUT/benchmark/learning_curves_<plant>.csv`` and ``.png``: every checkpoint scored on the first four episodes of
each Table 2 row; with ``--curves DIR``, read from ``DIR/learning_curves_<plant>.csv`` instead for the entries
it scores, if it scores exactly their runs' checkpoints (the scores depend on them, the env and the stored
reference episodes alone), and the entries it does not hold scored) and in the table the steps and seconds at
which the seeds' IQM first reached BNS 0.9. Below each plant's tables, every entry's gap to the causal
reference per Table 2 row (:func:`reference_table`).
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from aalc_gym.presets import SEA_STATES
from aalc_gym.validation import integer, real
from agents.cli import add_workers, checked
from agents.common import markdown
from agents.common.files import check_output_folder, staged_files
from agents.controllers.clairvoyant import Clairvoyant
from agents.controllers.classical import classical_controllers
from agents.controllers.controller import Controller, Passive, with_env
from agents.controllers.policy import PRETRAINED_DIR, PRETRAINED_IMITATION_PPO_DIR, SB3Policy
from agents.evaluation.comparison import DEFAULT_SEA_TIME_S, MAX_SEA_TIME_S, MIN_SEA_TIME_S, Comparison, compare
from agents.evaluation.episodes import COLUMNS, episode_rows
from agents.evaluation.reports import plant_label
from agents.evaluation.rollouts import Condition, table2_conditions
from agents.evaluation.stats import (
    MAX_REPS,
    aggregates,
    performance_profile,
    probability_of_improvement,
    score_matrices,
)
from agents.runs.config import MAX_TIME_BUDGET_S, TrainConfig, config_path
from agents.runs.run_folder import read_status

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchmark_runs import ALGORITHMS, RUNS, learned_runs  # noqa: E402
from learning_curves import curves, prior, reached, score_rows, spent, stored_and_new  # noqa: E402
from learning_curves import write as write_curves  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BUDGET_S = 300.0
"""Wall time of a training run of ``--retrain``, s."""
LONG_BUDGET_S = 600.0
"""Wall time of a run of an ``ENTRY_long`` entry, s."""
LONG_FACTOR = 3
"""An ``ENTRY_long`` run's cap of steps, in caps of ``ENTRY``'s configuration (its learning-rate schedule
stretches with it)."""
TUNED = ROOT / "agents" / "tuned"
DEFAULT_OUT = Path("reports") / "benchmark"
"""The output folder without ``--out``, in the working folder (``--out docs`` refreshes the repository's page)."""
HELD_IN_ID = "aalc_gym/JeffBTrainHeldIn-v1"
"""The training id without the held-out conditions (:data:`aalc_gym.envs.HELD_OUT`)."""
TRAIN_IDS = {"ideal": "aalc_gym/JeffBTrain-v1", "valve": "aalc_gym/JeffBValveRandom-v1"}
"""The id each plant's runs train on (``--retrain``)."""
DAGGER = {"ideal": ("aalc_gym/JeffBRandom-v1", "probe_lqr"),
          "valve": ("aalc_gym/JeffBValveRandom-v1", "rate_probe_lqr")}
"""Each plant's DAgger stage of ``imitation_ppo``: the id it imitates on and the teacher (on the valve, the rate
probe LQR: the probe MPC labels an episode 12x slower, too slow for the budget)."""
CURVE_EPISODES = 4
"""Reference episodes per Table 2 row that score each checkpoint of the learning curves."""
HELD_OUT_CONDITIONS = [Condition(6, 47.5, 3, "design", *SEA_STATES[3]), Condition(7, 50.0, 3, "overweight",
                                                                                   *SEA_STATES[3])]
MODEL_ERROR_BAND = 0.2
"""The true craft's band in the model-error column (that of the randomised training ids)."""
VARIANTS: dict[str, tuple[str, dict, list[Condition] | None]] = {
    "_noise1": ("BNS at noise x1", {"sensor_noise_scale": 1.0}, None),
    "_noise2": ("BNS at noise x2", {"sensor_noise_scale": 2.0}, None),
    "_noise4": ("BNS at noise x4", {"sensor_noise_scale": 4.0}, None),
    "_model_error": ("BNS with model error", {"model_error_band": MODEL_ERROR_BAND}, None),
    "_heldout": ("Held-out BNS", {"spectrum": "jonswap"}, HELD_OUT_CONDITIONS),
}
"""The comparisons besides the plant's own at the Table 2 conditions: file suffix -> the table's column, the env
arguments added to every entry's, the conditions (None: Table 2's)."""
INFORMATION = {
    "passive": "none",
    "lqr": "craft state",
    "probe_lqr": "craft state, bow wave probe, the sea's spectrum",
    "rate_probe_lqr": "craft state, bow wave probe, the sea's spectrum, last command",
    "probe_lqr_long": "craft state, bow wave probe (15 s), the sea's spectrum",
    "probe_mpc": "craft state, bow wave probe, the sea's spectrum, actuator limits",
    "probe_mpc_long": "craft state, bow wave probe (15 s), the sea's spectrum, actuator limits",
    "probe_lqr_estimated": "craft state, bow wave probe",
    "imitation_ppo (shipped)": "observation (sensors and history); trained from the probe_lqr",
    "clairvoyant": "the episode's future waves (a bound, not a controller)",
}
"""What each entry reads; a learned entry of no name here reads the observation (:func:`information`)."""


def information(name: str, plant: str) -> str:
    """The information column of entry ``name`` on ``plant``."""
    if name in ("dagger", "imitation_ppo"):
        return f"observation (sensors and history); trained from the {DAGGER[plant][1]}"
    return INFORMATION.get(name, "observation (sensors and history)")


def entries(plant: str, runs: Path) -> tuple[list[Controller], dict[str, str], dict[str, list[Path]]]:
    """The controllers of a plant's comparison, the pooling of run names into entries, and each learned entry's
    run folders."""
    shipped = {"ppo (shipped)": [PRETRAINED_DIR], "imitation_ppo (shipped)": [PRETRAINED_IMITATION_PPO_DIR]}
    folders = {**shipped, **learned_runs(plant, runs)}
    learned, pool = [], {}
    for entry, paths in folders.items():
        for path in paths:
            name = entry if len(paths) == 1 else f"{entry}:{path.name}"
            learned.append(SB3Policy.from_run(path, name=name))
            pool[name] = entry
    return [Passive(), *classical_controllers(plant), *learned, Clairvoyant.for_plant(plant)], pool, folders


def budget(paths: list[Path]) -> str:
    """Training steps and seconds of the run folders (mean over the seeds), with those of the runs they started
    from (:func:`learning_curves.spent`), or a note where those are not stored."""
    if not paths:
        return "none"
    steps, seconds = np.mean([spent(p) for p in paths], axis=0)
    wall = f", {seconds:.0f} s" if np.isfinite(seconds) else ""
    untold = any((read_status(p) or {}).get("init_from") and prior(p) is None for p in paths)
    return (f"{steps / 1e6:.2f}M steps{wall}, 2 CPU cores" + cpus(paths)
            + (" (after a policy not stored here)" if untold else ""))


def cpus(paths: list[Path]) -> str:
    """The CPUs the run folders trained on (their ``status.json``'s ``cpu``), with how many runs each: "" if none
    records it (runs before the field)."""
    recorded = [(read_status(p) or {}).get("cpu") for p in paths]
    counts = Counter(c if isinstance(c, str) else "not recorded" for c in recorded)
    if set(counts) == {"not recorded"}:
        return ""
    return " (" + "; ".join(f"{name}: {n}" for name, n in sorted(counts.items())) + ")"


def table(plant: str, rows: list[dict], variants: dict[str, list[dict]], pool: dict[str, str],
          folders: dict[str, list[Path]], to_target: dict[str, str], out: Path, seed: int, reps: int) -> str:
    """The plant's headline table (``variants``: the episode rows of each of :data:`VARIANTS`) and its table of
    the mean BNS per condition; writes the performance profile into ``out``."""
    tasks, matrices = score_matrices(rows, pool)
    stats = aggregates(matrices, seed, reps)
    other = {suffix: aggregates(score_matrices(part, pool)[1], seed, reps) for suffix, part in variants.items()}
    contact: dict[str, list[float]] = {}
    for r in rows:
        contact.setdefault(pool.get(r["controller"], r["controller"]), []).append(float(r["contact_fraction"]))
    head = ["Controller", "Information used", "Training budget", "To BNS 0.9", "Runs", "BNS IQM [95% CI]",
            "Optimality gap", "Worst-row BNS", "P(> probe LQR)", "Contact", *(VARIANTS[s][0] for s in variants)]
    cells = []
    for name, m in matrices.items():
        better = probability_of_improvement(m, matrices["probe_lqr"], seed, reps)
        cells.append([name, information(name, plant), budget(folders.get(name, [])), to_target.get(name, "-"),
                      m.shape[0], stats[name].iqm, stats[name].optimality_gap, f"{m.mean(axis=0).min():.3f}", better,
                      f"{np.mean(contact[name]):.4f}", *(o[name].iqm for o in other.values())])
    lines = markdown.table(head, cells)
    per_row = markdown.table(["Controller", *tasks], [[name, *(f"{v:.3f}" for v in m.mean(axis=0))]
                                                     for name, m in matrices.items()])
    performance_profile(matrices, out / f"profile_{plant}.png", seed=seed, reps=reps)
    return "\n".join(lines) + "\n\nMean BNS per condition:\n\n" + "\n".join(per_row) + "\n"


def reference_table(comp: Comparison, pool: dict[str, str]) -> list[str]:
    """Per Table 2 row the causal reference's quadratic cost (passive = 1) and each entry's gap to it: its
    quadratic cost (the mean over its runs) over the reference's, minus 1; no lines without the references."""
    if not comp.references or any(r is None for r in comp.references):
        return []
    names: dict[str, list[str]] = {}
    for name in comp.controllers:
        names.setdefault(pool.get(name, name), []).append(name)
    cells = [["causal reference (its quadratic cost)", *(f"{r['cost']:.4f}" for r in comp.references)]]
    for entry, runs in names.items():  # the mean of the runs' gaps: that of their mean cost
        cells.append([entry, *(f"{np.mean([comp.gap_to_reference_pct(i, n) for n in runs]):+.1f}%"
                               for i in range(len(comp.conditions)))])
    return markdown.table(["Entry", *(f"row {c.row}" for c in comp.conditions)], cells)


def write_rows(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, COLUMNS)
        writer.writeheader()
        writer.writerows(rows)


def configuration(entry: str) -> Path:
    """The configuration file a learned entry trains (:data:`ALGORITHMS`)."""
    entry = entry.removesuffix("_sbx").removesuffix("_jax").removesuffix("_long")
    if entry.endswith("_tuned"):
        return TUNED / f"{entry.removesuffix('_tuned')}.yaml"
    if entry == "imitation_ppo":
        return ROOT / "agents" / "finetune.yaml"
    return config_path(entry.removesuffix("_heldin"))


def train_arguments(entry: str, plant: str) -> list[str]:
    """``train.py``'s configuration and env id of a learned entry (one of :data:`ALGORITHMS`) on ``plant``."""
    for library in ("sbx", "jax"):
        if entry.endswith(f"_{library}"):
            return [*train_arguments(entry.removesuffix(f"_{library}"), plant), "--library", library]
    if entry.endswith("_long"):
        steps = LONG_FACTOR * TrainConfig.from_yaml(configuration(entry)).total_timesteps
        return [*train_arguments(entry.removesuffix("_long"), plant), "--timesteps", str(steps)]
    if entry.endswith("_tuned") or entry == "imitation_ppo":
        return ["--config", str(configuration(entry)), "--env-id", TRAIN_IDS[plant]]
    if entry.endswith("_heldin"):
        if plant != "ideal":
            raise ValueError(f"{entry} trains on {HELD_IN_ID}, the ideal plant; not on {plant}")
        return ["--algo", entry.removesuffix("_heldin"), "--env-id", HELD_IN_ID]
    return ["--algo", entry, "--env-id", TRAIN_IDS[plant]]


def default_budget(entry: str) -> float:
    """The wall time of a training run of ``entry``, s."""
    return LONG_BUDGET_S if entry.endswith("_long") else BUDGET_S


def retrain(algo: str, plant: str, seeds: list[int], runs: Path, seconds: float) -> None:
    """``train.py`` with the entry's :func:`train_arguments` for each seed, one at a time, into ``runs`` (for
    ``dagger``, ``python -m agents.training.imitation`` alone)."""
    for seed in seeds:
        out, start, left = runs / plant / f"{algo}_seed{seed}", [], seconds
        if algo in ("dagger", "imitation_ppo"):  # DAgger first; PPO from its policy for the rest of the budget
            dagger = (runs / plant / f"dagger_seed{seed}").resolve()
            env_id, teacher = DAGGER[plant]
            print(f"leaderboard: DAgger of the {teacher} on {env_id}, seed {seed} -> {dagger}", flush=True)
            subprocess.run([sys.executable, "-m", "agents.training.imitation", "--env-id", env_id, "--teacher", teacher,
                            "--seed", str(seed), "--out", str(dagger), "--overwrite", "--compare-seconds", "0"],
                           cwd=ROOT, check=True)
            if algo == "dagger":
                continue
            left = seconds - (read_status(dagger) or {})["train_seconds"]
            start = ["--init-from", os.path.relpath(dagger, ROOT) if dagger.is_relative_to(ROOT) else str(dagger)]
        print(f"leaderboard: training {algo} seed {seed} ({' '.join(train_arguments(algo, plant))}) for {left:g} s "
              f"-> {out}", flush=True)
        subprocess.run([sys.executable, str(ROOT / "train.py"), *train_arguments(algo, plant), *start, "--seed",
                        str(seed), "--time-budget", str(left), "--compare-seconds", "0", "--out", str(out),
                        "--overwrite"], cwd=ROOT, check=True)


def arguments(argv: list[str] | None) -> argparse.Namespace:
    """The command's arguments, every one checked (argparse's one-line error) before anything runs."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--plants", nargs="+", default=["ideal", "valve"], choices=sorted(TRAIN_IDS))
    parser.add_argument("--sea-time", default=DEFAULT_SEA_TIME_S, help="sea time per condition, s",
                        type=checked(lambda v: real("--sea-time", v, MIN_SEA_TIME_S, MAX_SEA_TIME_S, unit="s")))
    parser.add_argument("--runs", type=Path, default=argparse.SUPPRESS, help="the stored run folders, "
                        f"RUNS/<plant>/<algo>_seed<k> (default: {RUNS}; with --retrain, to be given)")
    parser.add_argument("--retrain", choices=ALGORITHMS, help="train this algorithm's --seeds first, on each plant, "
                        "into --runs")
    parser.add_argument("--seeds", type=checked(lambda v: integer("--seeds", v, 0, 2**31 - 1)), nargs="+",
                        default=[0, 1, 2], help="training seeds of --retrain")
    parser.add_argument("--budget", default=argparse.SUPPRESS,
                        type=checked(lambda v: real("--budget", v, 0, MAX_TIME_BUDGET_S, low_open=True, unit="s")),
                        help=f"wall time per training run of --retrain, s (default: {BUDGET_S:g}; for an ENTRY_long "
                        f"entry {LONG_BUDGET_S:g})")
    parser.add_argument("--bootstrap-seed", type=checked(lambda v: integer("--bootstrap-seed", v, 0, 2**32 - 1)),
                        default=0)
    parser.add_argument("--reps", type=checked(lambda v: integer("--reps", v, 1, MAX_REPS)), default=2000,
                        help="bootstrap resamples")
    add_workers(parser)
    parser.add_argument("--curves", type=Path, metavar="DIR", help="the learning curves' points from an earlier "
                        "run's DIR/learning_curves_<plant>.csv (--curves docs/benchmark: the page's) instead of "
                        "scoring every checkpoint again (only if they score exactly those entries' checkpoints); "
                        "the entries it does not hold are scored")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="folder of benchmark.md (--out docs: the "
                        "repository's page)")
    args = parser.parse_args(argv)
    args.budget = getattr(args, "budget", None)
    if len(set(args.plants)) != len(args.plants):
        parser.error(f"--plants: each plant once, got {' '.join(args.plants)}")
    if len(set(args.seeds)) != len(args.seeds):
        parser.error(f"--seeds: each seed once, got {' '.join(map(str, args.seeds))}")
    if args.retrain and not hasattr(args, "runs"):
        parser.error(f"--retrain trains into --runs: give the folder (--runs {RUNS.relative_to(ROOT)} replaces the "
                     f"stored runs)")
    args.runs = getattr(args, "runs", RUNS)
    if not args.retrain and not args.runs.is_dir():
        parser.error(f"--runs {args.runs}: no such folder")
    if args.curves and args.retrain:
        parser.error("--curves reads the stored runs' scored checkpoints: not with --retrain, which replaces them")
    try:
        check_output_folder(args.out)
        for plant in args.plants if args.retrain not in (None, "dagger") else []:
            train_arguments(args.retrain, plant)
    except (OSError, ValueError) as err:
        parser.error(f"--retrain: {err}" if isinstance(err, ValueError) and args.retrain else str(err))
    for plant in args.plants if args.curves else []:
        trained = learned_runs(plant, args.runs)
        try:
            if trained:
                stored_and_new(args.curves / f"learning_curves_{plant}.csv", trained)
        except (OSError, ValueError, KeyError) as err:
            parser.error(f"--curves: {err}")
    return args


REFERENCE_NOTE = (
    "Gap to the causal reference (the optimal causal law on the record of every sensor at its documented white "
    "noise, unconstrained and stationary: an analytic cost, not a controller, docs/model.md section 12), per Table "
    "2 row: an entry's quadratic cost (the mean over its runs; passive = 1) over the reference's, minus 1. An entry "
    "that clips its commands pays for clipping too; the reference is not a bound for exact sensors (the clairvoyant "
    "bound is).")
"""The paragraph above each plant's :func:`reference_table`."""


def plant_section(plant: str, args: argparse.Namespace, data: Path) -> list[str]:
    """The page's lines of ``plant``: its comparisons run, their episodes, profile and learning curves written
    into ``data``."""
    controllers, pool, folders = entries(plant, args.runs)
    conditions = table2_conditions()
    comp = compare(controllers, conditions, args.sea_time, progress=True, plant=plant, workers=args.workers)
    rows = episode_rows(comp)
    variants = {suffix: episode_rows(compare(with_env(entries(plant, args.runs)[0], env), where or conditions,
                                             args.sea_time, progress=True, plant=plant, workers=args.workers))
                for suffix, (_, env, where) in VARIANTS.items()}
    for suffix, part in {"": rows, **variants}.items():
        write_rows(part, data / f"episodes_{plant}{suffix}.csv")
    trained = learned_runs(plant, args.runs)
    to_target = {}
    if trained:  # the checkpoints' scores on the first curve episodes of each Table 2 row
        points, new = (stored_and_new(args.curves / f"learning_curves_{plant}.csv", trained) if args.curves
                       else ([], trained))
        if new:
            points += score_rows(plant, new, CURVE_EPISODES, workers=args.workers)
        curve = curves(points, args.bootstrap_seed, args.reps)
        write_curves(points, curve, data, plant)
        to_target = {algo: reached(c) for algo, c in curve.items()}
    section = table(plant, rows, variants, pool, folders, to_target, data, args.bootstrap_seed, args.reps)
    elsewhere = ", ".join(sorted(comp.trained_elsewhere))
    where = f"Trained on another plant (run here in their own observation layout): {elsewhere}." if elsewhere \
        else "Every learned entry was trained on this plant."
    gaps = reference_table(comp, pool)
    lines = [f"## Plant: {plant_label(comp)}", "", where, "", section,
             f"![performance profile](benchmark/profile_{plant}.png)", ""]
    if gaps:
        lines += [REFERENCE_NOTE, "", *gaps, ""]
    if trained:
        lines += [f"![learning curves](benchmark/learning_curves_{plant}.png)", ""]
    print(section, flush=True)
    return lines


def main(argv: list[str] | None = None) -> int:
    args = arguments(argv)
    for plant in args.plants:
        if args.retrain:
            retrain(args.retrain, plant, args.seeds, args.runs, args.budget or default_budget(args.retrain))
    threads = os.environ.get("OPENBLAS_NUM_THREADS")
    text = ["# Benchmark", "", "Made by `" + (f"OPENBLAS_NUM_THREADS={threads} " if threads else "")
            + "python benchmarks/leaderboard.py "
            + " ".join(argv if argv is not None else sys.argv[1:]) + "`" + " (verbatim). "
            f"{args.sea_time:g} s of sea per condition (60 s episodes from the comparison's held-out seeds); BNS: "
            "passive 0, the clairvoyant bound 1, per episode; 95% stratified-bootstrap intervals.", "",
            "Columns: *Training budget* is the mean over a learned entry's runs of its env steps and wall-clock "
            "seconds; *To BNS 0.9* the steps and seconds at which its checkpoints' IQM over seeds first reached 0.9 "
            "(`benchmarks/learning_curves.py`, 4 episodes per row; the shipped policies keep no checkpoints); *Runs* "
            "its training seeds, or for an entry that is not trained the episodes per condition, over which the "
            "intervals resample; *BNS at noise xK* the same episodes with the sensors' noise at K times its "
            "documented figures (the headline's sensors are exact: x0); *BNS with model error* the same waves on a "
            f"true craft drawn per episode (`model_error_band` {MODEL_ERROR_BAND:g}) that every design knows only as "
            "nominal, against the bound on the true craft; *Held-out BNS* the held-out conditions (47.5 kn, sea "
            "state 3, design loading; 50 kn, sea state 3, overweight; in the JONSWAP spectrum): only the `_heldin` "
            f"runs trained without them (on `{HELD_IN_ID}`); the other runs' training ids draw these speeds and sea "
            "states, so for them only the spectrum is new.", "",
            "To add an entry: a learned one is a run folder `agents/benchmark/<plant>/<algo>_seed<k>` (`--retrain "
            "ALGO --seeds K --runs agents/benchmark ...` trains it: `train.py --algo ALGO --time-budget 300` on the "
            "plant's training id, "
            f"{', '.join(f'`{i}` for {p}' for p, i in TRAIN_IDS.items())}), with `ALGO` one of "
            f"{', '.join(ALGORITHMS)} (`ALGO_tuned`: `--config agents/tuned/ALGO.yaml`, the hyperparameters "
            "`python -m agents.training.tune` chose, its command and budget in the file's header; `ALGO_heldin`: on "
            f"`{HELD_IN_ID}`, which leaves the held-out conditions out; `ENTRY_long`: entry `ENTRY` for "
            f"{LONG_BUDGET_S:g} s and {LONG_FACTOR} times its cap of steps; `ENTRY_sbx`: entry `ENTRY` trained by "
            "SBX, in JAX, `--library sbx`; `ENTRY_jax`: entry `ENTRY` compiled end to end on the JAX env, "
            "`--library jax`); a classical design is "
            "one of `agents.controllers.classical.classical_controllers`. Then "
            "rerun the command above (with `--out docs` it refreshes the repository's page; without `--out`, the "
            "page goes to `reports/benchmark/`).", ""]
    with staged_files(args.out) as stage:  # written together once all is computed, else not at all
        data = stage / "benchmark"
        data.mkdir()
        for plant in args.plants:
            text += plant_section(plant, args, data)
        (stage / "benchmark.md").write_text("\n".join(text))
    print(f"wrote {args.out / 'benchmark.md'} and {args.out / 'benchmark'}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
