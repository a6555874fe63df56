"""The analytic causal reference (aalc_gym.causal) against the env: a given linear law simulated unclipped, and
the non-causal optimum against the clairvoyant bound's QP where nothing binds."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym
from aalc_gym import causal
from aalc_gym.envs.linear_law import run_law
from aalc_gym.presets import SEA_STATES
from aalc_gym.realisations import record_samples
from aalc_gym.table2 import RUNS
from aalc_gym.waves import encounter_frequency

SEA_TIME_S = 300.0
SEEDS = 4
BURN_IN_STEPS = 200  # 10 s: the closed loop's start from the passive state has decayed
HS_SCALE = 0.01


def options(run):
    return {"speed_kn": run.speed_kn, "condition": run.condition, "hs_m": run.hs_m,
            "tp_s": SEA_STATES[run.sea_state][1]}


def realised(env, transfer_of, steps):
    """The stationary per-step cost of a law on the waves of the episode ``env`` was just reset to."""
    model, waves = env.control_model(), env.waves
    omega_e = encounter_frequency(waves.omega_rad_s, model.passive.speed_m_s)
    v = causal.wave_vectors(model.passive, model.discrete, omega_e)
    return causal.realised_cost(transfer_of(omega_e * model.dt_s), v, model.dt_s, omega_e, waves.amplitude_m,
                                waves.phase_rad, steps)


@pytest.mark.slow  # 4 x 300 s of sea per row: about 5 s a row on one core
@pytest.mark.parametrize("run", RUNS, ids=lambda r: f"row{r.row}")
def test_law_cost_matches_unclipped_simulation(run):
    """A probe-LQR-like law (the LQR's state feedback with the optimal causal law's probe taps halved) run
    through the env in a sea 100 times lower (commands far inside the actuator's range; the reward's motion
    terms are scale-free, the effort is rescaled):

    * each episode's simulated cost equals the law's stationary cost on that episode's waves to 1e-4 (measured:
      2e-5; the records are float32 and the start has decayed in the 10 s burn-in);
    * the expectation of that cost over the phases, J on the record's own harmonics, is the analytic J on the
      fine grid to 1e-5 (measured: 1e-6);
    * so the mean of 4 x 290 s differs from the analytic J by the phases' sampling alone: per episode about 2.5%,
      so within 2% (measured: 0.0 to 0.4%)."""
    sim_env = gym.make(aalc_gym.ENV_IDS[0], max_duration_seconds=SEA_TIME_S).unwrapped
    full_env = gym.make(aalc_gym.ENV_IDS[0], max_duration_seconds=SEA_TIME_S).unwrapped
    full_env.reset(seed=0, options=options(run))
    model = full_env.control_model()
    problem = causal.from_control_model(model)
    k, _ = causal.lqr(problem)
    taps = 0.5 * causal.causal_optimum(problem).taps(200)
    analytic = causal.law_cost(problem, k, taps)
    on_record = causal.from_control_model(model, record_samples(model.max_steps, model.dt_s))
    assert causal.law_cost(on_record, k, taps) == pytest.approx(analytic, rel=1e-5)
    simulated = []
    for seed in range(SEEDS):
        result = run_law(sim_env, seed, options(run), k, taps, HS_SCALE, BURN_IN_STEPS)
        assert result["peak_command"] < 0.2 and result["contact_steps"] == 0
        full_env.reset(seed=seed, options=options(run))
        per_step = realised(full_env, lambda theta: causal.law_transfer(problem, k, taps, theta)[0],
                            full_env.max_steps)
        assert result["cost"] == pytest.approx(per_step[BURN_IN_STEPS:].mean(), rel=1e-4)
        simulated.append(result["cost"])
    assert np.mean(simulated) == pytest.approx(analytic, rel=0.02)


def test_noncausal_optimum_matches_the_clairvoyant_qp():
    """The clairvoyant bound's QP over a 60 s episode with the command bounds widened (nothing binds): away from
    the episode's ends (5 s at each) its per-step cost equals that of the stationary non-causal optimal law on
    the same waves to 1e-4 (relative; measured 2.5e-6), and that law's expected cost over the record's harmonics
    is the analytic optimum on the fine grid to 1e-5."""
    clairvoyant = pytest.importorskip("agents.controllers.clairvoyant")
    env = gym.make(aalc_gym.ENV_IDS[0], max_duration_seconds=60).unwrapped
    run = RUNS[0]
    env.reset(seed=0, options=options(run))
    problem = causal.from_control_model(env.control_model(true_plant=True), 256)
    for seed in range(2):
        env.reset(seed=seed, options=options(run))
        model = env.control_model(true_plant=True)
        wide = dataclasses.replace(model, command_lower=np.full_like(model.command_lower, -1e6),
                                   command_upper=np.full_like(model.command_upper, 1e6))
        plan = clairvoyant.plan(wide, clairvoyant.passive_outputs(env, model.max_steps))
        assert np.max(np.abs(plan.commands)) < 1e5
        _, scale, effort = model.cost_rows()
        qp = ((plan.outputs * scale) ** 2).sum(axis=1) + effort * (plan.commands**2).sum(axis=1)
        law = realised(env, lambda theta: causal.noncausal_transfer(problem, theta), model.max_steps)
        window = slice(100, -100)
        assert qp[window].mean() == pytest.approx(law[window].mean(), rel=1e-4)
    # the expectation over the phases (the record's harmonics) is the analytic optimum on the fine grid
    on_record = causal.from_control_model(model, record_samples(model.max_steps, model.dt_s))
    fine = causal.from_control_model(model)
    assert causal.noncausal_optimum(on_record) == pytest.approx(causal.noncausal_optimum(fine), rel=1e-5)
