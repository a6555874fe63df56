"""The stored calibration against Table 2, held to the paper's facts (docs/model.md section 7)."""

import json
from pathlib import Path

import numpy as np
import pytest

from aalc_gym import calibration, presets, table2
from aalc_gym.calibration import cli
from tests.references import assert_within_last_digit

STORED = presets.calibration()
PARAMS = presets.calibrated_parameters()


@pytest.fixture(scope="module")
def fresh():
    return table2.comparison(PARAMS)


def test_stored_figures_reproduced_by_a_fresh_evaluation(fresh):
    """The stored parameters through float64 arithmetic: 1e-9 relative allows for another machine's last bits
    (about 1e-13 here) and for nothing else."""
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
        assert bound.reason


def test_bounds_are_the_physical_ones():
    """k_yy/L within the paper's 3 rad/s and 2 s, the bow within the hard structure, and the Tp rule keeping
    every sea state's modal period inside Bales's 5-95% range."""
    b = calibration.FREE_PARAMETERS
    assert (b["radius_of_gyration_ratio"].lower, b["radius_of_gyration_ratio"].upper) == (0.24, 0.30)
    assert b["bow_x_m"].upper <= 13.2
    for n, (lo, hi) in presets.BALES_MODAL_PERIOD_RANGES_S.items():
        tp = presets.BALES_MODAL_PERIODS_S[n]
        assert lo <= b["tp_scale"].lower * tp and b["tp_scale"].upper * tp <= hi


def test_sea_state_presets_use_the_calibrated_tp_rule():
    for n, (hs, tp) in presets.SEA_STATES.items():
        assert tp == pytest.approx(PARAMS["tp_scale"] * presets.BALES_MODAL_PERIODS_S[n], rel=1e-12)
        assert presets.sea_state(n).tp_s == tp and presets.sea_state(n).hs_m == hs


def test_parameters_are_the_penalised_least_squares_optimum():
    """A fresh fit (facts enforced) reproduces the stored parameters."""
    refit = calibration.fit()
    for name, value in refit.items():
        assert value == pytest.approx(PARAMS[name], rel=1e-3)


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
    """``python -m aalc_gym.calibration --out DIR`` writes what the package ships. The fit rounds its parameters
    to 6 significant digits, so another machine's last bits may flip the sixth digit; a flip of every parameter
    of the fits changes the errors by less than 4e-5 relative, hence 1e-4."""
    cli.main(["--out", str(tmp_path)])
    written = json.loads((tmp_path / "calibration.json").read_text())
    assert written["free_parameters"].keys() == STORED["free_parameters"].keys()
    for name, p in written["free_parameters"].items():
        stored = STORED["free_parameters"][name]
        assert (p["lower"], p["upper"]) == (stored["lower"], stored["upper"])
        assert_within_last_digit(p["value"], stored["value"], digits=6)
    assert written["rms_log_error"] == pytest.approx(STORED["rms_log_error"], rel=1e-4)
    assert written["loo_rms_log_error"] == pytest.approx(STORED["loo_rms_log_error"], rel=1e-4)
    assert (tmp_path / "calibration.md").read_text().startswith("# Calibration")


def test_a_refit_may_differ_from_the_stored_value_in_its_sixth_digit_only():
    assert_within_last_digit(0.256994, 0.256993, digits=6)
    assert_within_last_digit(13.2001, 13.2, digits=6)
    for value in (0.256995, 0.256991, 13.2002):
        with pytest.raises(AssertionError):
            assert_within_last_digit(value, 0.256993 if value < 1 else 13.2, digits=6)


def test_default_output_is_a_relative_reports_folder(tmp_path, monkeypatch):
    """Without --out the command writes under ./reports/calibration, never into the installed package (the fit
    itself is replaced by the stored result: this checks where the files go)."""
    package_data = Path(presets.__file__).parent / "data" / "calibration.json"
    before = package_data.read_bytes()
    monkeypatch.setattr(cli, "calibrate", lambda: STORED)
    monkeypatch.chdir(tmp_path)
    cli.main([])
    written = tmp_path / "reports" / "calibration"
    assert json.loads((written / "calibration.json").read_text()) == STORED
    assert (written / "calibration.md").read_text().startswith("# Calibration")
    assert package_data.read_bytes() == before


def test_table2_accuracy_with_every_fact(fresh):
    """RMS log error <= 0.12 over the 15 measured cells, every cell of rows 2-5 within 15%, every fact held."""
    errors = np.array([[r[q]["model"] / r[q]["measured"] - 1 for q in table2.QUANTITIES] for r in fresh["rows"]])
    assert fresh["rms_log_error"] <= calibration.TARGET_RMS_LOG_ERROR
    assert 100 * np.abs(errors[1:]).max() <= calibration.TARGET_ROWS_2_5_ERROR_PCT
    assert all(f.passed for f in calibration.scorecard(PARAMS))
    assert STORED["target"]["met"]


def test_trade_off_map_shows_table2_alone_breaks_facts():
    """The Table 2-only fit is more accurate but breaks facts; the shipped point is on the map."""
    alone, *enforced = STORED["trade_off"]
    assert alone["fact_margin"] is None and alone["facts_held"] < 7
    assert alone["rms_log_error"] < STORED["rms_log_error"]
    shipped = [r for r in enforced if r["fact_margin"] == calibration.FACT_MARGIN]
    assert shipped and shipped[0]["rms_log_error"] == pytest.approx(STORED["rms_log_error"], rel=1e-6)
