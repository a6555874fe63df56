"""Golden trajectories of the env: every registered id and the action-path variants, recorded through
``gymnasium.make`` and ``gymnasium.make_vec`` under fixed seeds and a fixed seeded action sequence in
[-1.2, 1.2] (so that clipping acts), into ``golden_trajectories.npz`` next to this file.

    python -m tests.data.golden           # rewrite the reference (after an intended change of behaviour)
    python -m tests.data.golden --check   # fresh runs against the reference: byte-identical, or how far off

Each case keeps the observations (the reset's first), rewards, terminated/truncated flags and every info key
(nested ``reward_terms`` flattened as ``info.reward_terms.accel``; the vector env's ``_key`` masks included)
as produced. Keys missing at some steps (the reset keys, the vector env's autoreset step) add an
``@steps`` array of the steps that have them. tests/integration/test_golden.py compares with :func:`mismatches`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import aalc_gym

PATH = Path(__file__).with_name("golden_trajectories.npz")
SEED = 3
STEPS = 100
NUM_ENVS = 3
ACTION_RANGE = 1.2

CASES: dict[str, dict[str, Any]] = {}
"""Each case: the id, its extra constructor arguments, and whether it runs the vector env."""
for _env_id in aalc_gym.ENV_IDS:
    for _vector in (False, True):
        CASES[f"{_env_id.split('/')[1]}.{'vector' if _vector else 'single'}"] = {
            "env_id": _env_id, "kwargs": {}, "vector": _vector}
for _vector in (False, True):
    _kind = "vector" if _vector else "single"
    CASES[f"rate_limited.{_kind}"] = {"env_id": aalc_gym.ENV_IDS[0], "kwargs": {"rate_limit_pa_s": 4000.0},
                                      "vector": _vector}
    CASES[f"four_compartments.{_kind}"] = {"env_id": aalc_gym.ENV_IDS[1], "kwargs": {"n_compartments": 4},
                                           "vector": _vector}
    # 50-step episodes: the run crosses the truncations, the single env's resets and the vector autoresets
    CASES[f"short_episodes.{_kind}"] = {"env_id": aalc_gym.ENV_IDS[1],
                                        "kwargs": {"max_duration_seconds": 2.5, "max_episode_steps": 50},
                                        "vector": _vector}
CASES["one_compartment.single"] = {"env_id": aalc_gym.ENV_IDS[0], "kwargs": {"n_compartments": 1}, "vector": False}
CASES["history.single"] = {"env_id": aalc_gym.ENV_IDS[0], "kwargs": {"history_steps": 4}, "vector": False}

TOLERANCE = 1e-5
"""Largest difference, as a fraction of each channel's scale (its largest magnitude in the reference).

The waves are synthesised in float32 (cos, sin and the inverse FFT: :func:`aalc_gym.realisations.synthesise`),
whose last bits differ between machines (SIMD paths of the float32 transcendentals, FFT kernels with or without
FMA). One record value sums the harmonics' contributions, each rounded to float32 (relative 6e-8), so it
differs by a few 1e-7 of its scale; the float64 state is a stable linear recursion driven by those values,
so its channels differ by the same order, and the float32 observations additionally by their rounding
(6e-8). 1e-5 is then a factor of ten or more above that noise, and far below what a change of the dynamics
moves: an action changed by 1e-3 at one step moves the next pressures by 4e-4 of dp_max (the lag's
1 - exp(-dt / tau) = 0.39). Flags (contact, truncated), strings and integers compare exactly, which holds as
long as no reference step lies within the tolerance of the contact threshold (the test checks that margin)."""


def actions(case: dict[str, Any], steps: int = STEPS) -> np.ndarray:
    """(steps, NUM_ENVS or 1, n) float32: the case's fixed, seeded action sequence in [-1.2, 1.2]."""
    n = case["kwargs"].get("n_compartments", 2)
    shape = (steps, NUM_ENVS if case["vector"] else 1, n)
    return np.random.default_rng(0).uniform(-ACTION_RANGE, ACTION_RANGE, shape).astype(np.float32)


