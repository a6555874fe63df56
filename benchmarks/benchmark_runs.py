"""The benchmark's stored run folders (``agents/benchmark/<plant>/<algo>_seed<k>``, as ``leaderboard.py --retrain``
writes them) and its learned entries, read by ``leaderboard.py`` and ``learning_curves.py``."""

from __future__ import annotations

from pathlib import Path

from agents.runs.run_folder import read_status

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "agents" / "benchmark"
ALGORITHMS = ("ppo", "sac", "tqc", "crossq", "ppo_lstm", "dagger", "imitation_ppo", "ppo_tuned", "sac_tuned",
              "tqc_tuned", "crossq_tuned", "ppo_lstm_tuned", "ppo_heldin", "ppo_long", "tqc_tuned_long",
              "sac_tuned_sbx", "tqc_tuned_sbx", "ppo_jax", "ppo_tuned_jax")
"""The learned entries: an algorithm's shipped configuration (``train.py --algo ALGO``) on the plant's training id;
``imitation_ppo``, DAgger of a classical design (:data:`leaderboard.DAGGER`; ``python -m
agents.training.imitation``, into ``RUNS/<plant>/dagger_seed<k>``) then PPO from its policy
(``agents/finetune.yaml``) for the rest of the budget; ``dagger``, that DAgger stage alone; ``ALGO_tuned``, its
hyperparameters tuned by ``python -m agents.training.tune`` (``agents/tuned/ALGO.yaml``); ``ALGO_heldin``, its
shipped configuration on :data:`leaderboard.HELD_IN_ID` (the ideal plant only); ``ENTRY_long``, entry ``ENTRY`` for
:data:`leaderboard.LONG_BUDGET_S` and :data:`leaderboard.LONG_FACTOR` times its cap of steps (the longer learning
curves); ``ENTRY_sbx``, entry ``ENTRY`` (SAC or TQC) trained by SBX (``--library sbx``); ``ENTRY_jax``, entry
``ENTRY`` (PPO) compiled end to end on the JAX env (``--library jax``)."""


def learned_runs(plant: str, runs: Path) -> dict[str, list[Path]]:
    """algorithm -> its complete run folders ``runs/<plant>/<algo>_seed<k>``, seeds in order."""
    out: dict[str, list[Path]] = {}
    for algo in ALGORITHMS:
        folders = sorted((runs / plant).glob(f"{algo}_seed*"), key=lambda p: int(p.name.rsplit("seed", 1)[1]))
        done = [f for f in folders if (read_status(f) or {}).get("status") == "complete"]
        if done:
            out[algo] = done
    return out
