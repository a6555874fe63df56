"""The fit of the passive model's free parameters to Table 2, with the paper's facts as penalties
(docs/model.md sections 7 and 9): bounds, fit, leave-one-row-out and the trade-off map."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from .. import facts
from ..presets import BALES_MODAL_PERIOD_RANGES_S, BALES_MODAL_PERIODS_S, apply_parameters
from ..table2 import QUANTITIES, RUNS, measured, predict, rms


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
