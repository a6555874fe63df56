"""The bound-normalised score of an episode, and the reference costs that give it without solving the bound.

An episode's quadratic cost J is the mean per step of the reward's quadratic part with its sign turned: minus
the reward without the contact term (the two normalised motion terms and the effort term; dimensionless,
about 1 for the passive craft, docs/environment.md). On the same waves (the same env arguments, condition and
episode seed) the passive craft has J_passive and the clairvoyant bound J_bound, the least J any command sequence
within the actuator's limits reaches knowing the whole episode's waves (``agents/controllers/clairvoyant.py``).
The score

    BNS = (J_passive - J) / (J_passive - J_bound)

is 0 for the passive craft, 1 for the bound, below 0 for a controller that does worse than passive. No entry
can exceed 1 except by the bound solver's rounding (:data:`TOLERANCE`): a higher score is refused, for the
entry saw what the bound cannot improve on (another plant, more authority) or its cost is wrong.

:func:`reference` reads the passive and bound costs of the comparison's episodes (``data/score_references.json``,
written by ``python benchmarks/score_references.py``): every Table 2 condition, episode seeds 1000000 to
1000009 of 60 s, on the plants ``ideal``, ``valve`` and ``valve_slow`` (``agents/common/plants.py``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any

import numpy as np

from .validation import integer, one_of, show

TOLERANCE = 1e-6
"""How far above 1 a score may lie before it is refused. The bound's cost is that of a feasible plan, so it
exceeds the true optimum by the solver's error only: exact to rounding on the ideal actuator (block principal
pivoting), and on a rate-limited one (PIQP at 1e-9) an objective within 3e-12 of a solve at 1e-12, with
optimality residuals of at most 1.5e-7 relative (``benchmarks/bound_solver.py``); the same episodes solved in
the single and in the vector env agree to 1e-12 of their cost. The achievable cut J_passive - J_bound is above
half of J_passive on the reference episodes, so the bound's error moves a score by 1e-11, and 1e-6 sits above
even the loosest residual while below any difference of scores worth reporting."""

REFERENCE_FILE = "score_references.json"
"""The reference costs, in ``aalc_gym/data``."""


def bound_normalised_score(cost: Any, passive_cost: Any, bound_cost: Any, tolerance: float = TOLERANCE) -> Any:
    """(J_passive - J) / (J_passive - J_bound) for the quadratic costs ``cost`` J, ``passive_cost`` and
    ``bound_cost`` of the same episodes (each mean per step, dimensionless: scalars or arrays that broadcast),
    a float for scalars. ValueError for costs that are not finite, a bound that is not below the passive cost,
    or a score above 1 + ``tolerance`` (naming the score and the tolerance)."""
    j, passive, bound = (np.asarray(x, dtype=float) for x in (cost, passive_cost, bound_cost))
    for name, x in (("cost", j), ("passive cost", passive), ("bound cost", bound)):
        if not np.all(np.isfinite(x)):
            raise ValueError(f"the {name} must be finite, got {show(x.tolist())}")
    if np.any(bound >= passive):
        raise ValueError(f"the bound cost must be below the passive cost, got bound {show(bound.tolist())} and "
                         f"passive {show(passive.tolist())}")
    score = (passive - j) / (passive - bound)
    worst = float(np.max(score))
    if worst > 1 + tolerance:
        raise ValueError(f"a bound-normalised score of {worst!r} is above 1 + the bound solver's tolerance "
                         f"{tolerance:g}: the entry beat the clairvoyant bound of its episodes, so it ran on another "
                         f"plant or waves, or its cost is wrong")
    return float(score) if score.ndim == 0 else score


@dataclass(frozen=True)
class Reference:
    """The quadratic costs (mean per step, dimensionless) of the passive craft and of the clairvoyant bound in one
    reference episode."""

    passive_cost: float
    bound_cost: float

    def score(self, cost: float) -> float:
        """The bound-normalised score of an episode of quadratic cost ``cost`` on these waves."""
        return bound_normalised_score(cost, self.passive_cost, self.bound_cost)


@cache
def references() -> dict[str, Any]:
    """The reference document: ``env_id``, ``episode_s`` (s), ``seeds``, and per plant its ``env_kwargs`` and per
    Table 2 row (a string key) its condition (``speed_kn``, ``condition``, ``hs_m`` m, ``tp_s`` s) and the
    episodes' ``passive_cost`` and ``bound_cost``, seed by seed."""
    return json.loads((resources.files("aalc_gym") / "data" / REFERENCE_FILE).read_text())


def reference(plant: str, row: int, seed: int) -> Reference:
    """The :class:`Reference` of the episode of ``seed`` in Table 2 row ``row`` on ``plant`` (a name of
    ``references()["plants"]``), in an env made as ``references()`` says; ValueError naming the valid plants,
    rows or seeds."""
    doc = references()
    plants = doc["plants"]
    rows = plants[one_of("plant", plant, tuple(plants))]["rows"]
    row = integer("row", row, 1, len(rows))
    seed = one_of("seed", integer("seed", seed, 0), tuple(doc["seeds"]))
    entry, i = rows[str(row)], doc["seeds"].index(seed)
    return Reference(entry["passive_cost"][i], entry["bound_cost"][i])

