"""A fixed linear law run through the env, unclipped: the simulated counterpart of :func:`aalc_gym.causal.law_cost`.

The law u_k = -K x_k - sum_j F_j eta_B,k-j acts on the true state and the probe's wave elevation (probe minus
the inertial bow motion), as the probe LQR does. The craft is linear in the command and the waves, so a run
in a sea ``hs_scale`` times lower (where the command stays far inside the actuator's range) gives the
unclipped cost in the full sea: the reward's motion terms are normalised by the passive sigmas, which scale
with Hs, and the effort term scales with Hs^2 (docs/model.md section 12). Where the lowered sea's passive
sigmas fall below the reward's floor (:data:`~aalc_gym.envs.task.STD_FLOOR`, e.g. Hs 0.0067 m), the motion terms
are brought back to the passive sigmas' normalisation.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..batch_setup import CraftArrays, bow_sigmas


def run_law(env: Any, seed: int, options: dict, state_gain: np.ndarray, probe_taps: np.ndarray,
            hs_scale: float = 1.0, burn_in_steps: int = 0) -> dict[str, float]:
    """Run one episode of ``env`` (a :class:`~aalc_gym.envs.JeffBEnv`, its ``max_duration_seconds`` the run's
    length) from ``seed`` and reset ``options`` (whose ``hs_m`` is multiplied by ``hs_scale``) under the law
    (``state_gain`` K (n_u, n_x), ``probe_taps`` F (p, n_u)); the steps after ``burn_in_steps`` are scored.

    Returns the cost in the unscaled sea, ``cost`` = -(accel + motion + effort / hs_scale^2) per step (the
    contact term left out), its ``accel``, ``motion`` and ``effort`` parts, ``contact_steps`` (steps with bow
    contact) and ``peak_command`` (the largest |u| run, which the actuator clips beyond 1).
    """
    opts = dict(options, hs_m=options["hs_m"] * hs_scale)
    obs, _ = env.reset(seed=seed, options=opts)
    e = env.unwrapped
    model = e.control_model()
    index = model.observation_index["rel_bow_motion"]
    scale, bow = model.observation_scale[index], model.output_rows[1]
    history = np.zeros(probe_taps.shape[0])
    totals = dict.fromkeys(("accel", "motion", "effort"), 0.0)
    contacts, peak, scored = 0, 0.0, 0
    for k in range(e.max_steps):
        state = e.state
        history = np.roll(history, 1)
        history[0] = obs[index] / scale - state @ bow
        u = -state_gain @ state - probe_taps.T @ history
        peak = max(peak, float(np.max(np.abs(u))))
        obs, _, _, truncated, info = env.step(u.astype(np.float32))
        if k >= burn_in_steps:
            scored += 1
            contacts += bool(info["contact"])
            for name in totals:
                totals[name] += info["reward_terms"][name]
        if truncated:
            break
    parts = {name: -value / scored for name, value in totals.items()}
    parts["effort"] /= hs_scale**2
    true = e.control_model(true_plant=True)  # the reward's normalisation: the true craft's sigmas, floored
    floored = np.array(true.passive_std) / bow_sigmas(CraftArrays.of([true.passive]), true.sea)[0]
    parts["accel"] *= floored[0] ** 2
    parts["motion"] *= floored[1] ** 2
    return {"cost": sum(parts.values()), **parts, "contact_steps": contacts, "peak_command": peak}
