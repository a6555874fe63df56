"""How the classical designs fare when the model is wrong, the sensors are noisy and the sea is not told.

    python benchmarks/robustness.py [--plant valve] [--sea-time 240] [--controllers lqr,probe_lqr] [--out FILE]

On a plant of :mod:`agents.common.plants` (default: the central linear vent valve), at the five Table 2 conditions,
over ``--sea-time`` seconds per row (60 s episodes from the comparison's first seed), it prints three tables of
cost (minus the env's reward per step over the passive craft's in the same waves and on the same craft):

1. **Model error.** Fourteen true crafts off the nominal one (:data:`SCENARIOS`): every Table 1 derivative x0.8
   / x1.2; the stiffness group (Z_h, Z_theta, M_h, M_theta) and the damping group (Z_w, Z_q, M_w, M_q) x0.8 /
   x1.2; six seeded draws with each derivative on its own in 1 +- 0.2; the actuator authority x0.8 / x1.2.
   Each classical controller designed on the nominal model (what a designer knows) against the same design
   redone on the true craft (an oracle), and the loss of the nominal design, %.
2. **Sensor noise** at 0, 1, 2 and 4 times the documented typical figures (docs/environment.md, Sensors), on
   the nominal craft.
3. **The sea oracle.** The probe LQR that estimates the sea from its own probe record against the one designed
   from the episode's true spectrum, per row, %.

Every figure is printed by this script, each table's rows as they are computed; the same arguments give the
same tables on one machine. The probe MPC solves a QP per step: on 2 cores it takes most of the time.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aalc_gym.parameters import ModelParameters
from agents.common.plants import PLANTS
from agents.common.progress import ProgressLog
from agents.controllers.classical import classical_controllers
from agents.controllers.controller import Controller, ModelController, Passive, with_env
from agents.controllers.sea_estimate import EstimatedProbeLQR
from agents.evaluation.comparison import compare
from agents.evaluation.rollouts import Condition, table2_conditions
from agents.runs.config import COMPARE_SEED

NOISE_SCALES = (0.0, 1.0, 2.0, 4.0)
"""Sensor noise, multiples of the typical figures."""

RANDOM_DRAW_SEEDS = tuple(range(6))
"""Seeds of the six random crafts (each derivative uniform in 1 +- 0.2 on its own; mass and CG nominal)."""


def scenarios() -> dict[str, ModelParameters]:
    """The fourteen true crafts of the model-error table, by label."""
    out = {}
    for group, label in (("all", "all derivatives"), ("stiffness", "stiffness"), ("damping", "damping")):
        for factor in (0.8, 1.2):
            out[f"{label} x{factor:g}"] = ModelParameters.scaled({group: factor})
    for seed in RANDOM_DRAW_SEEDS:
        out[f"random draw {seed}"] = ModelParameters.draw(np.random.default_rng(seed), 0.2, 0.0, 0.0)
    for factor in (0.8, 1.2):
        out[f"authority x{factor:g}"] = ModelParameters(authority_scale=factor)
    return out


@dataclass(frozen=True)
class CraftCondition(Condition):
    """A Table 2 condition on a true craft given as the ``model_parameters`` reset option."""

    model_parameters: dict = field(default_factory=dict)

    @property
    def reset_options(self) -> dict:
        return super().reset_options | {"model_parameters": self.model_parameters}


SELECTED: list[str] | None = None
"""The classical controllers studied (``--controllers``), all if None."""


def classical(plant: str) -> list[Controller]:
    """Fresh instances of the classical controllers studied on ``plant``."""
    return [c for c in classical_controllers(plant) if SELECTED is None or c.name in SELECTED]


def redesigned(plant: str) -> list[Controller]:
    """The classical controllers designed on the episode's true craft, named ``<name>@true``."""
    out = []
    for c in classical(plant):
        if isinstance(c, ModelController):
            c.true_plant = True
            c.name = f"{c.name}@true"
            out.append(c)
    return out


def costs(comp, names: list[str]) -> np.ndarray:
    """(rows, names) the relative costs of ``names`` in the comparison ``comp``."""
    return np.array([[comp.results[i][n]["cost"] for n in names] for i in range(len(comp.conditions))])


def table(head: list[str], rows: list[list[str]]) -> str:
    return header(head) + "".join(line(r) for r in rows)


def header(head: list[str]) -> str:
    return "| " + " | ".join(head) + " |\n|" + "---|" * len(head) + "\n"


