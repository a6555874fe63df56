"""The paper's must-show facts measured through the environment itself: regular head waves, zero action
(docs/model.md section 9; the frequency-domain figures are in test_facts.py)."""

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym  # noqa: F401  (registers the ids)
from aalc_gym.craft import REFERENCE_LENGTH_M

ENV_ID = "aalc_gym/JeffB-v1"


def regular(env, height_m: float, wavelength_ratio: float, seconds: float, action=None):
    """Run ``env`` passive (or with ``action(k)``) in a regular wave; returns the step infos."""
    env.reset(seed=0, options={"waves": "regular", "wave_height_m": height_m,
                               "wavelength_m": wavelength_ratio * REFERENCE_LENGTH_M})
    infos = []
    for k in range(int(round(seconds / env.unwrapped.dt_s))):
        u = np.zeros(env.action_space.shape, np.float32) if action is None else action(k)
        infos.append(env.step(u)[4])
    return infos


def touches(env, height_m: float, wavelength_ratio: float) -> bool:
    return any(i["contact"] for i in regular(env, height_m, wavelength_ratio, 8.0))


def onset_m(env, wavelength_ratio: float, low: float = 0.3, high: float = 2.5, tol: float = 0.001) -> float:
    """Smallest regular-wave height (m) at which the passive bow touches the water, by bisection."""
    while high - low > tol:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if touches(env, mid, wavelength_ratio) else (mid, high)
    return 0.5 * (low + high)


def test_worst_case_bow_contact_onset_at_40_kn():
    """No contact below 0.63-0.77 m of any length (lambda/L 1-6), the worst case at lambda/L 1.5-2.5."""
    env = gym.make(ENV_ID, speed_kn=40.0, dt_s=0.01, max_duration_seconds=8.0)
    coarse = np.arange(1.0, 6.01, 0.25)
    onsets = np.array([onset_m(env, r, tol=0.01) for r in coarse])
    best = coarse[np.argmin(onsets)]
    fine = np.arange(best - 0.2, best + 0.21, 0.05)
    fine_onsets = np.array([onset_m(env, r) for r in fine])
    worst_m, worst_ratio = fine_onsets.min(), fine[np.argmin(fine_onsets)]
    assert 0.63 <= worst_m <= 0.77
    assert 1.5 <= worst_ratio <= 2.5
    assert onsets.min() >= worst_m - 0.01  # the coarse scan found no lower onset elsewhere


@pytest.mark.parametrize("speed_kn", [30.0, 40.0])
def test_free_pitch_period_after_a_pressure_pulse(speed_kn):
    """A 0.05 s pitching-moment pulse (fore compartments up, aft down), then zero action, in a negligible wave:
    the free pitch oscillation has a 1.85-2.15 s period."""
    env = gym.make(ENV_ID, speed_kn=speed_kn, dt_s=0.01, max_duration_seconds=10.0)
    pulse = np.array([1, -1], np.float32)
    infos = regular(env, 1e-6, 2.0, 10.0, lambda k: pulse if k < 5 else np.zeros(2, np.float32))
    t = np.array([i["time_s"] for i in infos])
    pitch = np.array([i["pitch_deg"] for i in infos])
    keep = t > 0.3  # after the pulse and the actuator lag
    t, pitch = t[keep], pitch[keep]
    i = np.flatnonzero(np.sign(pitch[1:]) != np.sign(pitch[:-1]))[:5]
    crossings = t[i] - pitch[i] * (t[i + 1] - t[i]) / (pitch[i + 1] - pitch[i])
    period = 2 * np.mean(np.diff(crossings))
    assert 1.85 <= period <= 2.15


@pytest.mark.parametrize("speed_kn", [30.0, 40.0])
@pytest.mark.parametrize("ratio", [5.0, 10.0])
def test_long_waves_contoured(speed_kn, ratio):
    """Heave RAO >= 0.95 at lambda/L = 5 and 10: (max - min) / 2 of the heave over 20 s over the amplitude."""
    env = gym.make(ENV_ID, speed_kn=speed_kn, max_duration_seconds=20.0)
    height = 0.5
    heave = np.array([i["heave_m"] for i in regular(env, height, ratio, 20.0)])
    rao = (heave.max() - heave.min()) / height
    assert 0.95 <= rao <= 1.1
