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

import argparse
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from . import facts
from .craft import with_condition
from .presets import BALES_MODAL_PERIOD_RANGES_S, BALES_MODAL_PERIODS_S, apply_parameters
from .responses import PassiveModel, spectral_grid
from .table2 import QUANTITIES, RUNS, comparison, markdown, measured, predict, rms
from .waves import Sea, spectral_variance


@dataclass(frozen=True)
class Bound:
    """Physical range of one free parameter and the reason for it."""

    lower: float
    upper: float
    reason: str


TP_SCALE_RANGE = (
    max(lo / BALES_MODAL_PERIODS_S[n] for n, (lo, _) in BALES_MODAL_PERIOD_RANGES_S.items()),
    min(hi / BALES_MODAL_PERIODS_S[n] for n, (_, hi) in BALES_MODAL_PERIOD_RANGES_S.items()),
)
"""Scales on Bales's most probable modal periods that keep every sea state inside its 5-95% range."""

FREE_PARAMETERS = {
    # k_yy / L: the paper's lightly damped mode at about 3 rad/s and impulse responses of 2 s period; a uniform
    # platform gives 0.29, an ACV's mass (engines, fans, deck cargo) is concentrated amidships.
    "radius_of_gyration_ratio": Bound(0.24, 0.30, "paper's 3 rad/s mode and 2 s period; uniform platform 0.29 L"),
    # Bow point forward of the design LCG, m: the forward end of the hard structure's underside, within it.
    "bow_x_m": Bound(11.0, 13.2, "forward end of the hard structure's underside, within the hard structure"),
    # tau, s: the cushion and skirt take a fraction of a second to fill; more than 0.3 s would lose the
    # contouring of waves of lambda/L >= 5 (heave RAO >= 0.95).
    "lag_time_constant_s": Bound(0.0, 0.3, "cushion/skirt filling time; keeps waves of lambda/L >= 5 contoured"),
    # The basin spectra behind Table 2 are not published: one scale on Bales's modal periods stands for them.
    "tp_scale": Bound(round(TP_SCALE_RANGE[0] + 0.005, 2), round(TP_SCALE_RANGE[1] - 0.005, 2),
                      "unpublished basin spectra: Bales's modal periods scaled inside his 5-95% ranges"),
}

TARGET_RMS_LOG_ERROR = 0.12
"""Accuracy sought: RMS of log(model/measured) over the 15 cells at most this."""

TARGET_ROWS_2_5_ERROR_PCT = 15.0
"""Accuracy sought: every cell of rows 2-5 within this percentage (row 1: docs/model.md section 7)."""

FACT_WEIGHT = 10.0
"""Weight of a fact's miss (in units of its band width, :func:`aalc_gym.facts.miss`) against a log error."""

FACT_MARGIN = 0.02
"""Margin kept inside each two-sided fact band by the fit, as a fraction of the band width."""

TRADE_OFF_MARGINS = (None, 0.0, 0.02, 0.05, 0.1, 0.2)
"""Fits of the trade-off map: Table 2 alone (None), then the facts enforced with these margins."""

STARTS = ((0.5, 0.5, 0.5, 0.5), (0.25, 0.75, 0.5, 0.25), (0.75, 0.75, 0.75, 0.25), (0.25, 0.25, 0.25, 0.75))
"""Deterministic starting points, as fractions of each parameter's bound interval."""

FIT_GRID_POINTS = 400
"""Spectral grid points inside the fit loop (the reported figures use the default grid)."""

ROW1_TP_SCAN_S = tuple(4.0 + 0.5 * i for i in range(21))
"""Modal periods (s) of the row-1 diagnostic: how the row-1 responses scale with the sea's Tp."""


def _bounds() -> tuple[np.ndarray, np.ndarray]:
    bounds = FREE_PARAMETERS.values()
    return np.array([b.lower for b in bounds]), np.array([b.upper for b in bounds])


def _as_params(x) -> dict[str, float]:
    return dict(zip(FREE_PARAMETERS, (float(v) for v in x), strict=True))


def scorecard(params: dict[str, float]) -> list[facts.Fact]:
    """The facts of :mod:`aalc_gym.facts` measured on the craft and excitation of ``params``."""
    return facts.scorecard(*apply_parameters(params))


