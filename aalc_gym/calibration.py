"""Calibration of the passive model's free parameters against the paper's Table 2 (MODEL.md section 6).

``python -m aalc_gym.calibration [--out DIR]`` fits the free parameters to the 15 measured cells of Table 2
(significant heave, pitch and bow acceleration of five runs) by bounded least squares on log(model/measured),
from a few deterministic starting points, then predicts each run from a fit to the other four
(leave-one-row-out). It writes ``DIR/calibration.json`` (by default into the package data, where it is the
package default read by :mod:`aalc_gym.presets`) and the report ``DIR/calibration.md``.

The fit runs on a coarse spectral grid (:data:`FIT_GRID_POINTS`); every reported figure is evaluated on the
default grid, and the largest difference between the two at the optimum is reported.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from .craft import with_condition
from .presets import SEA_STATES, apply_parameters
from .responses import PassiveModel, spectral_grid
from .table2 import QUANTITIES, RUNS, comparison, markdown, measured, predict, rms
from .waves import Sea


@dataclass(frozen=True)
class Bound:
    """Physical range of one free parameter and the reason for it."""

    lower: float
    upper: float
    reason: str


FREE_PARAMETERS = {
    # k_yy / L: a uniform platform gives 0.29; an ACV's mass (engines, fans, deck cargo) is concentrated
    # amidships, so less (MODEL.md section 3).
    "radius_of_gyration_ratio": Bound(0.20, 0.32, "uniform platform 0.29 L; ACV mass concentrated amidships"),
    # Bow point forward of the design LCG, m: the forward end of the hard structure's underside, about L/2.
    "bow_x_m": Bound(11.0, 14.0, "forward end of the hard structure's underside, about L/2 = 12.2 m"),
    # a: skirt leakage and wave pumping can only remove excitation (attenuation, no amplification).
    "high_frequency_gain": Bound(0.0, 1.0, "attenuation only: leakage and pumping remove excitation"),
    # omega_c, rad/s: cushion and skirt filling time constants of 0.1-1 s; a corner at or above 1 rad/s keeps
    # the long-wave contouring limit G(omega_e) -> 1 below the band of encounter frequencies.
    "corner_frequency_rad_s": Bound(1.0, 10.0, "cushion/skirt filling times 0.1-1 s; keeps G -> 1 for long waves"),
}

TARGET_RMS_LOG_ERROR = 0.12
"""Issue 2's acceptance: RMS of log(model/measured) over the 15 cells at most this."""

TARGET_MAX_ERROR_PCT = 35.0
"""Issue 2's acceptance: no cell off by more than this percentage."""

STARTS = ((0.5, 0.5, 0.5, 0.5), (0.25, 0.25, 0.25, 0.25), (0.75, 0.75, 0.75, 0.75), (0.25, 0.75, 0.75, 0.25))
"""Deterministic starting points, as fractions of each parameter's bound interval."""

FIT_GRID_POINTS = 400
"""Spectral grid points inside the fit loop (the reported figures use the default grid)."""

ROW1_TP_SCAN_S = tuple(4.0 + 0.5 * i for i in range(21))
"""Modal periods (s) of the row-1 diagnostic: how the row-1 responses scale with the sea's Tp."""

DEFAULT_DIR = Path(__file__).parent / "data"


def _bounds() -> tuple[np.ndarray, np.ndarray]:
    bounds = FREE_PARAMETERS.values()
    return np.array([b.lower for b in bounds]), np.array([b.upper for b in bounds])


def _as_params(x) -> dict[str, float]:
    return dict(zip(FREE_PARAMETERS, (float(v) for v in x), strict=True))


def fit(runs=RUNS) -> dict[str, float]:
    """Least-squares values of the free parameters for ``runs`` (best of :data:`STARTS`), rounded to 6
    significant digits and kept inside their bounds."""
    lower, upper = _bounds()
    target = measured(runs)

    def residuals(x):
        return np.log(predict(_as_params(x), runs, FIT_GRID_POINTS) / target).ravel()

    results = [
        least_squares(residuals, lower + np.array(f) * (upper - lower), bounds=(lower, upper), x_scale=upper - lower)
        for f in STARTS
    ]
    best = min(results, key=lambda r: r.cost)
    return _as_params(np.clip([float(f"{v:.6g}") for v in best.x], lower, upper))


def leave_one_row_out() -> list[dict]:
    """Each run predicted by a fit to the other four: ``[{"row", "free_parameters", "model": {quantity}}]``."""
    out = []
    for i, run in enumerate(RUNS):
        params = fit(RUNS[:i] + RUNS[i + 1 :])
        out.append({"row": run.row, "free_parameters": params,
                    "model": dict(zip(QUANTITIES, map(float, predict(params, [run])[0]), strict=True))})
    return out


def _ratio(values, runs) -> dict[str, float]:
    """Row 1 over row 2 of significant values per metre of Hs, by quantity."""
    (a, b), (ra, rb) = values[:2], runs[:2]
    return dict(zip(QUANTITIES, map(float, (a / ra.hs_m) / (b / rb.hs_m)), strict=True))


