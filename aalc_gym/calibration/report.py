"""The Markdown calibration report (``calibration.md``) of a :func:`aalc_gym.calibration.calibrate` result."""

from __future__ import annotations

import numpy as np

from ..presets import BALES_MODAL_PERIOD_RANGES_S, BALES_MODAL_PERIODS_S
from ..table2 import QUANTITIES, RUNS, markdown
from .fit import FACT_MARGIN, FREE_PARAMETERS, STARTS, TARGET_ROWS_2_5_ERROR_PCT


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
