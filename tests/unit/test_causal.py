"""The analytic causal reference (aalc_gym.causal): its factorisations and the ordering of its costs."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym
from aalc_gym import causal
from aalc_gym.envs.sensors import TYPICAL_NOISE
from aalc_gym.presets import SEA_STATES
from aalc_gym.table2 import RUNS

ROWS = {run.row: run for run in RUNS}


def row_model(row: int, **env_kwargs):
    """The control model of Table 2 row ``row`` (basin Hs, the sea state's Tp) and the reset options."""
    run = ROWS[row]
    options = {"speed_kn": run.speed_kn, "condition": run.condition, "hs_m": run.hs_m,
               "tp_s": SEA_STATES[run.sea_state][1]}
    env = gym.make(aalc_gym.ENV_IDS[0], **env_kwargs).unwrapped
    env.reset(seed=0, options=options)
    return env.control_model(), options


@pytest.fixture(scope="module", params=[1, 4])
def problem(request):
    return causal.from_control_model(row_model(request.param)[0], 2**14)


def test_passive_cost_is_one(problem):
    """The reward's sigmas are the passive craft's (integrated on their own grid): its J is 1 to 0.2%."""
    assert problem.passive_cost() == pytest.approx(1.0, abs=2e-3)


def test_spectral_factor_identity(problem):
    """|L|^2 = Phi_yy to rounding, L causal (its impulse response at negative lags below 1e-5 of its peak: the
    circular grid's wrap of its tail) and minimum phase (1 / L causal too)."""
    spectrum = problem.probe_spectrum(causal.PROBE_NOISE_M)
    factor = causal.spectral_factor(spectrum)
    np.testing.assert_allclose(np.abs(factor) ** 2, spectrum, rtol=1e-10)
    n = spectrum.size
    for f in (factor, 1 / factor):
        impulse = np.fft.ifft(f)
        assert np.max(np.abs(impulse[n // 2 + 1 :])) < 1e-5 * np.max(np.abs(impulse))


def test_riccati_factor_identity(problem):
    """M^* M = G^* G on the grid (the return-difference identity of the LQR's Riccati solution)."""
    g, _ = problem.outputs()
    m = causal.control_factor(problem)
    lhs = np.conj(np.swapaxes(m, 1, 2)) @ m
    rhs = np.conj(np.swapaxes(g, 1, 2)) @ g
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-9 * np.max(np.abs(rhs)))


def test_optimum_is_reached_by_its_own_law(problem):
    """The Wiener-Hopf law's impulse response, truncated to 100 s and evaluated as a given law on the same noisy
    probe, costs the optimum's J (an independent evaluation of the formula J_nc + mean |[T]_-|^2)."""
    optimum = causal.causal_optimum(problem)
    law = causal.law_cost(problem, None, optimum.taps(2000), optimum.probe_noise_m)
    assert law == pytest.approx(optimum.cost, rel=1e-4)


def test_reference_between_bound_and_causal_laws(problem):
    """non-causal (every wave known) <= non-causal on the probe <= causal optimum <= every causal law on the
    same probe: the optimum's own law cut short, perturbed, and the probe LQR-like laws of the state feedback
    with those taps; the reference tightens as the noise floor falls."""
    optimum = causal.causal_optimum(problem)
    bound = causal.noncausal_optimum(problem)
    assert bound <= optimum.noncausal_cost < optimum.cost < problem.passive_cost()
    rng = np.random.default_rng(1)
    taps = optimum.taps(400)
    gain, _ = causal.lqr(problem)
    laws = [(None, optimum.taps(60)), (None, taps * 0.9), (None, taps + 0.02 * rng.standard_normal(taps.shape)),
            (gain, None), (0.5 * gain, taps)]
    for k, f in laws:
        assert causal.law_cost(problem, k, f, optimum.probe_noise_m) > optimum.cost
    finer = causal.causal_optimum(problem, causal.PROBE_NOISE_M / 10)
    assert bound < finer.cost < optimum.cost


def test_default_noise_floor_is_the_documented_probe_noise():
    assert causal.PROBE_NOISE_M == TYPICAL_NOISE["rel_bow_motion_m"][0]


def test_bad_inputs():
    model, _ = row_model(1)
    problem = causal.from_control_model(model, 256)
    with pytest.raises(ValueError, match="probe_noise_m"):
        causal.causal_optimum(problem, 0.0)
    with pytest.raises(ValueError, match="unstable"):
        causal.law_cost(problem, -50 * np.ones((problem.n_u, problem.n_x)))
    with pytest.raises(ValueError, match="state_gain"):
        causal.law_cost(problem, np.ones((3, 3)))
    with pytest.raises(ValueError, match="n must be"):
        causal.from_control_model(model, 10)
    with pytest.raises(ValueError, match="even"):
        causal.causal_optimum(causal.from_control_model(model, 255))
    with pytest.raises(ValueError, match="regular wave"):
        causal.from_control_model(dataclasses.replace(model, sea=None))