def row1_diagnostics(params: dict[str, float]) -> dict:
    """Evidence on the row-1 cells (LCG forward 5%, 30 kn, sea state 2) for the calibrated ``params``.

    ``lcg_shift_effect_pct``: change of the row-1 prediction from the design condition to the shifted LCG;
    ``per_hs_ratio_row1_to_row2``: significant values per metre of Hs of row 1 over row 2 (both 30 kn);
    ``tp_scan``: the model's row-1 ratio as the row-1 sea's modal period varies (row 2 fixed), and
    ``tp_lowering_all_ratios_s``: the scanned periods at which all three ratios fall below 1.
    """
    craft, excitation = apply_parameters(params)
    run1, run2 = RUNS[0], RUNS[1]

    def row1(condition: str, sea: Sea) -> np.ndarray:
        model = PassiveModel(with_condition(craft, condition), run1.speed_kn, excitation)
        sig = model.significant_values(sea, spectral_grid(sea))
        return np.array([sig[q] for q in QUANTITIES])

    shifted, design = row1(run1.condition, run1.sea), row1("design", run1.sea)
    model = predict(params, RUNS[:2])
    scan = []
    for tp_s in ROW1_TP_SCAN_S:
        values = np.stack([row1(run1.condition, replace(run1.sea, tp_s=tp_s)), model[1]])
        scan.append({"tp_s": tp_s, **_ratio(values, RUNS)})
    return {
        "lcg_shift_effect_pct": dict(zip(QUANTITIES, map(float, 100 * (shifted / design - 1)), strict=True)),
        "per_hs_ratio_row1_to_row2": {
            "measured": _ratio(measured(RUNS[:2]), RUNS),
            "paper": _ratio(np.array([[r.paper[q] for q in QUANTITIES] for r in (run1, run2)]), RUNS),
            "model": _ratio(model, RUNS),
        },
        "tp_scan": scan,
        "tp_lowering_all_ratios_s": [s["tp_s"] for s in scan if all(s[q] < 1 for q in QUANTITIES)],
    }


def calibrate() -> dict:
    """Fit, evaluate and cross-validate: the content of calibration.json."""
    params = fit()
    table = comparison(params)
    model = predict(params)
    errors_pct = 100 * (model / measured() - 1)
    grid_difference_pct = 100 * np.abs(predict(params, grid_points=FIT_GRID_POINTS) / model - 1).max()
    loo = leave_one_row_out()
    loo_model = np.array([[r["model"][q] for q in QUANTITIES] for r in loo])
    max_error_pct = float(np.abs(errors_pct).max())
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
        "loo_rms_log_error": rms(np.log(loo_model / measured())),
        "target": {
            "rms_log_error": TARGET_RMS_LOG_ERROR,
            "max_abs_error_pct": TARGET_MAX_ERROR_PCT,
            "met": table["rms_log_error"] <= TARGET_RMS_LOG_ERROR and max_error_pct <= TARGET_MAX_ERROR_PCT,
        },
        "rows": table["rows"],
        "leave_one_row_out": loo,
        "fit": {
            "method": "scipy.optimize.least_squares (trf, bounded) on log(model/measured), 15 cells",
            "starts_fraction_of_bounds": [list(s) for s in STARTS],
            "fit_grid_points": FIT_GRID_POINTS,
            "report_grid_points": len(spectral_grid(RUNS[0].sea)),
            "max_grid_difference_pct": float(grid_difference_pct),
            "seas": [{"row": r.row, "spectrum": r.sea.spectrum, "hs_m": r.hs_m, "tp_s": r.sea.tp_s} for r in RUNS],
        },
        "row1_diagnostics": diagnostics,
    }


def _ratio_cells(ratios: dict[str, float]) -> str:
    return " | ".join(f"{ratios[q]:.3f}" for q in QUANTITIES)


