"""The analytic causal reference (aalc_gym.causal, aalc_gym.envs.reference) against the env and the agents: a
given linear law simulated unclipped, the non-causal optimum against the clairvoyant bound's QP where nothing
binds, the measured channels' noise as the env draws it, and the probe LQR on those channels above the
all-sensor reference."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import aalc_gym
from aalc_gym import causal
from aalc_gym import causal_sensors as cs
from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.envs.linear_law import run_law
from aalc_gym.envs.reference import causal_reference, measured_sensors
from aalc_gym.presets import SEA_STATES
from aalc_gym.realisations import record_samples
from aalc_gym.table2 import RUNS
from aalc_gym.waves import encounter_frequency
from agents.controllers import clairvoyant
from agents.controllers.lqr import LQR, ProbeLQR, RateProbeLQR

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


def simulate_law(run, seeds, sea_time_s):
    """A probe-LQR-like law (the LQR's state feedback with the optimal causal law's probe taps halved) run
    through the env at row ``run`` in a sea 100 times lower, ``seeds`` episodes of ``sea_time_s``: checks each
    episode against the law's stationary cost on its waves and returns (the simulated costs, the analytic J)."""
    sim_env = gym.make(aalc_gym.ENV_IDS[0], max_duration_seconds=sea_time_s).unwrapped
    full_env = gym.make(aalc_gym.ENV_IDS[0], max_duration_seconds=sea_time_s).unwrapped
    full_env.reset(seed=0, options=options(run))
    model = full_env.control_model()
    problem = causal.from_control_model(model)
    k, _ = causal.lqr(problem)
    taps = 0.5 * causal.causal_optimum(problem).taps(200)
    analytic = causal.law_cost(problem, k, taps)
    on_record = causal.from_control_model(model, record_samples(model.max_steps, model.dt_s))
    assert causal.law_cost(on_record, k, taps) == pytest.approx(analytic, rel=1e-5)
    simulated = []
    for seed in range(seeds):
        result = run_law(sim_env, seed, options(run), k, taps, HS_SCALE, BURN_IN_STEPS)
        assert result["peak_command"] < 0.2 and result["contact_steps"] == 0
        full_env.reset(seed=seed, options=options(run))
        per_step = realised(full_env, lambda theta: causal.law_transfer(problem, k, taps, theta)[0],
                            full_env.max_steps)
        assert result["cost"] == pytest.approx(per_step[BURN_IN_STEPS:].mean(), rel=1e-4)
        simulated.append(result["cost"])
    return np.array(simulated), analytic


def test_law_cost_matches_one_unclipped_episode():
    """Row 1, one 300 s episode of :func:`simulate_law`: its simulated cost is the law's stationary cost on its
    waves to 1e-4, whose expectation over the phases (J on the record's harmonics) is the analytic J to 1e-5."""
    simulate_law(RUNS[0], 1, SEA_TIME_S)


@pytest.mark.slow  # 4 x 300 s of sea per row: about 5 s a row on one core
@pytest.mark.parametrize("run", RUNS, ids=lambda r: f"row{r.row}")
def test_law_cost_matches_unclipped_simulation(run):
    """:func:`simulate_law` at every row, 4 x 300 s (nothing clips: the reward's motion terms are scale-free,
    the effort is rescaled):

    * each episode's simulated cost equals the law's stationary cost on that episode's waves to 1e-4 (measured:
      2e-5; the records are float32 and the start has decayed in the 10 s burn-in);
    * the expectation of that cost over the phases, J on the record's own harmonics, is the analytic J on the
      fine grid to 1e-5 (measured: 1e-6);
    * so the mean of 4 x 290 s differs from the analytic J by the phases' sampling alone: per episode about 2.5%,
      so within 2% (measured: 0.0 to 0.4%)."""
    simulated, analytic = simulate_law(run, SEEDS, SEA_TIME_S)
    assert np.mean(simulated) == pytest.approx(analytic, rel=0.02)


def test_noncausal_optimum_matches_the_clairvoyant_qp():
    """The clairvoyant bound's QP over a 60 s episode with the command bounds widened (nothing binds): away from
    the episode's ends (5 s at each) its per-step cost equals that of the stationary non-causal optimal law on
    the same waves to 1e-4 (relative; measured 2.5e-6), and that law's expected cost over the record's harmonics
    is the analytic optimum on the fine grid to 1e-5."""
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