def fact_misses(params: dict[str, float], margin: float = 0.0) -> np.ndarray:
    """Every check's :func:`aalc_gym.facts.miss` with ``margin`` (a fraction of two-sided band widths)."""
    out = []
    for fact in scorecard(params):
        for c in fact.checks:
            width = (c.upper - c.lower) if c.lower is not None and c.upper is not None else 0.0
            out.append(facts.miss(c, margin * width))
    return np.array(out)


def fit(runs=RUNS, margin: float | None = FACT_MARGIN) -> dict[str, float]:
    """Least-squares values of the free parameters for ``runs`` (best of :data:`STARTS`), with the facts as
    penalties kept ``margin`` inside their bands (None: Table 2 alone), rounded to 6 significant digits and
    kept inside their bounds."""
    lower, upper = _bounds()
    target = measured(runs)

    def residuals(x):
        params = _as_params(x)
        table = np.log(predict(params, runs, FIT_GRID_POINTS) / target).ravel()
        if margin is None:
            return table
        return np.concatenate([table, FACT_WEIGHT * fact_misses(params, margin)])

    results = [
        least_squares(residuals, lower + np.array(f) * (upper - lower), bounds=(lower, upper), x_scale=upper - lower)
        for f in STARTS
    ]
    best = min(results, key=lambda r: r.cost)
    return _as_params(np.clip([float(f"{v:.6g}") for v in best.x], lower, upper))


