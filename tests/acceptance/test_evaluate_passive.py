"""``python evaluate.py passive``: the Table 2 report and its figures."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from aalc_gym import presets

ROOT = Path(__file__).resolve().parents[2]
CELL_KEYS = {"measured", "paper", "model"}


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


def test_docs_results_is_the_current_output(report):
    """docs/results.md holds this command's table2.md and facts.md verbatim (below their titles)."""
    out, _ = report
    results = (ROOT / "docs" / "results.md").read_text()
    for name in ("table2.md", "facts.md"):
        body = (out / name).read_text().split("\n", 2)[2]
        assert body in results, f"docs/results.md is stale: rerun python evaluate.py passive and paste {name}"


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