def test_measured_channels_carry_the_reference_noise():
    """The env with its sensors' documented noise (``sensor_noise_scale`` 1), 100 s of the passive craft: on every
    measured channel, sensed minus true is the bias plus white noise whose std (from the steps' differences)
    is the reference's noise_std for that channel to 6% (2000 samples)."""
    env = gym.make(aalc_gym.ENV_IDS[0], max_duration_seconds=100.0, sensor_noise_scale=1.0).unwrapped
    obs, info = env.reset(seed=3, options=options(RUNS[0]))
    model = env.control_model()
    index, scale = model.observation_index, model.observation_scale
    errors = []
    for _ in range(model.max_steps):
        sensed = np.r_[env.measured_state, obs[index["bow_accel"]] / scale[index["bow_accel"]],
                       obs[index["rel_bow_motion"]] / scale[index["rel_bow_motion"]]]
        true = np.r_[env.state, info["bow_accel_g"] * GRAVITY_M_S2, info["rel_bow_motion_m"]]
        errors.append(sensed - true)
        obs, _, _, _, info = env.step(np.zeros(model.n_compartments, np.float32))
    white = np.std(np.diff(np.array(errors), axis=0), axis=0) / np.sqrt(2)
    np.testing.assert_allclose(white, measured_sensors(model).noise_std, rtol=0.06)


def rate_law_taps(gain, n_x, model, steps=4000):
    """The taps on the measured channels of the rate-penalised probe LQR's law, unclipped: du_k = -G [x_k, eta_B
    history, u_{k-1}], u_k = u_{k-1} + du_k, so u_k = A u_{k-1} + v_k (A = I - G_u) with v the probe LQR's form,
    and the taps of u are those of v filtered by (I - A z^-1)^-1, cut at ``steps`` (A^steps below 1e-9)."""
    n_u = gain.shape[0]
    k, f, g_u = gain[:, :n_x], gain[:, n_x:-n_u].T, gain[:, -n_u:]
    a = np.eye(n_u) - g_u
    assert np.max(np.abs(np.linalg.matrix_power(a, steps))) < 1e-9
    v = cs.probe_law_taps(k, f, model.output_rows)
    taps = np.zeros((steps, *v.shape[1:]))
    taps[: len(v)] = v
    for j in range(1, steps):
        taps[j] += a @ taps[j - 1]
    return taps


@pytest.mark.parametrize("row", [1, pytest.param(2, marks=pytest.mark.slow), pytest.param(3, marks=pytest.mark.slow),
                                 pytest.param(4, marks=pytest.mark.slow), pytest.param(5, marks=pytest.mark.slow)])
def test_designs_on_the_noisy_channels_are_above_the_reference(row):
    """The comparison's linear classical designs (designed by the agents from the control model: the LQR, the
    probe LQR and the rate-penalised probe LQR with the weights tuned for each plant), their laws run unclipped
    on the measured channels with the documented white noise (the probe's eta_B from the probe less the
    measured bow motion, as they read it): each costs more than the all-sensor causal reference, which is
    above the same channels measured over all time and that above the non-causal optimum."""
    env = gym.make(aalc_gym.ENV_IDS[0]).unwrapped
    env.reset(seed=0, options=options(RUNS[row - 1]))
    model = env.control_model()
    reference = causal_reference(model)
    problem = causal.from_control_model(model)
    sensors = measured_sensors(model)
    lqr, probe = LQR(), ProbeLQR()
    rates = [RateProbeLQR.tuned(plant) for plant in ("ideal", "valve", "valve_slow")]
    for design in (lqr, probe, *rates):
        design.design([model])
    n_x = problem.n_x
    laws = [cs.probe_law_taps(lqr.gains[0], np.zeros((1, problem.n_u)), model.output_rows),
            cs.probe_law_taps(probe.gains[0][:, :n_x], probe.gains[0][:, n_x:].T, model.output_rows),
            *(rate_law_taps(rate.gains[0], n_x, model) for rate in rates)]
    costs = [cs.sensor_law_cost(problem, sensors, taps) for taps in laws]
    assert reference.noncausal_cost < reference.sensor_noncausal_cost < reference.cost < min(costs)