def leave_one_row_out() -> list[dict]:
    """Each run predicted by a fit to the other four, facts enforced:
    ``[{"row", "free_parameters", "model": {quantity}}]``."""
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
    ``cg_heave_effect_pct``: change of the row-1 significant heave when it is taken at the shifted CG,
    h - x_G theta, instead of at the design LCG;
    ``per_hs_ratio_row1_to_row2``: significant values per metre of Hs of row 1 over row 2 (both 30 kn);
    ``tp_scan``: the model's row-1 ratio as the row-1 sea's modal period varies (row 2 fixed), and
    ``tp_lowering_all_ratios_s``: the scanned periods at which all three ratios fall below 1.
    """
    craft, excitation = apply_parameters(params)
    run1, run2 = RUNS[0], RUNS[1]
    sea1 = run1.sea(params["tp_scale"])

    def row1(condition: str, sea: Sea) -> np.ndarray:
        model = PassiveModel(with_condition(craft, condition), run1.speed_kn, excitation)
        sig = model.significant_values(sea, spectral_grid(sea))
        return np.array([sig[q] for q in QUANTITIES])

    shifted, design = row1(run1.condition, sea1), row1("design", sea1)
    model1 = PassiveModel(with_condition(craft, run1.condition), run1.speed_kn, excitation)
    omega = spectral_grid(sea1)
    frf = model1.wave_frf(omega)
    cg_heave = frf.heave - model1.craft.lcg_shift_m * frf.pitch
    cg_heave_m = 4 * np.sqrt(spectral_variance(omega, np.abs(cg_heave) ** 2 * sea1.density(omega)))
    model = predict(params, RUNS[:2])
    scan = []
    for tp_s in ROW1_TP_SCAN_S:
        values = np.stack([row1(run1.condition, replace(sea1, tp_s=tp_s)), model[1]])
        scan.append({"tp_s": tp_s, **_ratio(values, RUNS)})
    return {
        "lcg_shift_effect_pct": dict(zip(QUANTITIES, map(float, 100 * (shifted / design - 1)), strict=True)),
        "cg_heave_effect_pct": float(100 * (cg_heave_m / shifted[0] - 1)),
        "cg_heave_m": float(cg_heave_m),
        "per_hs_ratio_row1_to_row2": {
            "measured": _ratio(measured(RUNS[:2]), RUNS),
            "paper": _ratio(np.array([[r.paper[q] for q in QUANTITIES] for r in (run1, run2)]), RUNS),
            "model": _ratio(model, RUNS),
        },
        "tp_scan": scan,
        "tp_lowering_all_ratios_s": [s["tp_s"] for s in scan if all(s[q] < 1 for q in QUANTITIES)],
    }


def _summary(params: dict[str, float]) -> dict:
    """Table 2 RMS log error, rows 2-5 worst cell error and the facts of one parameter set."""
    model = predict(params)
    errors_pct = 100 * (model / measured() - 1)
    card = scorecard(params)
    misses = {f"{f.key}: {c.name}": {"value": c.value, "band": c.band}
              for f in card for c in f.checks if not c.passed}
    return {
        "free_parameters": params,
        "rms_log_error": rms(np.log(model / measured())),
        "max_abs_error_rows_2_5_pct": float(np.abs(errors_pct[1:]).max()),
        "facts_held": sum(f.passed for f in card),
        "failed_checks": misses,
    }


def trade_off() -> list[dict]:
    """Fits of :data:`TRADE_OFF_MARGINS`: Table 2 alone, then with the facts kept ever further inside their
    bands; each with its :func:`_summary`."""
    return [{"fact_margin": margin, **_summary(fit(margin=margin))} for margin in TRADE_OFF_MARGINS]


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


def _ratio_cells(ratios: dict[str, float]) -> str:
    return " | ".join(f"{ratios[q]:.3f}" for q in QUANTITIES)


def report(result: dict) -> str:
    """The Markdown calibration report for a :func:`calibrate` result."""
    fp, fit_info = result["free_parameters"], result["fit"]
    scale = fp["tp_scale"]["value"]
    lines = [
        "# Calibration of the passive JEFF(B) model against Table 2",
        "",
        "Made by `python -m aalc_gym.calibration --out DIR` (`--out aalc_gym/data` regenerates the package "
        "default); the numbers are also in `calibration.json`. The model and the facts are specified in "
        "docs/model.md.",
        "",
        "## Rules",
        "",
        f"- Fit: {fit_info['method']}; best of {len(STARTS)} deterministic starts (fractions of each bound "
        "interval: " + ", ".join(str(s) for s in STARTS) + ").",
        "- Seas: Bretschneider, Hs from Table 2, Tp = tp_scale x the most probable modal period of Bales (1983) "
        "(" + ", ".join(f"SS{n} {tp:g} s" for n, tp in BALES_MODAL_PERIODS_S.items()) + f"); at tp_scale = "
        f"{scale:.4g}: " + ", ".join(f"SS{n} {scale * tp:.2f} s" for n, tp in BALES_MODAL_PERIODS_S.items())
        + ". The basin spectra are not published; the scale stands for them and is bounded by Bales's 5-95% "
        "ranges (" + ", ".join(f"SS{n} {lo:g}-{hi:g} s" for n, (lo, hi) in BALES_MODAL_PERIOD_RANGES_S.items())
        + ").",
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
    t = result["target"]
    met = "met" if t["met"] else "NOT met"
    lines += [
        "",
        "## Result",
        "",
        f"RMS log error {result['rms_log_error']:.4f}; largest cell error {result['max_abs_error_pct']:.1f}% "
        f"(rows 2-5: {result['max_abs_error_rows_2_5_pct']:.1f}%); leave-one-row-out RMS log error "
        f"{result['loo_rms_log_error']:.4f}; {result['facts_held']} of {len(result['facts'])} facts hold. "
        f"Accuracy sought (RMS <= {t['rms_log_error']}, rows 2-5 within {t['max_abs_error_rows_2_5_pct']:g}%, "
        f"every fact holding): {met}.",
        "",
        markdown(result["rows"]),
        "## Facts",
        "",
        "| fact | checks | passed | closest to its band edge (model, band) |",
        "|---|---|---|---|",
    ]
    for f in result["facts"]:
        closest = min(f["checks"], key=_edge_distance)
        name = closest["name"].replace("|", "\\|")
        lines.append(f"| {f['fact']}: {f['statement']} | {len(f['checks'])} | {'yes' if f['passed'] else 'NO'} | "
                     f"{name}: {closest['value']:.3f} ({_band(closest)}) |")
    lines += [
        "",
        "## Trade-off between Table 2 and the facts",
        "",
        "Fits with Table 2 alone and with the facts enforced ever further inside their bands (margin: fraction of "
        "each two-sided band's width).",
        "",
        "| facts enforced | " + " | ".join(FREE_PARAMETERS) + " | RMS log error | rows 2-5 worst % | facts held "
        "| failed checks |",
        "|" + "---|" * (5 + len(FREE_PARAMETERS)),
    ]
    for r in result["trade_off"]:
        label = "no" if r["fact_margin"] is None else f"margin {r['fact_margin']:g}"
        values = " | ".join(f"{r['free_parameters'][n]:.4g}" for n in FREE_PARAMETERS)
        failed = "; ".join(f"{k} {v['value']:.3f} ({v['band']})".replace("|", "\\|")
                           for k, v in r["failed_checks"].items()) or "none"
        lines.append(f"| {label} | {values} | {r['rms_log_error']:.4f} | {r['max_abs_error_rows_2_5_pct']:.1f} | "
                     f"{r['facts_held']} | {failed} |")
    lines += [
        "",
        f"The package default is the fit with margin {FACT_MARGIN:g}. Fits at which every fact holds and every cell "
        f"of rows 2-5 is within {TARGET_ROWS_2_5_ERROR_PCT:g}%: margin "
        + (", ".join(f"{r['fact_margin']:g}" for r in result["trade_off"] if r["fact_margin"] is not None
                     and r["facts_held"] == len(result["facts"])
                     and r["max_abs_error_rows_2_5_pct"] <= TARGET_ROWS_2_5_ERROR_PCT) or "none")
        + "; larger margins keep the facts further inside their bands at the cost of Table 2 accuracy.",
        "",
        "## Leave one row out",
        "",
        "Each row predicted by a fit to the other four, with the facts enforced (error %, model vs measured).",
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
        f"Heave taken at the shifted CG (h - x_G theta) instead of the design LCG: significant heave "
        f"{d['cg_heave_m']:.3f} m, {d['cg_heave_effect_pct']:+.1f}% on the row-1 heave cell (measured "
        f"{RUNS[0].measured['heave_m']:g} m). Where the basin model's heave was measured in that run is not stated; "
        "the model reports heave at the design LCG in every row.",
        "",
        "Significant value per metre of Hs, row 1 over row 2 (both 30 kn):",
        "",
        "| source | " + " | ".join(QUANTITIES) + " |",
        "|---|---|---|---|",
        *(f"| {src} | {_ratio_cells(ratios[src])} |" for src in ("measured", "paper", "model")),
        "",
        "The same ratio from the model as the row-1 modal period varies (row 2 at its calibrated Tp):",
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
        f"{max(map(abs, d['lcg_shift_effect_pct'].values())):.1f}%. "
        + ("A Bretschneider sea of a shorter modal period for row 1 alone would lower all three ratios (scan above), "
           if d["tp_lowering_all_ratios_s"] else "No Bretschneider modal period lowers all three ratios, ")
        + "so what the model lacks for row 1 is most likely the unpublished basin spectrum of that run, not a "
        "parameter of the craft; see docs/model.md section 7.",
        "",
    ]
    return "\n".join(lines)


def _band(check: dict) -> str:
    lo, hi = check["lower"], check["upper"]
    if lo is not None and hi is not None:
        return f"{lo:g}-{hi:g}"
    return f">= {lo:g}" if lo is not None else f"<= {hi:g}"


def _edge_distance(check: dict) -> float:
    """Distance of a check's value from its nearest band edge, in band widths (bounds for one-sided bands)."""
    lo, hi, v = check["lower"], check["upper"], check["value"]
    if lo is not None and hi is not None:
        return min(v - lo, hi - v) / (hi - lo)
    bound = lo if lo is not None else hi
    return (v - bound if lo is not None else bound - v) / (abs(bound) or 1.0)


DEFAULT_OUT = Path("reports/calibration")


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(
        prog="python -m aalc_gym.calibration", description=__doc__.split("\n\n")[0],
        epilog="To regenerate the package default: python -m aalc_gym.calibration --out aalc_gym/data",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help="directory for calibration.json and calibration.md")
    args = parser.parse_args(argv)
    print("fitting (facts enforced), leave-one-row-out and the trade-off map: about a minute ...", flush=True)
    result = calibrate()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "calibration.json").write_text(json.dumps(result, indent=1) + "\n")
    (args.out / "calibration.md").write_text(report(result))
    print(f"RMS log error {result['rms_log_error']:.4f}, "
          f"rows 2-5 worst cell {result['max_abs_error_rows_2_5_pct']:.1f}%, "
          f"LOO RMS log error {result['loo_rms_log_error']:.4f}, {result['facts_held']} of {len(result['facts'])} "
          f"facts hold; wrote {args.out}/calibration.json and .md")
    return result


if __name__ == "__main__":
    main()
