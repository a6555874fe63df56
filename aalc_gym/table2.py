"""The paper's Table 2 (significant responses of JEFF(B) in five random head-sea runs) and the model's
prediction of it.

Each run is modelled with a Bretschneider sea of the measured significant height and the modal period of
its sea state under a Tp rule (Bales's most probable period times the free parameter ``tp_scale``,
:func:`aalc_gym.presets.modal_period_s`; the basin spectra are not published), the craft in the run's
loading condition, and a given set of free parameters (see :func:`aalc_gym.presets.apply_parameters`).
Quantities: significant heave (m), pitch (deg) and bow acceleration (g), each 4 sigma (Eq. 16).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources

import numpy as np

from .craft import with_condition
from .presets import apply_parameters, sea_state
from .responses import PassiveModel, spectral_grid
from .waves import Sea

QUANTITIES = ("heave_m", "pitch_deg", "bow_accel_g")
"""The three measured quantities of each Table 2 run, in the paper's column order."""

_CSV_COLUMNS = {  # quantity: (measured column, paper-predicted column)
    "heave_m": ("heave_meas_m", "heave_pred_m"),
    "pitch_deg": ("pitch_meas_deg", "pitch_pred_deg"),
    "bow_accel_g": ("bow_accel_meas_g", "bow_accel_pred_g"),
}


@dataclass(frozen=True)
class Run:
    """One line of Table 2: speed (kn), sea state, loading condition, significant wave height (m), and the
    measured and paper-predicted significant values by quantity (m, deg, g)."""

    row: int
    speed_kn: float
    sea_state: int
    condition: str
    hs_m: float
    measured: dict[str, float]
    paper: dict[str, float]

    def sea(self, tp_scale: float | None = None) -> Sea:
        """Bretschneider sea with the run's measured Hs and its sea state's modal period under ``tp_scale``
        (default: the calibrated one)."""
        return sea_state(self.sea_state, hs_m=self.hs_m, tp_scale=tp_scale)


def _read_runs() -> tuple[Run, ...]:
    text = (resources.files("aalc_gym") / "data" / "table2_jeffb_significant_responses.csv").read_text()
    lines = (line for line in text.splitlines() if line and not line.startswith("#"))
    return tuple(
        Run(
            row=int(r["row"]),
            speed_kn=float(r["speed_kn"]),
            sea_state=int(r["sea_state"]),
            condition=r["condition"],
            hs_m=float(r["sig_wave_height_m"]),
            measured={q: float(r[meas]) for q, (meas, _) in _CSV_COLUMNS.items()},
            paper={q: float(r[pred]) for q, (_, pred) in _CSV_COLUMNS.items()},
        )
        for r in csv.DictReader(lines)
    )


RUNS = _read_runs()
"""The five runs of Table 2, in the paper's order."""


def measured(runs=RUNS) -> np.ndarray:
    """Measured significant values, shape (len(runs), 3), columns :data:`QUANTITIES`."""
    return np.array([[run.measured[q] for q in QUANTITIES] for run in runs])


def predict(params: dict[str, float], runs=RUNS, grid_points: int | None = None) -> np.ndarray:
    """Model significant values for ``runs`` with free parameters ``params``, shape (len(runs), 3).

    ``grid_points``: wave frequencies of the spectral grid (default: that of :func:`spectral_grid`).
    """
    craft, excitation = apply_parameters(params)
    out = []
    for run in runs:
        model = PassiveModel(with_condition(craft, run.condition), run.speed_kn, excitation)
        sea = run.sea(params["tp_scale"])
        grid = spectral_grid(sea) if grid_points is None else spectral_grid(sea, grid_points)
        sig = model.significant_values(sea, grid)
        out.append([sig[q] for q in QUANTITIES])
    return np.array(out)


def rms(log_errors) -> float:
    """Root mean square of log(model/measured) errors."""
    return float(np.sqrt(np.mean(np.square(log_errors))))


def comparison(params: dict[str, float]) -> dict:
    """Table 2 with the model's prediction: ``{"rows": [...], "rms_log_error"}`` (schema of table2.json)."""
    model = predict(params)
    rows = []
    for run, values in zip(RUNS, model, strict=True):
        row = {"row": run.row, "speed_kn": run.speed_kn, "sea_state": run.sea_state, "condition": run.condition,
               "hs_m": run.hs_m}
        for q, v in zip(QUANTITIES, values, strict=True):
            row[q] = {"measured": run.measured[q], "paper": run.paper[q], "model": float(v)}
        rows.append(row)
    return {"rows": rows, "rms_log_error": rms(np.log(model / measured()))}


def markdown(rows: list[dict]) -> str:
    """A Markdown table of :func:`comparison` rows: measured, paper, model and model error (%) per quantity."""
    head = ["row", "kn", "SS", "condition", "Hs m"]
    for q in QUANTITIES:
        head += [f"{q} meas", "paper", "model", "err %"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [str(r["row"]), f"{r['speed_kn']:g}", str(r["sea_state"]), r["condition"], f"{r['hs_m']:.2f}"]
        for q in QUANTITIES:
            c = r[q]
            cells += [f"{c['measured']:.2f}", f"{c['paper']:.2f}", f"{c['model']:.2f}",
                      f"{100 * (c['model'] / c['measured'] - 1):+.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
