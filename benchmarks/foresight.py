"""The value of foresight: the cost J*(H) of the preview controller knowing the next H seconds of waves.

    python benchmarks/foresight.py [--sea-time 120] [--replan 0.25] [--entries lqr probe_lqr ppo]
    python benchmarks/foresight.py --horizons 0 0.05 0.1 0.15 0.25 0.5 1 2 4 8 16   # finer below 0.5 s

At the five Table 2 conditions, on the comparison's seeds and episodes (:func:`agents.evaluation.comparison.compare`,
the ideal
actuator), it prints J*(H) of :class:`agents.controllers.preview.Preview` for H in ``--horizons`` (:data:`HORIZONS_S`)
and the
episode's length, beside the clairvoyant bound, and for each entry its cost and equivalent preview H_eq: the H at which
J*(H) equals the entry's cost, interpolated on log H between the bracketing horizons ("0..0.5" between no
preview and the first horizon, where log H has no value; "< 0" for a cost above J*(0); "> T" below J*(T), which
only the bound reaches). J*(0) is the state-feedback LQR on the true state within the bounds (the box's least
point of its one-step problem, not the clipped LQR: the two differ where a bound binds). It knows nothing of the
wave elevation at the bow, which the relative bow motion adds to the state's part, so a causal entry with the
bow wave probe can beat it and reach H_eq > 0: the elevation is smooth, and its own past predicts it.

Costs are relative to the passive craft's in the same waves, as the comparison reports them: ``--metric
quadratic_cost`` (default: the part the preview and the bound minimise, without the contact term) or ``cost``
(all the reward's terms). Each plan is re-planned every ``--replan`` seconds (every step for H = 0, one plan of
the whole episode for H = T: re-planning it changes nothing, tests/integration/test_preview.py). Each condition's
row is printed as it is computed, after the comparison's progress lines; the same arguments give the same table
on one machine.
"""

from __future__ import annotations

import argparse
import math

from agents.controllers.clairvoyant import Clairvoyant
from agents.controllers.controller import Controller, Passive
from agents.controllers.preview import Preview
from agents.evaluation.comparison import DEFAULT_SEA_TIME_S, compare, default_controllers
from agents.evaluation.rollouts import EPISODE_S, table2_conditions

HORIZONS_S = (0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
"""The default preview horizons (``--horizons``), s; those shorter than the episode are run, and the episode's
length."""

METRICS = ("quadratic_cost", "cost")


def previews(horizons_s: list[float], episode_s: float, replan_s: float) -> list[Preview]:
    """The preview controllers of ``horizons_s`` shorter than the episode, and the one of the whole episode."""
    if sorted(set(horizons_s)) != list(horizons_s) or horizons_s[:1] != [0.0]:
        raise ValueError(f"--horizons must increase from 0, got {' '.join(f'{h:g}' for h in horizons_s)}")
    shorter = [Preview(h, min(replan_s, h)) for h in horizons_s if h < episode_s]
    return [*shorter, Preview(episode_s, episode_s)]


def equivalent_preview(cost: float, horizons_s: list[float], costs: list[float]) -> str:
    """The horizon (s, as text) at which the costs J*(H) of ``horizons_s`` (increasing from 0) reach ``cost``:
    interpolated on log H between the first bracketing pair."""
    if cost > costs[0]:
        return "< 0"
    for i in range(len(costs) - 1):
        (h0, h1), (j0, j1) = horizons_s[i:i + 2], costs[i:i + 2]
        if j1 <= cost <= j0:
            if h0 == 0:
                return f"0..{h1:g}"
            share = (j0 - cost) / (j0 - j1) if j0 > j1 else 0.0
            return f"{math.exp(math.log(h0) + share * (math.log(h1) - math.log(h0))):.2g}"
    return f"> {horizons_s[-1]:g}"


def entries(names: list[str]) -> list[Controller]:
    """The comparison's default entries of ``names`` (ValueError naming the valid ones)."""
    available = {c.name: c for c in default_controllers() if not c.bound and c.name != "passive"}
    unknown = [name for name in names if name not in available]
    if unknown:
        raise ValueError(f"--entries: unknown {', '.join(unknown)}; valid: {', '.join(available)}")
    return [available[name] for name in names]


def main(argv: list[str] | None = None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--sea-time", type=float, default=120.0, help=f"sea time per condition and entry, s "
                        f"(episodes of {EPISODE_S:g} s; the comparison's default is {DEFAULT_SEA_TIME_S:g})")
    parser.add_argument("--replan", type=float, default=0.25, help="re-planning interval of the previews, s")
    parser.add_argument("--entries", nargs="*", default=["lqr", "probe_lqr", "ppo"],
                        help="entries whose equivalent preview is printed")
    parser.add_argument("--horizons", type=float, nargs="+", default=list(HORIZONS_S),
                        help="preview horizons, s, increasing from 0 (the episode's length is added)")
    parser.add_argument("--metric", choices=METRICS, default=METRICS[0], help="the cost compared")
    args = parser.parse_args(argv)
    episode_s = min(EPISODE_S, args.sea_time)
    family = previews(args.horizons, episode_s, args.replan)
    horizons = [p.horizon_s for p in family]
    fielded = entries(args.entries)
    head = ["row", "condition", *(f"J*({h:g} s)" for h in horizons[:-1]), f"J*(T = {episode_s:g} s)", "bound",
            *(f"{c.name} | H_eq {c.name} (s)" for c in fielded)]
    print(f"\nJ*(H): {args.metric} relative to passive, re-planned every {args.replan:g} s, "
          f"{args.sea_time:g} s of sea time per condition\n", flush=True)
    print("| " + " | ".join(head) + " |\n|" + "---|" * (len(head) + len(fielded)), flush=True)
    rows = []
    for condition in table2_conditions():
        comp = compare([Passive(), Clairvoyant(), *family, *fielded], [condition], args.sea_time, progress=True)
        result = comp.results[0]
        costs = [result[p.name][args.metric] for p in family]
        row = {"row": condition.row, "condition": condition.label, "horizons_s": horizons, "J": costs,
               "bound": result["clairvoyant"][args.metric],
               "entries": {c.name: {"cost": result[c.name][args.metric],
                                    "H_eq": equivalent_preview(result[c.name][args.metric], horizons, costs)}
                           for c in fielded}}
        rows.append(row)
        cells = [*(f"{j:.3f}" for j in costs), f"{row['bound']:.3f}",
                 *(f"{e['cost']:.3f} | {e['H_eq']}" for e in row["entries"].values())]
        print(f"| {condition.row} | {condition.label} | " + " | ".join(cells) + " |", flush=True)
    return rows


if __name__ == "__main__":
    main()
