"""The batched episode set-up (aalc_gym.batch_setup, the env's draw_episodes) against the one-craft routes it
replaces: scipy's matrix exponential of each craft, the wave FRFs and the full-state wave input, the spectral
significant values, and the per-set-up FFT synthesis."""

import numpy as np
import pytest
from scipy.linalg import expm

from aalc_gym.actuators import Actuators
from aalc_gym.batch_setup import CraftArrays, bow_sigmas, discretise_many, motion_frf, wave_transfers
from aalc_gym.constants import GRAVITY_M_S2
from aalc_gym.envs.episode import draw_episodes, episode_setup
from aalc_gym.envs.settings import EnvSettings
from aalc_gym.envs.stepper import BatchStepper, record_gain
from aalc_gym.parameters import ModelParameters
from aalc_gym.presets import passive_model, sea_state
from aalc_gym.realisations import harmonic_grid, record_samples, synthesise, synthesise_many
from aalc_gym.state_space import continuous_model
from aalc_gym.waves import Sea

DT_S = 0.05
CONDITIONS = ("design", "lcg_fwd_5pct", "overweight")


def crafts(n: int, seed: int = 0, drawn: bool = False):
    """``n`` passive models at speeds spread over 25-50 kn (both ends included), every condition, and with
    ``drawn`` each off the nominal model by a drawn deviation."""
    rng = np.random.default_rng(seed)
    speeds = np.concatenate([[25.0, 50.0], rng.uniform(25.0, 50.0, n - 2)])
    parameters = [ModelParameters.draw(rng) if drawn else ModelParameters() for _ in range(n)]
    return [passive_model(float(v), CONDITIONS[i % 3], p)
            for i, (v, p) in enumerate(zip(speeds, parameters, strict=True))]


@pytest.mark.parametrize("n_compartments", [1, 2, 4])
def test_batched_discretisation_is_scipy_expm_of_each_craft(n_compartments):
    models = crafts(40, drawn=True)
    actuators = Actuators(n_compartments)
    conts = [continuous_model(m, actuators) for m in models]
    phi, gamma = discretise_many(conts, DT_S)
    for c, p, g in zip(conts, phi, gamma, strict=True):
        n = c.n_states
        block = np.zeros((n + n_compartments,) * 2)
        block[:n, :n], block[:n, n:] = c.a, c.b_u
        e = expm(block * DT_S)
        np.testing.assert_array_equal(p, e[:n, :n])
        np.testing.assert_array_equal(g, e[:n, n:])
    with pytest.raises(ValueError, match="dt_s"):
        discretise_many(conts, 0.0)


