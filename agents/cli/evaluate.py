"""Evaluate aalc-gym: one subcommand per report.

    python evaluate.py passive --out reports/passive   # Table 2 comparison, the paper's facts and figures
    python evaluate.py compare --out reports/compare   # passive, LQR, probe LQR, PPO and the clairvoyant bound
    python evaluate.py compare --plant valve           # the same on the central vent valve

``aalc-gym passive`` and ``aalc-gym compare`` (``python -m aalc_gym ...``) are the same commands, from any folder
once installed. Add a subcommand by writing ``add_<name>(subparsers)`` that registers its parser with
``func=<runner>`` and listing it in ``SUBCOMMANDS``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from aalc_gym import extras, facts, presets, table2
from aalc_gym.validation import real

from ..common.files import check_output_folder, staged_files
from . import add_workers, checked


def run_passive(args: argparse.Namespace) -> dict:
    """Table 2 and the facts scorecard for the calibrated defaults (printed and written as table2.md/.json and
    facts.md/.json) and the figures."""
    out = output_folder(args)
    from aalc_gym import plots  # the plots extra

    stored = presets.calibration()
    result = table2.comparison(presets.calibrated_parameters())
    result["loo_rms_log_error"] = stored["loo_rms_log_error"]
    result["free_parameters"] = {
        name: {key: p[key] for key in ("value", "lower", "upper")} for name, p in stored["free_parameters"].items()
    }
    errors = [[abs(r[q]["model"] / r[q]["measured"] - 1) for q in table2.QUANTITIES] for r in result["rows"]]
    worst, worst_2_5 = max(map(max, errors)), max(map(max, errors[1:]))
    summary = (
        f"RMS log error {result['rms_log_error']:.4f} over 15 cells, largest cell error {100 * worst:.1f}% "
        f"(rows 2-5: {100 * worst_2_5:.1f}%); "
        f"leave-one-row-out RMS log error "
        f"{result['loo_rms_log_error']:.4f} (from the stored calibration)."
    )
    params = ", ".join(f"{name} = {p['value']:.4g} [{p['lower']:g}, {p['upper']:g}]"
                       for name, p in result["free_parameters"].items())
    text = (
        "# Table 2: significant responses of JEFF(B), measured, the paper's prediction and this model\n\n"
        "Made by `python evaluate.py passive`. Heave in m, pitch in deg, bow acceleration in g (4 sigma); "
        "err % = model vs measured.\n\n"
        + table2.markdown(result["rows"])
        + f"\n{summary}\n\nFree parameters: {params}.\n"
    )
    model = presets.passive_model()
    card = facts.scorecard(model.craft, model.excitation)
    facts_text = (
        "# The paper's statements about the craft, measured on the model\n\n"
        "Made by `python evaluate.py passive`; the facts and their bands are specified in docs/model.md section 9. "
        "Design condition; frequencies in rad/s (encounter frequencies for the wave FRFs).\n\n" + facts.markdown(card)
    )
    with staged_files(out) as stage:  # written together, never through a link
        (stage / "table2.md").write_text(text)
        (stage / "table2.json").write_text(json.dumps(result, indent=1) + "\n")
        (stage / "facts.md").write_text(facts_text)
        (stage / "facts.json").write_text(json.dumps({"facts": facts.to_json(card),
                                                      "held": sum(f.passed for f in card), "total": len(card)},
                                                     indent=1) + "\n")
        figures = [out / path.name for path in plots.write_all(stage)]
    print(text)
    print(facts_text)
    for path in figures:
        print(f"wrote {path}")
    return result


def output_folder(args: argparse.Namespace) -> Path:
    """``args.out``, checked before any computation (:func:`~agents.common.files.check_output_folder`); a folder that
    cannot be written ends the command with argparse's one line."""
    try:
        return check_output_folder(args.out)
    except (OSError, ValueError) as err:
        args.parser.error(str(err))
        raise  # unreachable: parser.error exits


def interrupted(what: str) -> SystemExit:
    """The end of a command stopped by Ctrl-C: one line on stderr, exit status 130."""
    print(f"interrupted {what}", file=sys.stderr)
    return SystemExit(130)


