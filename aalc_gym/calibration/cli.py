"""``python -m aalc_gym.calibration``: fit, cross-validate and write calibration.json and calibration.md."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from . import calibrate
from .report import report

DEFAULT_OUT = Path("reports/calibration")

DESCRIPTION = "Fit the passive model's free parameters to the paper's Table 2, held to the paper's facts."


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(
        prog="python -m aalc_gym.calibration", description=DESCRIPTION,
        epilog="To regenerate the package default: python -m aalc_gym.calibration --out aalc_gym/data",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help="directory for calibration.json and calibration.md")
    args = parser.parse_args(argv)
    print("fitting (facts enforced), leave-one-row-out and the trade-off map: about a minute ...", flush=True)
    result = calibrate()
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "calibration.json").write_text(json.dumps(result, indent=1) + "\n")
    (args.out / "calibration.md").write_text(report(result))
    print(f"RMS log error {result['rms_log_error']:.4f}, "
          f"rows 2-5 worst cell {result['max_abs_error_rows_2_5_pct']:.1f}%, "
          f"LOO RMS log error {result['loo_rms_log_error']:.4f}, {result['facts_held']} of {len(result['facts'])} "
          f"facts hold; wrote {args.out}/calibration.json and .md")
    return result