def report(result: dict) -> str:
    """The Markdown calibration report for a :func:`calibrate` result."""
    fp, fit_info = result["free_parameters"], result["fit"]
    lines = [
        "# Calibration of the passive JEFF(B) model against Table 2",
        "",
        "Made by `python -m aalc_gym.calibration`; the numbers are also in `calibration.json`.",
        "",
        "## Rules",
        "",
        f"- Fit: {fit_info['method']}; best of {len(STARTS)} deterministic starts (fractions of each bound "
        "interval: " + ", ".join(str(s) for s in STARTS) + ").",
        "- Seas: Bretschneider, Hs from Table 2, Tp from the sea-state presets (Bales 1983 modal periods, s: "
        + ", ".join(f"SS{n} {tp:g}" for n, (_, tp) in SEA_STATES.items()) + ").",
        "- Row 1 is the craft with its LCG 5% of the craft length forward (m x_G coupling, pitch inertia about the "
        "reference point m(k^2 + x_G^2)); row 5 carries 15 t more mass. No other per-row change.",
        f"- Fit on {fit_info['fit_grid_points']} spectral grid points, figures on {fit_info['report_grid_points']}: "
        f"largest cell difference {fit_info['max_grid_difference_pct']:.1e}%.",
        "",
        "| parameter | value | lower | upper | at bound | reason for the bound |",
        "|---|---|---|---|---|---|",
    ]
    for name, b in FREE_PARAMETERS.items():
        v = fp[name]["value"]
        at = "lower" if np.isclose(v, b.lower) else "upper" if np.isclose(v, b.upper) else ""
        lines.append(f"| {name} | {v:.4g} | {b.lower:g} | {b.upper:g} | {at} | {b.reason} |")
    met = "met" if result["target"]["met"] else "NOT met"
    lines += [
        "",
        "## Result",
        "",
        f"RMS log error {result['rms_log_error']:.4f}; largest cell error {result['max_abs_error_pct']:.1f}%; "
        f"leave-one-row-out RMS log error {result['loo_rms_log_error']:.4f}. Issue 2's target (RMS <= "
        f"{TARGET_RMS_LOG_ERROR}, no cell > {TARGET_MAX_ERROR_PCT:g}%): {met}.",
        "",
        markdown(result["rows"]),
        "## Leave one row out",
        "",
        "Each row predicted by a fit to the other four (error %, model vs measured).",
        "",
        "| held-out row | " + " | ".join(FREE_PARAMETERS) + " | " + " | ".join(QUANTITIES) + " |",
        "|" + "---|" * (1 + len(FREE_PARAMETERS) + len(QUANTITIES)),
    ]
    for r, run in zip(result["leave_one_row_out"], RUNS, strict=True):
        values = " | ".join(f"{r['free_parameters'][n]:.4g}" for n in FREE_PARAMETERS)
        errors = " | ".join(f"{100 * (r['model'][q] / run.measured[q] - 1):+.1f}" for q in QUANTITIES)
        lines.append(f"| {r['row']} | {values} | {errors} |")
    d = result["row1_diagnostics"]
    ratios = d["per_hs_ratio_row1_to_row2"]
    measured_ratio = ratios["measured"].values()
    lines += [
        "",
        "## Row 1 (30 kn, sea state 2, LCG forward 5%)",
        "",
        f"Fitted without row 1, the model meets rows 2-5 with RMS log error "
        f"{d['rms_log_error_rows_2_5_without_row1']:.4f} (leave-one-row-out table, held-out row 1).",
        "",
        "Effect of the LCG shift on the row-1 prediction (shifted vs design condition, %): "
        + ", ".join(f"{q} {v:+.1f}" for q, v in d["lcg_shift_effect_pct"].items()) + ".",
        "",
        "Significant value per metre of Hs, row 1 over row 2 (both 30 kn):",
        "",
        "| source | " + " | ".join(QUANTITIES) + " |",
        "|---|---|---|---|",
        *(f"| {src} | {_ratio_cells(ratios[src])} |" for src in ("measured", "paper", "model")),
        "",
        "The same ratio from the model as the row-1 modal period varies (row 2 at its preset):",
        "",
        "| row-1 Tp s | " + " | ".join(QUANTITIES) + " |",
        "|---|---|---|---|",
        *(f"| {s['tp_s']:g} | {_ratio_cells(s)} |" for s in d["tp_scan"]),
        "",
        "Scanned modal periods at which all three model ratios fall below 1: "
        + (", ".join(f"{t:g} s" for t in d["tp_lowering_all_ratios_s"]) or "none") + ".",
        "",
        f"Reading: the measured row-1 responses per metre of Hs are {100 * (1 - max(measured_ratio)):.0f}-"
        f"{100 * (1 - min(measured_ratio)):.0f}% below row 2's, and the paper's own prediction (the same derivative "
        "model, driven by the measured basin spectrum) falls with them. The LCG shift moves our prediction by at most "
        f"{max(map(abs, d['lcg_shift_effect_pct'].values())):.1f}%, and a Bretschneider sea of another modal period "
        "trades heave and pitch against bow acceleration instead of lowering all three. What the model lacks for "
        "row 1 is the unpublished basin spectrum of that run, not a parameter; see docs/model.md.",
        "",
    ]
    return "\n".join(lines)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(
        prog="python -m aalc_gym.calibration", description=__doc__.split("\n\n")[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_DIR,
                        help="directory for calibration.json and calibration.md (default: the package data)")
    args = parser.parse_args(argv)
    result = calibrate()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "calibration.json").write_text(json.dumps(result, indent=1) + "\n")
    (args.out / "calibration.md").write_text(report(result))
    print(f"RMS log error {result['rms_log_error']:.4f}, max cell error {result['max_abs_error_pct']:.1f}%, "
          f"LOO RMS log error {result['loo_rms_log_error']:.4f}; wrote {args.out}/calibration.json and .md")
    return result


if __name__ == "__main__":
    main()