def add_passive(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = subparsers.add_parser(
        "passive", help="Table 2 comparison, the paper's facts and figures for the calibrated passive craft",
        description="Print the Table 2 comparison (measured, paper, model, error %) and the scorecard of the "
        "paper's statements about the craft (F1-F7) for the calibrated defaults, and write DIR/table2.md, "
        "DIR/table2.json, DIR/facts.md, DIR/facts.json and the figures (paper Figs. 3-5, 8-13) as PNG.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--out", default="reports/passive", help="output directory")
    p.set_defaults(func=run_passive, parser=p)


def run_compare(args: argparse.Namespace) -> str:
    """Controllers compared over the Table 2 conditions (or ``--condition``s); writes the table and plots."""
    from ..evaluation.comparison import EvaluationError, compare, default_controllers
    from ..evaluation.reports import write_outputs
    from ..evaluation.rollouts import parse_condition, start_workers, table2_conditions

    out = output_folder(args)
    if args.workers > 1:
        start_workers()
    try:
        conditions = [parse_condition(text, i + 1) for i, text in enumerate(args.condition or [])]
        controllers = default_controllers(args.run, trust_pickle=args.trust_pickle, algo=args.algo, plant=args.plant)
    except (OSError, ValueError) as err:  # a bad --condition, a run folder that cannot be opened, --algo alone
        args.parser.error(str(err))
    try:
        comp = compare(controllers, conditions or table2_conditions(), args.sea_time, progress=True,
                       plant=args.plant, workers=args.workers)
    except KeyboardInterrupt:
        raise interrupted(f"during the comparison: nothing written to {out}") from None
    except EvaluationError as err:  # an entry above the bound: its figures cannot be right
        args.parser.exit(1, f"{args.parser.prog}: evaluation error: {err}; nothing written to {out}\n")
    try:
        table = write_outputs(comp, out)
    except KeyboardInterrupt:
        raise interrupted(f"while writing: {out} holds its previous comparison or this one, whole") from None
    except OSError as err:  # a full disk
        args.parser.error(str(err))
    print(table)
    print(f"wrote {args.out}/comparison.md, .csv, .json, episodes.csv and plots")
    return table


def add_compare(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from aalc_gym.envs import ENV_KWARGS

    from ..common.plants import PLANTS
    from ..evaluation.comparison import DEFAULT_SEA_TIME_S, MAX_SEA_TIME_S, MIN_SEA_TIME_S

    p = subparsers.add_parser(
        "compare", help="passive, LQR, probe LQR, learned policies and the clairvoyant bound, Table 2 conditions",
        description="Significant heave, pitch, bow acceleration and relative bow motion, contact fraction, RMS "
        "command and cost (minus the reward per step, passive = 1) of each controller, with the change vs passive, "
        "on held-out seeds; the clairvoyant bound (the best bounded commands with each episode's waves known) and "
        "each controller's share of the achievable cut; per condition the best classical design. Every entry runs "
        "on one plant (--plant); a policy trained on another keeps its observation layout and is named with a "
        "warning. Writes DIR/comparison.md, .csv, .json, episodes.csv (one row per controller, condition and "
        "episode seed), bow_accel_spectra.png, bow_clearance.png and reductions.png.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--run", action="append", metavar="DIR",
                   help="run folder of any SB3 / sb3-contrib algorithm (policy.json + policy.safetensors + "
                   "vecnormalize.json, as train.py writes it; with --trust-pickle also SB3's pickles, rl-zoo3's "
                   "layout logs/ALGO/ENV_N); repeatable; default: the shipped policies (ppo, imitation_ppo)")
    p.add_argument("--algo", help="the runs' algorithm (ppo, sac, tqc, ppo_lstm, ...; default: read from the folder)")
    p.add_argument("--trust-pickle", action="store_true",
                   help="also open run folders of pickles (model.zip, vecnormalize.pkl): unpickling runs any code "
                   "a file carries, so only for files whose source you trust")
    plants = "; ".join(f"{name} ({', '.join(f'{k}={v}' for k, v in kwargs.items()) or 'the ideal actuator'})"
                       for name, kwargs in PLANTS.items())
    p.add_argument("--plant", choices=(*PLANTS, *ENV_KWARGS), default="ideal", metavar="PLANT",
                   help=f"the plant every entry runs on: {plants}; or an env id (its actuator, model-error and sensor "
                   "arguments); the clairvoyant bound runs on every plant (on the orifice valve, an estimate)")
    p.add_argument("--condition", action="append", metavar="SPEED/HS/TP[/LOADING]",
                   help="a condition in kn/m/s instead of the Table 2 ones, e.g. 35/1.2/8/design (Hs from 0.01 m "
                        "to below twice the cushion height); repeatable")
    p.add_argument("--sea-time", type=checked(lambda v: real("--sea-time", v, MIN_SEA_TIME_S, MAX_SEA_TIME_S,
                                                              unit="s")),
                   default=DEFAULT_SEA_TIME_S,
                   help="sea time per condition and controller, s (episodes of up to 60 s)")
    add_workers(p)
    p.add_argument("--out", default="reports/compare", help="output directory")
    p.set_defaults(func=run_compare, parser=p)


SUBCOMMANDS = (add_passive, add_compare)


def main(argv: list[str] | None = None) -> object:
    """``python evaluate.py COMMAND [options]`` (``argv``; default: the command line's); returns the report."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    with extras.hint(exit=True):  # a missing extra: one line naming it
        for add in SUBCOMMANDS:
            add(subparsers)
        args = parser.parse_args(argv)
        return args.func(args)

