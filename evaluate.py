"""Evaluate aalc-gym: one subcommand per report.

    python evaluate.py passive --out reports/passive   # Table 2 comparison and the paper's figures

Add a subcommand by writing ``add_<name>(subparsers)`` that registers its parser with ``func=<runner>``
and listing it in ``SUBCOMMANDS``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from aalc_gym import plots, presets, table2


def run_passive(args: argparse.Namespace) -> dict:
    """Table 2 for the calibrated defaults (printed and written as table2.md/.json) and the figures."""
    stored = presets.calibration()
    result = table2.comparison(presets.calibrated_parameters())
    result["loo_rms_log_error"] = stored["loo_rms_log_error"]
    result["free_parameters"] = {
        name: {key: p[key] for key in ("value", "lower", "upper")} for name, p in stored["free_parameters"].items()
    }
    worst = max(abs(r[q]["model"] / r[q]["measured"] - 1) for r in result["rows"] for q in table2.QUANTITIES)
    summary = (
        f"RMS log error {result['rms_log_error']:.4f} over 15 cells, largest cell error {100 * worst:.1f}%; "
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
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table2.md").write_text(text)
    (out / "table2.json").write_text(json.dumps(result, indent=1) + "\n")
    print(text)
    for path in plots.write_all(out):
        print(f"wrote {path}")
    return result


def add_passive(subparsers) -> None:
    p = subparsers.add_parser(
        "passive", help="Table 2 comparison and the paper's figures for the calibrated passive craft",
        description="Print the Table 2 comparison (measured, paper, model, error %) for the calibrated defaults "
        "and write DIR/table2.md, DIR/table2.json and the figures (paper Figs. 3-5, 8-13) as PNG.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--out", default="reports/passive", help="output directory")
    p.set_defaults(func=run_passive)


SUBCOMMANDS = (add_passive,)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add in SUBCOMMANDS:
        add(subparsers)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    main()
