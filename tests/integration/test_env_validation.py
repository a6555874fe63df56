"""The validation triangle of docs/model.md section 10: discrete time vs frequency domain vs impulse response."""

import numpy as np
import pytest

from aalc_gym.actuators import Actuators
from aalc_gym.constants import GRAVITY_M_S2, knots_to_m_s
from aalc_gym.envs import JeffBEnv
from aalc_gym.frequency_response import impulse_response
from aalc_gym.presets import SEA_STATES, passive_model
from aalc_gym.state_space import continuous_model, discretise
from aalc_gym.waves import Sea, wave_frequency

TABLE2 = [  # (speed kn, condition, Hs m, sea state): the paper's Table 2 rows
    (30.0, "lcg_fwd_5pct", 0.75, 2),
    (30.0, "design", 1.01, 3),
    (30.0, "design", 1.98, 4),
    (40.0, "design", 0.67, 2),
    (40.0, "overweight", 0.67, 2),
]


@pytest.mark.parametrize("speed_kn", [30.0, 40.0])
def test_discrete_impulse_response_matches_fourier_route(speed_kn):
    model = passive_model(speed_kn)
    dt = 0.05
    discrete = discretise(continuous_model(model, Actuators()), dt)
    t_ref, h_ref = impulse_response(model.equations, dt_s=0.005, duration_s=40.0)
    n = 200  # 10 s
    for j in range(2):  # unit impulse in heave force (N s) and in pitch moment (N m s)
        x = np.zeros(discrete.phi.shape[0])
        x[2:4] = np.linalg.inv(model.equations.mass)[:, j]  # velocity jump of an impulse
        history = []
        for _ in range(n):
            history.append(x[:2].copy())
            x = discrete.phi @ x
        history = np.array(history)
        t = dt * np.arange(n)
        for i in range(2):
            ref = np.interp(t, t_ref, h_ref[:, i, j])
            np.testing.assert_allclose(history[:, i], ref, atol=0.02 * np.abs(ref).max(), rtol=0)


def harmonic_fit(t, y, omega):
    """Complex amplitude c of y = Re[c e^{i omega t}] by least squares."""
    basis = np.stack([np.cos(omega * t), -np.sin(omega * t)], axis=1)
    (re, im), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return re + 1j * im


@pytest.mark.parametrize("omega_e", [1.0, 2.0, 3.0, 3.75, 5.0, 8.0])
def test_regular_wave_steady_state_matches_wave_frf(omega_e):
    speed_kn = 40.0
    omega = float(wave_frequency(omega_e, knots_to_m_s(speed_kn)))
    wavelength = 2 * np.pi * GRAVITY_M_S2 / omega**2
    height = 0.70
    env = JeffBEnv(speed_kn=speed_kn, max_duration_seconds=20.0)
    env.reset(seed=0, options={"waves": "regular", "wave_height_m": height, "wavelength_m": wavelength})
    records = {"heave_m": [], "pitch_deg": [], "bow_accel_g": [], "rel_bow_motion_m": []}
    for _ in range(env.max_steps):
        _, _, _, _, info = env.step(np.zeros(2))
        for key in records:
            records[key].append(info[key])
    t = env.dt_s * np.arange(1, env.max_steps + 1)
    frf = passive_model(speed_kn).wave_frf(np.array([omega]))
    expected = {
        "heave_m": frf.heave[0],
        "pitch_deg": frf.pitch[0] * 180 / np.pi,
        "bow_accel_g": frf.bow_accel[0] / GRAVITY_M_S2,
        "rel_bow_motion_m": frf.rel_bow_motion[0],
    }
    for key, value in expected.items():
        got = harmonic_fit(t, np.array(records[key]), omega_e) / (height / 2)
        assert abs(got) == pytest.approx(abs(value), rel=0.01), key
        assert abs(np.degrees(np.angle(got / value))) < 2.0, key


def test_regular_wave_of_figs_14_15_nearly_touches():
    """Paper Figs. 14-15 (40 kn, lambda/L = 2.02, 0.70 m): the bow comes close to the water, without contact."""
    env = JeffBEnv(speed_kn=40.0, max_duration_seconds=20.0)
    _, info = env.reset(seed=0, options={"waves": "regular", "wave_height_m": 0.70, "wavelength_m": 2.02 * 24.3})
    gaps = []
    for _ in range(env.max_steps):
        _, _, _, _, info = env.step(np.zeros(2))
        gaps.append(env.clearance_m - info["rel_bow_motion_m"])
    assert min(gaps) > 0
    assert min(gaps) < 0.5 * env.clearance_m


@pytest.mark.slow
@pytest.mark.parametrize(("speed_kn", "condition", "hs_m", "sea_state"), TABLE2)
def test_long_irregular_records_match_frequency_domain(speed_kn, condition, hs_m, sea_state):
    sea = Sea(hs_m, SEA_STATES[sea_state][1])
    expected = passive_model(speed_kn, condition).significant_values(sea)
    env = JeffBEnv(speed_kn=speed_kn, condition=condition, max_duration_seconds=1200.0)
    for seed in (0, 1, 2):
        env.reset(seed=seed, options={"hs_m": sea.hs_m, "tp_s": sea.tp_s})
        heave, pitch, accel = (np.empty(env.max_steps) for _ in range(3))
        for k in range(env.max_steps):
            _, _, _, _, info = env.step(np.zeros(2))
            heave[k], pitch[k], accel[k] = info["heave_m"], info["pitch_deg"], info["bow_accel_g"]
        for name, record in (("heave_m", heave), ("pitch_deg", pitch), ("bow_accel_g", accel)):
            assert 4 * record.std() == pytest.approx(expected[name], rel=0.05), (name, seed)
