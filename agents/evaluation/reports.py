"""The comparison's files: comparison.json, .md and .csv, the per-episode rows and the figures
(:func:`write_outputs`), and the command's whole run (:func:`compare_to_files`)."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ..common import markdown
from ..common.files import staged_files
from ..common.plants import describe
from .comparison import DEFAULT_SEA_TIME_S, Comparison, compare, default_controllers
from .rollouts import ENV_ID, Condition, table2_conditions

OUTPUT_FILES = ("comparison.md", "comparison.csv", "comparison.json", "episodes.csv", "bow_accel_spectra.png",
                "bow_clearance.png", "reductions.png")
"""What :func:`write_outputs` writes, all together or none."""

METRICS = {  # JSON key: (table heading, number format)
    "heave_m": ("Heave (m)", "{:.3f}"),
    "pitch_deg": ("Pitch (deg)", "{:.2f}"),
    "bow_accel_g": ("Bow accel. (g)", "{:.3f}"),
    "rel_bow_motion_m": ("Rel. bow motion (m)", "{:.3f}"),
    "contact_fraction": ("Contact fraction", "{:.4f}"),
    "rms_command": ("RMS command", "{:.3f}"),
    "cost": ("Cost", "{:.3f}"),
    "quadratic_cost": ("Quadratic cost", "{:.3f}"),
}

PHYSICAL = ("heave_m", "pitch_deg", "bow_accel_g", "rel_bow_motion_m")
"""The metrics shown with their % change vs passive."""


def to_json(comp: Comparison) -> dict:
    """The ``comparison.json`` document: the plant (its name and env arguments) and the learned entries trained on
    another (argument -> trained and here values); per condition, each entry's metrics (with the relative costs),
    % changes vs passive, share of the achievable cut and bound-normalised score (its mean and per episode), and
    the best classical entry's; ``bounds`` names the entries that are not controllers, ``classical`` the classical
    designs."""
    return {
        "plant": comp.plant,
        "plant_kwargs": comp.plant_kwargs,
        "trained_on_another_plant": {name: {arg: {"trained": there, "here": ours}
                                            for arg, (there, ours) in diff.items()}
                                     for name, diff in comp.trained_elsewhere.items()},
        "sea_time_s": comp.sea_time_s,
        "episode_s": comp.episode_s,
        "seeds": comp.seeds,
        "bounds": comp.bounds,
        "classical": comp.classical,
        "conditions": [
            {**{k: v for k, v in asdict(c).items() if k != "condition"}, "condition": c.condition,
             "results": comp.results[i],
             "change_pct_vs_passive": {name: comp.change_pct(i, name) for name in comp.controllers[1:]},
             "achievable_cut_share": {name: comp.cut_share(i, name) for name in comp.controllers},
             "bound_normalised_score": {name: comp.scores(i, name) for name in comp.controllers},
             "best_classical": _best_classical_json(comp, i)}
            for i, c in enumerate(comp.conditions)
        ],
    }


def finite_or_null(value: Any) -> Any:
    """``value`` as JSON that strict parsers read (RFC 8259 has no NaN nor infinity): a NaN (e.g. a % change
    from a passive figure of 0) as None, an infinity (e.g. no rate limit) as the string ``"inf"`` or ``"-inf"``,
    which ``float()`` reads back."""
    if isinstance(value, dict):
        return {k: finite_or_null(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_null(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else str(value)
    return value


def _best_classical_json(comp: Comparison, i: int) -> dict | None:
    best = comp.best_classical(i)
    if best is None:
        return None
    return {"controller": best, "results": comp.results[i][best], "change_pct_vs_passive": comp.change_pct(i, best),
            "achievable_cut_share": comp.cut_share(i, best), "bound_normalised_score": comp.scores(i, best)}


def to_markdown(comp: Comparison) -> str:
    with_bound = "clairvoyant" in comp.controllers
    head = ["Row", "Condition", "Controller", *(h for h, _ in METRICS.values()), *(["Cut share"] * with_bound)]
    rows = []
    for i, cond in enumerate(comp.conditions):
        best = comp.best_classical(i)
        entries = [(name, f"{name} (bound)" if name in comp.bounds else name) for name in comp.controllers]
        for name, label in entries + ([(best, f"best classical: {best}")] if best else []):
            values = comp.results[i][name]
            change = comp.change_pct(i, name) if name != "passive" else {}
            cells = []
            for key, (_, fmt) in METRICS.items():
                text = fmt.format(values[key])
                if key in change and math.isfinite(change[key]) and key in PHYSICAL:
                    text += f" ({change[key]:+.0f}%)"
                cells.append(text)
            if with_bound:
                cells.append(f"{comp.cut_share(i, name):.2f}")
            rows.append([cond.row, cond.label, label, *cells])
    return "\n".join(markdown.table(head, rows)) + "\n"


def write_csv(comp: Comparison, path: Path) -> None:
    """One row per condition and controller (and best classical design); a % change from a passive figure of 0
    (its contact fraction in a low sea, its RMS command always) is undefined: an empty cell, as JSON's null."""
    with open(path, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["row", "speed_kn", "sea_state", "condition", "hs_m", "tp_s", "controller", *METRICS,
                         *(f"{k}_change_pct" for k in METRICS), "best_of"])
        for i, c in enumerate(comp.conditions):
            best = comp.best_classical(i)
            rows = [(name, name) for name in comp.controllers] + ([("best_classical", best)] if best else [])
            for entry, name in rows:
                change = comp.change_pct(i, name)
                writer.writerow([c.row, c.speed_kn, c.sea_state, c.condition, c.hs_m, c.tp_s, entry,
                                 *(f"{comp.results[i][name][k]:.6g}" for k in METRICS),
                                 *(f"{change[k]:.3f}" if math.isfinite(change[k]) else "" for k in METRICS),
                                 name if entry != name else ""])


