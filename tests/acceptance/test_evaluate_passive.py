"""``python evaluate.py passive``: the Table 2 report and its figures."""

import argparse
import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest

from aalc_gym import presets
from tests.references import NUDGE, assert_printout_matches

ROOT = Path(__file__).resolve().parents[2]
CELL_KEYS = {"measured", "paper", "model"}
REPORTS = ("table2.md", "facts.md")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("passive")
    run = subprocess.run([sys.executable, "evaluate.py", "passive", "--out", str(out)], cwd=ROOT,
                         capture_output=True, text=True, check=True)
    return out, run.stdout


def test_table2_json_schema(report):
    out, _ = report
    data = json.loads((out / "table2.json").read_text())
    assert set(data) == {"rows", "rms_log_error", "loo_rms_log_error", "free_parameters"}
    assert [r["row"] for r in data["rows"]] == [1, 2, 3, 4, 5]
    for r in data["rows"]:
        assert set(r) == {"row", "speed_kn", "sea_state", "condition", "hs_m", "heave_m", "pitch_deg", "bow_accel_g"}
        for q in ("heave_m", "pitch_deg", "bow_accel_g"):
            assert set(r[q]) == CELL_KEYS
    for p in data["free_parameters"].values():
        assert set(p) == {"value", "lower", "upper"}
    assert data["loo_rms_log_error"] == presets.calibration()["loo_rms_log_error"]


def test_prints_the_table_and_writes_the_figures(report):
    out, stdout = report
    assert "| 1 | 30 | 2 | lcg_fwd_5pct |" in stdout and "RMS log error" in stdout
    assert (out / "table2.md").read_text() in stdout
    for name in ("fig03_h33.png", "fig04_05_impulse_responses.png", "fig08_09_wave_frfs.png",
                 "fig10_magnification.png", "fig11_13_spectra.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_facts_json_and_md(report):
    out, stdout = report
    data = json.loads((out / "facts.json").read_text())
    assert [f["fact"] for f in data["facts"]] == ["F1", "F2", "F3", "F4", "F5", "F6", "F7"]
    assert data["held"] == data["total"] == 7
    for f in data["facts"]:
        assert f["passed"] and f["checks"]
        for c in f["checks"]:
            assert c["passed"] and (c["lower"] is None or c["value"] >= c["lower"])
            assert c["upper"] is None or c["value"] <= c["upper"]
    assert (out / "facts.md").read_text() in stdout
    assert "7 of 7 facts hold" in stdout


def test_table2_accuracy_in_the_report(report):
    out, _ = report
    data = json.loads((out / "table2.json").read_text())
    assert data["rms_log_error"] <= 0.12
    for r in data["rows"][1:]:
        for q in ("heave_m", "pitch_deg", "bow_accel_g"):
            assert abs(r[q]["model"] / r[q]["measured"] - 1) <= 0.15
    assert len(data["free_parameters"]) <= 6
    assert all(p["lower"] <= p["value"] <= p["upper"] for p in data["free_parameters"].values())


def nudged_report(out: Path, factor: float) -> dict[str, str]:
    """``evaluate.py passive``'s table2.md and facts.md made in this process from its computed figures (the
    model's Table 2 predictions, their RMS log error, the facts' values) times ``factor``, without figures."""
    from aalc_gym import facts, plots, table2
    from agents.cli import evaluate

    predict, rms, scorecard = table2.predict, table2.rms, facts.scorecard

    def nudged_scorecard(*args):
        return [dataclasses.replace(f, checks=tuple(dataclasses.replace(c, value=c.value * factor) for c in f.checks))
                for f in scorecard(*args)]

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(table2, "predict", lambda *args, **kwargs: predict(*args, **kwargs) * factor)
        patch.setattr(table2, "rms", lambda log_errors: rms(log_errors) * factor)
        patch.setattr(facts, "scorecard", nudged_scorecard)
        patch.setattr(plots, "write_all", lambda out: [])
        evaluate.run_passive(argparse.Namespace(out=out))
    return {name: (out / name).read_text() for name in REPORTS}


def below_title(text: str) -> str:
    return text.split("\n", 2)[2]


def test_docs_results_is_the_current_output(report, tmp_path):
    """docs/results.md holds this command's table2.md and facts.md (below their titles) as the machine that
    made it printed them: a number differs only where a last-bit difference flips its rounding."""
    out, _ = report
    nudged = [nudged_report(tmp_path / f"x{factor}", factor) for factor in (1 - NUDGE, 1 + NUDGE)]
    results = (ROOT / "docs" / "results.md").read_text().splitlines(keepends=True)
    for name in REPORTS:
        body = below_title((out / name).read_text())
        lines = body.splitlines(keepends=True)
        stale = f"docs/results.md is stale: rerun python evaluate.py passive and paste {name}"
        assert lines[0] in results, stale
        start = results.index(lines[0])
        recorded = "".join(results[start : start + len(lines)])
        assert_printout_matches(recorded, body, tuple(below_title(n[name]) for n in nudged), stale)


def test_a_printout_may_differ_only_where_a_last_bit_flips_it():
    printed, low, high = "| 0.53 | 2.825 rad/s | +14.9 | pass |", "| 0.53 | 2.825 rad/s | +14.8 | pass |", \
        "| 0.53 | 2.825 rad/s | +14.9 | pass |"
    assert_printout_matches(printed, printed, (low, high))
    assert_printout_matches("| 0.53 | 2.825 rad/s | +14.8 | pass |", printed, (low, high))  # at a boundary
    for stale in ("| 0.54 | 2.825 rad/s | +14.9 | pass |", "| 0.53 | 2.825 rad/s | +14.9 | FAIL |",
                  "| 0.53 | 2.825 rad/s | +14.9 | pass | 7 |"):
        with pytest.raises(AssertionError):
            assert_printout_matches(stale, printed, (low, high))


@pytest.mark.parametrize(("args", "options"), [
    (["evaluate.py", "--help"], ["passive", "compare"]),
    (["evaluate.py", "passive", "--help"], ["--out"]),
    (["evaluate.py", "compare", "--help"], ["--run", "--trust-pickle", "--condition", "--sea-time", "--out"]),
    (["train.py", "--help"], ["--config", "--timesteps", "--seed", "--env-id", "--n-envs", "--out", "--overwrite",
                              "--resume", "--compare-seconds", "--no-progress", "--tensorboard"]),
])
def test_help_everywhere(args, options):
    """Each command's help names the command and documents each of its options."""
    run = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True, check=True)
    prog = " ".join(a for a in args if a != "--help")
    assert run.stdout.startswith(f"usage: {prog}")
    body = run.stdout.split("\n\n", 1)[1]  # after the usage block
    for option in options:
        assert option in body, option