def line(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |\n"


def emit(text: str) -> str:
    """Print ``text`` at once (a log shows the tables as they grow) and return it."""
    print(text, end="", flush=True)
    return text


def model_error(plant: str, sea_time_s: float, log: ProgressLog) -> str:
    names = [c.name for c in classical(plant) if isinstance(c, ModelController)]
    out = emit(header(["Craft", "Row", *(f"{n} nominal / redesigned (loss)" for n in names)]))
    losses: dict[str, list[float]] = {n: [] for n in names}
    for label, parameters in scenarios().items():
        conditions = [CraftCondition(**vars(c), model_parameters=parameters.as_dict()) for c in table2_conditions()]
        comp = compare([Passive(), *classical(plant), *redesigned(plant)], conditions, sea_time_s, plant=plant)
        nominal, true = costs(comp, names), costs(comp, [f"{n}@true" for n in names])
        for i, cond in enumerate(conditions):
            cells = []
            for j, n in enumerate(names):
                loss = 100 * (nominal[i, j] / true[i, j] - 1)
                losses[n].append(loss)
                cells.append(f"{nominal[i, j]:.3f} / {true[i, j]:.3f} ({loss:+.1f}%)")
            out += emit(line([label, str(cond.row), *cells]))
        log.advance(1, label)
    return out + emit("\n" + table(["Controller", "median loss", "cases above 10%", "worst loss"],
                                   [[n, f"{statistics.median(v):+.1f}%", str(sum(x > 10 for x in v)),
                                     f"{max(v):+.1f}%"] for n, v in losses.items()]))


def sensor_noise(plant: str, sea_time_s: float, log: ProgressLog) -> str:
    names = [c.name for c in classical(plant)]
    out = emit(header(["Noise", "Row", *names]))
    for scale in NOISE_SCALES:
        entries = with_env([Passive(), *classical(plant)], {"sensor_noise_scale": scale})
        comp = compare(entries, table2_conditions(), sea_time_s, plant=plant)
        c = costs(comp, names)
        for i, cond in enumerate(comp.conditions):
            out += emit(line([f"x{scale:g}", str(cond.row), *(f"{c[i, j]:.3f}" for j in range(len(names)))]))
        log.advance(1, f"noise x{scale:g}")
    return out


def sea_oracle(plant: str, sea_time_s: float, log: ProgressLog) -> str:
    entries = classical_controllers(plant)
    free = [c for c in entries if isinstance(c, EstimatedProbeLQR)]
    if not free:
        return "(no controller that estimates the sea)\n"
    oracle = next(c for c in entries if c.name == "probe_lqr")
    comp = compare([Passive(), oracle, *free], table2_conditions(), sea_time_s, plant=plant)
    names = ["probe_lqr", *(c.name for c in free)]
    c = costs(comp, names)
    rows = [[str(cond.row), *(f"{c[i, j]:.3f}" for j in range(len(names))),
             *(f"{100 * (c[i, j] / c[i, 0] - 1):+.1f}%" for j in range(1, len(names)))]
            for i, cond in enumerate(comp.conditions)]
    log.advance(1, "sea oracle")
    return emit(table(["Row", *names, *(f"{n} loss" for n in names[1:])], rows))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--plant", default="valve", choices=tuple(PLANTS), help="plant (default: valve)")
    parser.add_argument("--sea-time", type=float, default=240.0, help="sea time per row, s (default: 240)")
    parser.add_argument("--controllers", help="comma-separated names of the classical controllers to study "
                        "(default: all of agents.controllers.classical)")
    parser.add_argument("--out", type=Path, help="also write the tables to this Markdown file")
    args = parser.parse_args(argv)
    global SELECTED
    if args.controllers:
        SELECTED = args.controllers.split(",")
        known = [c.name for c in classical_controllers(args.plant)]
        if unknown := sorted(set(SELECTED) - set(known)):
            parser.error(f"--controllers: unknown {', '.join(unknown)}; valid: {', '.join(known)}")
    log = ProgressLog("robustness", len(scenarios()) + len(NOISE_SCALES) + 1, "studies", show=True)
    note = (f"Plant {args.plant}, Table 2 rows 1-5, {args.sea_time:g} s of sea time per row (60 s episodes from "
            f"seed {COMPARE_SEED}); cost: passive craft = 1.\n\n")
    text = emit(note + "## Model error\n\n")
    text += model_error(args.plant, args.sea_time, log)
    text += emit("\n## Sensor noise\n\n")
    text += sensor_noise(args.plant, args.sea_time, log)
    text += emit("\n## The sea oracle\n\n")
    text += sea_oracle(args.plant, args.sea_time, log)
    if args.out:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
