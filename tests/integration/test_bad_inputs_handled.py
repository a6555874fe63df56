"""Bad input that is handled rather than refused, or whose refusal must also leave what was there: the leaderboard's
files after a failure, a run folder named as its own source, a study refused at its cap, a write cut by a signal,
names that are not Markdown, the statistics' memory on a large file, and comparisons at the shortest sea time.
The refusals themselves are cases of ``test_bad_inputs.py`` (docs/bad-inputs.md)."""

from __future__ import annotations

import csv
import math
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.scripts import benchmark_script

ROOT = Path(__file__).resolve().parents[2]
PRETRAINED = ROOT / "agents" / "pretrained"


def leaderboard():
    return benchmark_script("leaderboard")


def contents(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_a_leaderboard_failure_after_scoring_leaves_the_earlier_page_and_files(tmp_path, monkeypatch):
    """Every file of the page is staged and replaced together once all is computed: a failure after a plant's
    episodes were written (into the stage) changes none of the earlier files and leaves no stage behind."""
    board = leaderboard()
    out, runs = tmp_path / "board", tmp_path / "runs"
    (out / "benchmark").mkdir(parents=True)
    runs.mkdir()
    (out / "benchmark.md").write_text("the earlier page")
    (out / "benchmark" / "episodes_ideal.csv").write_text("the earlier episodes")
    before = contents(out)

    def scored_then_failed(plant, args, data):
        (data / f"episodes_{plant}.csv").write_text("new episodes")
        raise RuntimeError("failed after scoring")

    monkeypatch.setattr(board, "plant_section", scored_then_failed)
    with pytest.raises(RuntimeError, match="after scoring"):
        board.main(["--plants", "ideal", "--runs", str(runs), "--out", str(out)])
    assert contents(out) == before
    assert sorted(p.name for p in out.iterdir()) == ["benchmark", "benchmark.md"]


def test_the_leaderboard_writes_to_reports_by_default_and_retrains_only_into_a_runs_given(tmp_path):
    board = leaderboard()
    args = board.arguments(["--plants", "ideal"])
    assert args.out == Path("reports") / "benchmark" and args.runs == board.RUNS
    args = board.arguments(["--retrain", "sac", "--runs", str(tmp_path / "new"), "--out", str(tmp_path / "o")])
    assert args.runs == tmp_path / "new" and not (tmp_path / "new").exists()  # checked, nothing written yet


def test_init_from_its_own_out_leaves_the_source_whole(tmp_path, capsys):
    import train

    source = tmp_path / "source"
    shutil.copytree(PRETRAINED, source)
    before = contents(source)
    for out in (source, source / "sub", tmp_path):
        with pytest.raises(SystemExit) as raised:
            train.main(["--init-from", str(source), "--out", str(out), "--overwrite", "--timesteps", "8",
                        "--compare-seconds", "0"])
        assert raised.value.code == 2 and "--init-from" in capsys.readouterr().err.strip().splitlines()[-1]
        assert contents(source) == before


@pytest.mark.parametrize(("timesteps", "names"), [("1e10", "--timesteps"), (str(10**10), "checkpoint_freq_steps")])
def test_a_study_refused_at_its_cap_of_steps_makes_no_out(tmp_path, timesteps, names, capsys):
    from agents.training import tune

    with pytest.raises(SystemExit) as raised:
        tune.main(["--timesteps", timesteps, "--trials", "2", "--out", str(tmp_path / "study")])
    assert raised.value.code == 2 and names in capsys.readouterr().err.strip().splitlines()[-1]
    assert not (tmp_path / "study").exists()


def test_a_sweep_refused_by_its_grid_starts_no_ray(tmp_path, monkeypatch, capsys):
    """The grid's every point is checked before the sweep: with Ray unimportable the refusal is still the grid's
    own message, not the missing extra's."""
    import train

    monkeypatch.setitem(sys.modules, "ray", None)  # importing it would raise
    for grid, names in [("learning_rate=[0.001, -1]", "learning_rate must be in"), ("env_kwargs.nosuch=[1]", "nosuch")]:
        with pytest.raises(SystemExit) as raised:
            train.main(["--seeds", "0", "1", "--grid", grid, "--out", str(tmp_path / "sweep"), "--timesteps", "8"])
        assert raised.value.code == 2
        assert names in capsys.readouterr().err.strip().splitlines()[-1]
    assert not (tmp_path / "sweep").exists()


STAGED_THEN_TERMINATED = """
import os, signal, sys
from agents.common.files import staged_files
with staged_files(sys.argv[1]) as stage:
    (stage / "comparison.md").write_text("half of a new set")
    os.kill(os.getpid(), signal.SIGTERM)
"""


def test_a_write_cut_by_sigterm_leaves_the_earlier_set_and_the_next_write_removes_its_stage(tmp_path):
    from agents.common.files import staged_files

    out = tmp_path / "out"
    out.mkdir()
    (out / "comparison.md").write_text("the earlier set")
    done = subprocess.run([sys.executable, "-c", STAGED_THEN_TERMINATED, str(out)], cwd=ROOT, timeout=60,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert done.returncode == -signal.SIGTERM
    left = [p.name for p in out.iterdir() if p.name != "comparison.md"]
    assert len(left) == 1 and re.fullmatch(r"\.\.staged\.\d+\..+\.tmp", left[0]), left
    assert (out / "comparison.md").read_text() == "the earlier set"
    with staged_files(out) as stage:
        (stage / "comparison.md").write_text("the next set")
    assert [p.name for p in out.iterdir()] == ["comparison.md"]
    assert (out / "comparison.md").read_text() == "the next set"


def cells(line: str) -> list[str]:
    """The cells of a Markdown table row (a ``\\|`` is part of a cell)."""
    return re.split(r"(?<!\\)\|", line.strip())[1:-1]


@pytest.mark.parametrize("name", ["a|b", "line\nbreak", "tab\there|and\r\nmore\\|"])
def test_run_names_that_are_not_markdown_keep_one_row_and_every_column(name):
    from agents.common import markdown

    lines = markdown.table(["Controller", "Cost"], [[name, 1.0], ["passive", 1.0]])
    assert len(lines) == 4
    assert all(len(cells(line)) == 2 for line in lines), lines


def test_a_comparison_at_the_shortest_sea_time_names_a_run_as_its_folder_and_leaves_no_nan(tmp_path):
    """At the shortest sea time (1 s: 20 steps of 0.05 s) a policy whose folder is named with a ``|`` and a line
    break: comparison.md keeps one row per entry with every column, comparison.csv holds its name as written, every
    figure is finite and a % change from a passive figure of 0 is an empty cell (JSON's null)."""
    from agents.controllers.controller import Passive
    from agents.controllers.policy import SB3Policy
    from agents.evaluation.comparison import MIN_SEA_TIME_S, compare
    from agents.evaluation.reports import write_outputs
    from agents.evaluation.rollouts import table2_conditions

    name = "ppo|seed\n0"
    shutil.copytree(PRETRAINED, tmp_path / name)
    comp = compare([Passive(), SB3Policy.from_run(tmp_path / name, name=name)], table2_conditions()[:1],
                   MIN_SEA_TIME_S)
    assert comp.seeds and comp.episode_s == MIN_SEA_TIME_S
    write_outputs(comp, tmp_path / "out")
    table = [line for line in (tmp_path / "out" / "comparison.md").read_text().splitlines() if line.startswith("|")]
    assert len(table) == 2 + 3 and len({len(cells(line)) for line in table}) == 1, table  # + the causal reference
    with open(tmp_path / "out" / "comparison.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["controller"] for r in rows] == ["causal_reference", "passive", name]
    for r in rows[1:]:  # the reference's row holds its quadratic cost alone
        for key, value in r.items():
            if key.endswith("_change_pct") and value == "":
                assert key in ("contact_fraction_change_pct", "rms_command_change_pct")  # passive's is 0
            elif key not in ("controller", "condition", "best_of"):
                assert math.isfinite(float(value)), (key, value)


def test_statistics_read_a_file_a_row_at_a_time(tmp_path):
    """A file at the byte bound is not held as rows: 150 000 rows of one controller are refused at the run bound
    with far less memory than the rows would take (the cases of test_bad_inputs.py bound it at 200 MB)."""
    from agents.evaluation import stats
    from agents.evaluation.episodes import COLUMNS, iter_episodes

    path = tmp_path / "episodes.csv"
    row = {**dict.fromkeys(COLUMNS, "1"), "controller": "probe_lqr", "training_seed": "", "bns": "0.5"}
    with path.open("w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for i in range(stats.MAX_RUNS + 1):
            f.write(",".join(str(i) if c == "episode_seed" else row[c] for c in COLUMNS) + "\n")
    rows = iter_episodes(path)
    assert next(rows)["episode_seed"] == "0"  # a generator: the rest not yet read
    with pytest.raises(ValueError, match=f"more than {stats.MAX_RUNS} runs"):
        stats.score_matrices(iter_episodes(path))
    tasks, matrices = stats.score_matrices(list(iter_episodes(path))[: stats.MAX_RUNS])
    assert matrices["probe_lqr"].shape == (stats.MAX_RUNS, 1) and np.all(matrices["probe_lqr"] == 0.5)
