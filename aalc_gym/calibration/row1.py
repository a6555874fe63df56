"""Evidence on Table 2's row 1 (30 kn, sea state 2, LCG forward 5%), which the model overpredicts
(docs/model.md section 7)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..craft import with_condition
from ..presets import apply_parameters
from ..responses import PassiveModel, spectral_grid
from ..table2 import QUANTITIES, RUNS, measured, predict
from ..waves import Sea, spectral_variance

ROW1_TP_SCAN_S = tuple(4.0 + 0.5 * i for i in range(21))
"""Modal periods (s) of the row-1 diagnostic: how the row-1 responses scale with the sea's Tp."""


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
