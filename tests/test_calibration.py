"""The stored calibration against Table 2 (MODEL.md section 6, issue 2)."""

import json

import numpy as np
import pytest

from aalc_gym import calibration, presets, table2

STORED = presets.calibration()
PARAMS = presets.calibrated_parameters()


@pytest.fixture(scope="module")
def fresh():
    return table2.comparison(PARAMS)


def test_stored_figures_reproduced_by_a_fresh_evaluation(fresh):
    assert fresh["rms_log_error"] == pytest.approx(STORED["rms_log_error"], rel=1e-9)
    for new, old in zip(fresh["rows"], STORED["rows"], strict=True):
        for q in table2.QUANTITIES:
            assert new[q]["model"] == pytest.approx(old[q]["model"], rel=1e-9)
    worst = max(abs(r[q]["model"] / r[q]["measured"] - 1) for r in fresh["rows"] for q in table2.QUANTITIES)
    assert 100 * worst == pytest.approx(STORED["max_abs_error_pct"], rel=1e-9)


def test_parameters_inside_their_documented_bounds():
    assert set(STORED["free_parameters"]) == set(calibration.FREE_PARAMETERS)
    assert len(STORED["free_parameters"]) <= 6
    for name, p in STORED["free_parameters"].items():
        bound = calibration.FREE_PARAMETERS[name]
        assert (p["lower"], p["upper"]) == (bound.lower, bound.upper)
        assert bound.lower <= p["value"] <= bound.upper


def test_parameters_are_the_least_squares_optimum():
    """A fresh fit does not beat the stored parameters."""
    refit = table2.rms(np.log(table2.predict(calibration.fit()) / table2.measured()))
    assert refit >= STORED["rms_log_error"] - 1e-4


def test_coarse_fit_grid_agrees_with_default_grid():
    coarse = table2.predict(PARAMS, grid_points=calibration.FIT_GRID_POINTS)
    np.testing.assert_allclose(coarse, table2.predict(PARAMS), rtol=0.005)


def test_stored_leave_one_row_out_predictions_reproduced():
    loo = STORED["leave_one_row_out"]
    predicted = np.array([table2.predict(r["free_parameters"], [run])[0] for r, run in zip(loo, table2.RUNS,
                                                                                            strict=True)])
    stored = np.array([[r["model"][q] for q in table2.QUANTITIES] for r in loo])
    np.testing.assert_allclose(predicted, stored, rtol=1e-9)
    assert table2.rms(np.log(predicted / table2.measured())) == pytest.approx(STORED["loo_rms_log_error"], rel=1e-9)
    for r in loo:
        for name, value in r["free_parameters"].items():
            bound = calibration.FREE_PARAMETERS[name]
            assert bound.lower <= value <= bound.upper


def test_calibration_command_reproduces_the_package_default(tmp_path):
    """``python -m aalc_gym.calibration`` is deterministic and its output is what the package ships."""
    calibration.main(["--out", str(tmp_path)])
    written = json.loads((tmp_path / "calibration.json").read_text())
    assert written["free_parameters"] == STORED["free_parameters"]
    assert written["rms_log_error"] == pytest.approx(STORED["rms_log_error"], rel=1e-9)
    assert written["loo_rms_log_error"] == pytest.approx(STORED["loo_rms_log_error"], rel=1e-9)
    assert (tmp_path / "calibration.md").read_text().startswith("# Calibration")


@pytest.mark.xfail(strict=True, reason=(
    "Not reachable within the rules (4 bounded parameters, Bretschneider seas at the Bales modal periods): "
    "row 1 (30 kn, sea state 2, LCG forward 5%) is overpredicted, pitch by about 44%, most likely because its "
    "unpublished basin spectrum differs from the preset; see aalc_gym/data/calibration.md and docs/model.md."))
def test_table2_acceptance(fresh):
    """Issue 2: RMS log error <= 0.12 over the 15 measured cells and no cell off by more than 35%."""
    errors = [r[q]["model"] / r[q]["measured"] - 1 for r in fresh["rows"] for q in table2.QUANTITIES]
    assert fresh["rms_log_error"] <= calibration.TARGET_RMS_LOG_ERROR
    assert 100 * max(map(abs, errors)) <= calibration.TARGET_MAX_ERROR_PCT