def test_motion_frf_is_the_wave_frf_of_each_craft():
    models = crafts(12, drawn=True)
    omega = np.linspace(0.2, 6.0, 301)
    we, force, motion = motion_frf(CraftArrays.of(models), omega)
    for i, m in enumerate(models):
        frf = m.wave_frf(omega)
        np.testing.assert_allclose(we[i], frf.omega_e_rad_s, rtol=1e-15)
        np.testing.assert_allclose(force[i], frf.force, rtol=1e-13)
        for j, name in enumerate(("heave", "pitch")):
            ref = getattr(frf, name)
            np.testing.assert_allclose(motion[i, :, j], ref, rtol=0, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("sea", [sea_state(2), sea_state(3), sea_state(4), Sea(1.2, 4.0, "jonswap"), Sea(0.5, 12.0)])
def test_bow_sigmas_are_the_significant_values_over_four(sea):
    models = crafts(30, seed=1, drawn=True)
    sigmas = bow_sigmas(CraftArrays.of(models), sea)
    for m, (sigma_a, sigma_s) in zip(models, sigmas, strict=True):
        sig = m.significant_values(sea)
        assert sigma_a == pytest.approx(sig["bow_accel_g"] * GRAVITY_M_S2 / 4, rel=1e-13)
        assert sigma_s == pytest.approx(sig["rel_bow_motion_m"] / 4, rel=1e-13)


def test_wave_transfers_are_the_full_state_solve_of_each_craft():
    """The structured increment (e^{i w dt} I - phi) [x_w, i w x_w] equals DiscreteModel.wave_input's solve of the
    whole state, the pressures' rows included (zero), at each craft's own harmonics (a ragged batch)."""
    from aalc_gym.envs.dynamics import crafts_dynamics
    from aalc_gym.realisations import wave_transfer

    models = crafts(16, seed=2, drawn=True)
    dynamics = crafts_dynamics(models, Actuators(2), DT_S, [ModelParameters()] * len(models))
    period_s = record_samples(600, DT_S) * DT_S
    grids = [harmonic_grid(sea_state(2 + i % 3), m.speed_m_s, period_s)[0] for i, m in enumerate(models)]
    omega = np.stack([np.pad(g, (0, max(map(len, grids)) - g.size), mode="edge") for g in grids])
    phi = np.stack([d.discrete.phi for d in dynamics])
    accel_w = np.stack([d.discrete.continuous.accel_w for d in dynamics])
    we, channels, initial = wave_transfers(CraftArrays.of(models), phi, accel_w, DT_S, omega)
    for i, (m, d, g) in enumerate(zip(models, dynamics, grids, strict=True)):
        ref = wave_transfer(m, d.discrete, g)
        full = d.discrete.wave_input(ref.omega_e_rad_s, m.wave_frf(g).force)
        assert np.abs(full[:, 4:]).max() <= 1e-12 * np.abs(full).max()
        np.testing.assert_allclose(we[i, : g.size], ref.omega_e_rad_s, rtol=1e-15)
        for c in range(channels.shape[2]):
            scale = np.abs(ref.channels[:, c]).max()
            np.testing.assert_allclose(channels[i, : g.size, c], ref.channels[:, c], rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(initial[i, : g.size], ref.initial_state, rtol=0,
                                   atol=1e-12 * np.abs(ref.initial_state).max())


def test_ragged_synthesis_writes_each_episode_as_its_own_synthesis():
    """synthesise_many of episodes with their own components is synthesise of each, bit for bit, with folding
    above the Nyquist frequency (50 kn in a 4-s sea) and padding ignored."""
    settings = EnvSettings.from_arguments({"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4)})
    rngs = [np.random.default_rng(s) for s in range(9)]
    episodes = draw_episodes(settings, rngs, None) + draw_episodes(
        settings, [np.random.default_rng(9)], {"speed_kn": 50.0, "hs_m": 0.6, "tp_s": 4.0})
    n, m = len(episodes), settings.max_steps
    count = np.array([e.phase_rad.size for e in episodes])
    shape = (n, count.max())
    omega_e, phases = np.full(shape, 1.0), np.full(shape, 3.0)
    gain, start = np.full(shape + (6,), 7.0 + 1j), np.full(shape + (6,), 7.0 + 1j)
    out = np.empty((m, 6, n), np.float32)
    reference = np.empty_like(out)
    initial_ref = np.empty((n, 6))
    for i, e in enumerate(episodes):
        s, size = e.setup, count[i]
        omega_e[i, :size], phases[i, :size], gain[i, :size] = s.transfer.omega_e_rad_s, e.phase_rad, record_gain(s)
        start[i, :size] = s.components.amplitude_m[:, None] * np.hstack([s.transfer.initial_state,
                                                                         s.transfer.channels[:, 4:]])
        initial_ref[i] = synthesise(s.transfer.omega_e_rad_s, gain[i, :size], e.phase_rad[None], DT_S,
                                    s.components.period_s, reference[:, :, i : i + 1], start[i, :size])[0]
    assert (omega_e * DT_S > np.pi).any()  # some harmonics fold
    initial = synthesise_many(omega_e, gain, phases, count, DT_S, episodes[0].setup.components.period_s, out, start)
    np.testing.assert_array_equal(out, reference)
    np.testing.assert_allclose(initial, initial_ref, rtol=1e-6, atol=1e-6 * np.abs(initial_ref).max())


@pytest.mark.parametrize("kwargs", [{"speed_kn": (25.0, 50.0), "sea_state": (2, 3, 4), "condition": CONDITIONS},
                                    {"speed_kn": (25.0, 50.0), "model_error_band": 0.2, "actuator": "linear"}])
def test_a_batch_of_draws_is_each_draw_alone(kwargs):
    """draw_episodes of several generators gives each generator's draw_episodes alone: the same draws and, to
    rounding, the same set-up; and the stepper started on them writes the same records."""
    settings = EnvSettings.from_arguments(kwargs)
    batch = draw_episodes(settings, [np.random.default_rng(s) for s in range(6)], None)
    alone = [draw_episodes(settings, [np.random.default_rng(s)], None)[0] for s in range(6)]
    for b, a in zip(batch, alone, strict=True):
        assert (b.setup.speed_kn, b.setup.condition, b.setup.parameters) == (a.setup.speed_kn, a.setup.condition,
                                                                               a.setup.parameters)
        np.testing.assert_array_equal(b.phase_rad, a.phase_rad)
        np.testing.assert_array_equal(b.setup.dynamics.discrete.phi, a.setup.dynamics.discrete.phi)
        np.testing.assert_allclose(b.setup.passive_std, a.setup.passive_std, rtol=1e-14)
        np.testing.assert_allclose(b.setup.transfer.channels, a.setup.transfer.channels, rtol=1e-12, atol=0)
        assert (b.nominal is None) == (a.nominal is None)
        nominal = b.nominal_setup  # a drawn craft's nominal set-up, built when asked for
        assert nominal.parameters.is_nominal and nominal.speed_kn == b.setup.speed_kn
        reference = episode_setup(nominal.speed_kn, nominal.condition, nominal.sea, settings.actuators, DT_S,
                                  settings.max_steps, settings.trough_depth_ratio)
        assert nominal.passive_std == pytest.approx(reference.passive_std, rel=1e-14)
        np.testing.assert_array_equal(nominal.dynamics.discrete.phi, reference.dynamics.discrete.phi)
        assert (nominal is b.setup) == (not settings.model_error_band)
    together, single = BatchStepper(settings, len(batch)), BatchStepper(settings, 1)
    together.start(batch)
    for i, a in enumerate(alone):
        single.start([a])
        np.testing.assert_allclose(together._record[:, :, i], single._record[:, :, 0], rtol=0,
                                   atol=1e-6 * np.abs(single._record).max())
        np.testing.assert_allclose(together.observation()[i], single.observation()[0], rtol=1e-5, atol=1e-6)


def test_batched_continuous_models_are_each_crafts():
    from aalc_gym.batch_setup import continuous_models

    models = crafts(20, seed=3, drawn=True)
    actuators = [Actuators(2, max_pressure_ratio=0.1 + 0.01 * i) for i in range(len(models))]
    for model, a, batch in zip(models, actuators, continuous_models(models, actuators), strict=True):
        one = continuous_model(model, a)
        for name in ("a", "b_u", "b_w", "accel", "accel_w"):
            np.testing.assert_allclose(getattr(batch, name), getattr(one, name), rtol=1e-14, atol=0, err_msg=name)
        assert batch.bow_x_m == one.bow_x_m
    with pytest.raises(ValueError, match="one layout"):
        continuous_models(models[:2], [Actuators(2), Actuators(4)])


def test_harmonic_grids_are_each_crafts_harmonic_grid():
    from aalc_gym.realisations import harmonic_grids, harmonic_range

    sea, period_s = sea_state(3), record_samples(600, DT_S) * DT_S
    speeds = np.array([12.9, 20.0, 25.7])
    ranges = [harmonic_range(sea, v, period_s) for v in speeds]
    size = max(count for _, count in ranges)
    omega, amplitude = harmonic_grids(sea, speeds, period_s, np.array([first for first, _ in ranges]), size)
    for v, (_, count), w, a in zip(speeds, ranges, omega, amplitude, strict=True):
        ref_w, ref_a = harmonic_grid(sea, v, period_s)
        assert ref_w.size == count
        np.testing.assert_array_equal(w[:count], ref_w)
        np.testing.assert_array_equal(a[:count], ref_a)


def test_ragged_synthesis_sums_harmonics_that_share_a_bin():
    """Two components on one harmonic (and one folded onto another's bin) take the np.add.at route, as in
    synthesise."""
    m, n_steps = 1200, 600
    period_s = m * DT_S
    step = 2 * np.pi / period_s
    omega_e = step * np.array([[30.0, 30.0, 40.0, m - 40.0], [50.0, 51.0, 52.0, 52.0]])
    rng = np.random.default_rng(4)
    gain = rng.normal(size=(2, 4, 6)) + 1j * rng.normal(size=(2, 4, 6))
    start = rng.normal(size=(2, 4, 6)) + 1j * rng.normal(size=(2, 4, 6))
    phases = rng.uniform(0, 2 * np.pi, (2, 4))
    count = np.array([4, 3])
    out = np.empty((n_steps, 6, 2), np.float32)
    initial = synthesise_many(omega_e, gain, phases, count, DT_S, period_s, out, start)
    for i in range(2):
        ref = np.empty((n_steps, 6, 1), np.float32)
        c = count[i]
        x0 = synthesise(omega_e[i, :c], gain[i, :c], phases[i : i + 1, :c], DT_S, period_s, ref, start[i, :c])
        np.testing.assert_array_equal(out[:, :, i], ref[:, :, 0])
        np.testing.assert_allclose(initial[i], x0[0], rtol=1e-12)