def rollout(case: dict[str, Any], action_sequence: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """One run of ``case`` under ``action_sequence`` (default :func:`actions`), as the reference holds it: the
    resets (``reset.obs``, ``reset.info.*`` and the steps they follow, ``reset@steps``: the single env is reset
    when truncated, as a user would) and the steps (``obs``, ``reward``, flags, ``info.*``)."""
    a = actions(case) if action_sequence is None else action_sequence
    vector = case["vector"]
    if vector:
        env = gym.make_vec(case["env_id"], num_envs=NUM_ENVS, vectorization_mode="vector_entry_point",
                           **case["kwargs"])
    else:
        env = gym.make(case["env_id"], **case["kwargs"])
    resets = [(0, *env.reset(seed=SEED))]
    steps: list[tuple] = []
    for t, action in enumerate(a):
        steps.append(env.step(action if vector else action[0]))
        if not vector and (steps[-1][2] or steps[-1][3]):  # the next episode continues the generator
            resets.append((t + 1, *env.reset()))
    env.close()
    record = {"reset@steps": np.array([r[0] for r in resets], np.int16), "reset.obs": np.array([r[1] for r in resets])}
    record.update(_stack([_flatten(r[2], "reset.info") for r in resets]))
    for i, field in enumerate(("obs", "reward", "terminated", "truncated")):
        record[field] = np.array([s[i] for s in steps])
    record.update(_stack([_flatten(s[4], "info") for s in steps]))
    return record


def _flatten(info: dict[str, Any], prefix: str) -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in info.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f"{prefix}.{key}"))
        elif value is None:
            raise ValueError(f"{prefix}.{key} is None: the golden cases use irregular seas")
        else:
            flat[f"{prefix}.{key}"] = value
    return flat


def _stack(infos: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Each key's values over the entries that have it, and their ``@steps`` where some lack it."""
    out: dict[str, np.ndarray] = {}
    for key in dict.fromkeys(k for info in infos for k in info):
        steps = [t for t, info in enumerate(infos) if key in info]
        out[key] = np.array([infos[t][key] for t in steps])
        if len(steps) < len(infos):
            out[key + "@steps"] = np.array(steps, np.int16)
    return out


def record_all() -> dict[str, np.ndarray]:
    """Every case's rollout, keyed ``case/field``."""
    return {f"{name}/{field}": value for name, case in CASES.items() for field, value in rollout(case).items()}


def load() -> dict[str, dict[str, np.ndarray]]:
    """The reference by case (no pickles)."""
    with np.load(PATH, allow_pickle=False) as data:
        cases: dict[str, dict[str, np.ndarray]] = {}
        for key in data.files:
            name, field = key.split("/", 1)
            cases.setdefault(name, {})[field] = data[key]
    return cases


def mismatches(reference: dict[str, np.ndarray], actual: dict[str, np.ndarray],
               tolerance: float = TOLERANCE) -> list[str]:
    """What differs between two rollouts: keys, shapes, dtypes, exact fields, and floats further apart than
    ``tolerance`` times their channel's scale (:data:`TOLERANCE`); empty if they agree."""
    problems = []
    if set(reference) != set(actual):
        problems.append(f"keys differ: {sorted(set(reference) ^ set(actual))}")
    for key in sorted(set(reference) & set(actual)):
        r, a = reference[key], actual[key]
        if r.shape != a.shape or r.dtype != a.dtype:
            problems.append(f"{key}: {a.dtype}{a.shape} != reference {r.dtype}{r.shape}")
        elif r.dtype.kind != "f":
            if not np.array_equal(r, a):
                problems.append(f"{key}: differs at {np.argwhere(r != a)[:3].tolist()}")
        else:
            channels = r.reshape(len(r), -1) if r.ndim > 1 else r[:, None]
            scale = np.abs(channels).max(axis=0)  # per channel
            error = np.abs(a.reshape(channels.shape) - channels) / np.where(scale > 0, scale, 1.0)
            if not error.max(initial=0.0) <= tolerance:
                problems.append(f"{key}: off by {error.max():.3g} of its scale (tolerance {tolerance:g})")
    return problems


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--check", action="store_true", help="compare fresh runs with the reference instead")
    args = p.parse_args(argv)
    if not args.check:
        np.savez_compressed(PATH, **record_all())
        print(f"wrote {PATH} ({PATH.stat().st_size:,} bytes, {len(CASES)} cases)")
        return
    reference, failed = load(), False
    for name, case in CASES.items():
        fresh = rollout(case)
        identical = fresh.keys() == reference[name].keys() and all(
            fresh[k].dtype == reference[name][k].dtype and fresh[k].tobytes() == reference[name][k].tobytes()
            for k in fresh)
        problems = mismatches(reference[name], fresh)
        failed |= bool(problems)
        print(f"{name:28s} " + ("byte-identical" if identical else "; ".join(problems) or "within tolerance"))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