def write_outputs(comp: Comparison, out: str | Path) -> str:
    """comparison.md, comparison.csv, comparison.json, the per-episode rows (:mod:`agents.evaluation.episodes`) and the
    plots in ``out``; returns the Markdown."""
    from .episodes import FILE, write_episodes
    from .plots import clearance_plot, reduction_plot, spectra_plot

    table = to_markdown(comp)
    note = (f"Plant: {plant_label(comp)}, every entry on it. "
            f"Significant values (4 sigma) over {comp.sea_time_s:g} s of sea time per condition "
            f"({len(comp.seeds)} x {comp.episode_s:g} s episodes, seeds {comp.seeds[0]}..{comp.seeds[-1]}); "
            f"in brackets the change vs passive. Cost: minus the env's reward per step, passive = 1 (quadratic: "
            f"without the contact term).")
    if comp.classical:
        note += " Best classical: the classical design of least cost in the condition."
    if comp.bounds:
        note += (" The clairvoyant bound knows each episode's waves in advance (not a controller); the cut share "
                 "is (1 - quadratic cost) / (1 - the bound's).")
    elif any(name.startswith("clairvoyant") for name in comp.controllers):
        note += (" On this plant the clairvoyant plan is made on the linearised valve: its replay estimates the "
                 "optimum, it is not a bound, so no cut share.")
    for name, diff in comp.trained_elsewhere.items():
        note += (f"\n\n{markdown.cell(name)} was trained on another plant, run here in its own observation layout: "
                 f"{describe(diff)}.")
    note += "\n\n"
    with staged_files(out) as stage:  # a set of files replaced together, never followed through a link
        (stage / "comparison.md").write_text(note + table)
        write_csv(comp, stage / "comparison.csv")
        (stage / "comparison.json").write_text(json.dumps(finite_or_null(to_json(comp)), indent=2,
                                                          allow_nan=False) + "\n")
        write_episodes(comp, stage / FILE)
        spectra_plot(comp, stage / "bow_accel_spectra.png")
        clearance_plot(comp, stage / "bow_clearance.png")
        reduction_plot(comp, stage / "reductions.png")
    return note + table


def plant_label(comp: Comparison) -> str:
    """The plant's name and the env arguments that make it, e.g. ``valve (actuator='linear')``."""
    args = ", ".join(f"{k}={v!r}" for k, v in comp.plant_kwargs.items())
    return f"{comp.plant} ({args or f'the ideal actuator of {ENV_ID}'})"



def compare_to_files(out: str | Path, runs: list[str | Path], sea_time_s: float = DEFAULT_SEA_TIME_S,
                     conditions: list[Condition] | None = None, algo: str | None = None,
                     progress: bool = False, plant: str = "ideal") -> str:
    """Compare the default controllers and the learned ``runs`` (``algo``: their algorithm if not the
    folders' own) over ``conditions`` (Table 2 by default) on ``plant`` and write the outputs to ``out``; returns
    the Markdown table."""
    comp = compare(default_controllers(runs, algo=algo, plant=plant), conditions or table2_conditions(), sea_time_s,
                   progress=progress, plant=plant)
    return write_outputs(comp, out)
