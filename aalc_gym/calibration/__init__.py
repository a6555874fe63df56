"""Calibration of the passive model's free parameters against the paper's Table 2, held to the paper's
statements about the craft (docs/model.md sections 7 and 9).

``python -m aalc_gym.calibration --out DIR`` fits the free parameters to the 15 measured cells of Table 2
(significant heave, pitch and bow acceleration of five runs) by bounded least squares on log(model/measured),
with the facts of :mod:`aalc_gym.facts` as penalty residuals, from a few deterministic starting points; it
predicts each run from a fit to the other four (leave-one-row-out) and maps the trade-off between Table 2 and
the facts. It writes ``DIR/calibration.json`` and the report ``DIR/calibration.md`` (``--out aalc_gym/data``
regenerates the package default read by :mod:`aalc_gym.presets`).

The fit runs on a coarse spectral grid (:data:`FIT_GRID_POINTS`); every reported figure is evaluated on the
default grid, and the largest difference between the two at the optimum is reported.
"""

from __future__ import annotations

import numpy as np

from .. import facts
from ..responses import spectral_grid
from ..table2 import QUANTITIES, RUNS, comparison, measured, predict, rms
from .fit import (
    FACT_MARGIN,
    FACT_WEIGHT,
    FIT_GRID_POINTS,
    FREE_PARAMETERS,
    STARTS,
    TARGET_RMS_LOG_ERROR,
    TARGET_ROWS_2_5_ERROR_PCT,
    Bound,
    fit,
    leave_one_row_out,
    scorecard,
    trade_off,
)
from .row1 import row1_diagnostics


def calibrate() -> dict:
    """Fit, evaluate, cross-validate and map the trade-off: the content of calibration.json."""
    params = fit()
    table = comparison(params)
    model = predict(params)
    errors_pct = 100 * (model / measured() - 1)
    grid_difference_pct = 100 * np.abs(predict(params, grid_points=FIT_GRID_POINTS) / model - 1).max()
    loo = leave_one_row_out()
    loo_model = np.array([[r["model"][q] for q in QUANTITIES] for r in loo])
    max_error_pct = float(np.abs(errors_pct).max())
    rows_2_5_pct = float(np.abs(errors_pct[1:]).max())
    card = scorecard(params)
    diagnostics = row1_diagnostics(params)
    others = RUNS[1:]  # the fit that leaves row 1 out, judged on the rows it was fitted to
    diagnostics["rms_log_error_rows_2_5_without_row1"] = rms(
        np.log(predict(loo[0]["free_parameters"], others) / measured(others)))
    return {
        "free_parameters": {
            name: {"value": params[name], "lower": b.lower, "upper": b.upper} for name, b in FREE_PARAMETERS.items()
        },
        "rms_log_error": table["rms_log_error"],
        "max_abs_error_pct": max_error_pct,
        "max_abs_error_rows_2_5_pct": rows_2_5_pct,
        "loo_rms_log_error": rms(np.log(loo_model / measured())),
        "facts_held": sum(f.passed for f in card),
        "facts": facts.to_json(card),
        "target": {
            "rms_log_error": TARGET_RMS_LOG_ERROR,
            "max_abs_error_rows_2_5_pct": TARGET_ROWS_2_5_ERROR_PCT,
            "every_fact": True,
            "met": bool(table["rms_log_error"] <= TARGET_RMS_LOG_ERROR and rows_2_5_pct <= TARGET_ROWS_2_5_ERROR_PCT
                        and all(f.passed for f in card)),
        },
        "rows": table["rows"],
        "leave_one_row_out": loo,
        "trade_off": trade_off(),
        "fit": {
            "method": "scipy.optimize.least_squares (trf, bounded) on log(model/measured), 15 cells, with each fact "
                      f"check's miss (band widths, {FACT_MARGIN:g} of the width inside two-sided bands) weighted "
                      f"{FACT_WEIGHT:g}",
            "starts_fraction_of_bounds": [list(s) for s in STARTS],
            "fit_grid_points": FIT_GRID_POINTS,
            "report_grid_points": len(spectral_grid(RUNS[0].sea(params["tp_scale"]))),
            "max_grid_difference_pct": float(grid_difference_pct),
            "seas": [{"row": r.row, "spectrum": r.sea(params["tp_scale"]).spectrum, "hs_m": r.hs_m,
                      "tp_s": r.sea(params["tp_scale"]).tp_s} for r in RUNS],
        },
        "row1_diagnostics": diagnostics,
    }


__all__ = ["FREE_PARAMETERS", "TARGET_RMS_LOG_ERROR", "TARGET_ROWS_2_5_ERROR_PCT", "Bound", "calibrate", "fit",
           "leave_one_row_out", "row1_diagnostics", "trade_off"]
