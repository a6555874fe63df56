"""The ride-control env as pure JAX functions (the ``jax`` extra): ``reset(key, params)`` and
``step(key, state, action, params)`` in gymnax's shape, jit- and vmap-able, float32 by default and float64
with ``jax.config.update("jax_enable_x64", True)`` (set before the params are made).

```python
import jax
from aalc_gym.envs import jax_env

params = jax_env.make_params("aalc_gym/JeffBTrain-v1", bank_size=256, seed=0)
keys = jax.random.split(jax.random.key(0), 4096)
obs, state = jax_env.reset_batch(keys, params)   # jax.vmap(jax_env.reset, (0, None)): obs (4096, n_obs) float32
obs, state, reward, done, info = jax.vmap(jax_env.step, (0, 0, 0, None))(keys, state, actions, params)
```

What is JAX and what is numpy:

* **numpy, once, in** :func:`make_params`: the episode set-ups (:class:`~aalc_gym.envs.episode.EpisodeSetup`:
  the discretisation at the drawn speed, the wave transfers, the passive sigmas, the true craft's draws) of a
  *bank* of ``bank_size`` episodes drawn by the numpy env (:func:`~aalc_gym.envs.episode.draw_episodes`, seeds
  ``seed .. seed + bank_size - 1``), and from them the step matrices (:func:`.stepper.step_matrices`), the
  record gains (:func:`.stepper.record_gain`) and their spectral terms
  (:func:`~aalc_gym.realisations.spectral_terms`), the reward coefficients and the sensor scales. An id whose
  episodes share one set-up (``JeffB-v1``, ``JeffBValve-v1``, ``JeffBValveNonlinear-v1``) has a bank of one and
  is the numpy env's distribution exactly; an id that draws speeds, conditions, seas or crafts samples its
  bank's ``bank_size`` set-ups uniformly, a finite sample of the numpy env's draws.
* **JAX, at every reset and step**: the set-up's draw from the bank, the wave phases (uniform), the wave
  record synthesised from the set-up's spectrum (one inverse real FFT per channel, complex64 as in numpy), the
  sensor bias and white noise, the state at the passive steady state; each step's command path (the ideal
  actuator's clip and rate limit, the linear vent valve's, the orifice valve's ETDRK4 integration through
  :func:`~aalc_gym.valves.orifice_step`, the numpy path's own function), the matrix product, the reward, the
  sensed rows with their delay line, the history channels, the memory's filters and the observation.

The step is the arithmetic of :class:`~aalc_gym.envs.stepper.BatchStepper` written functionally;
``tests/integration/test_jax_env.py`` pins the two together over whole episodes of every id. Episodes never
terminate and are truncated after ``max_steps``; ``step`` does not reset (all episodes of a batch end
together: reset them then, as the numpy vector env does). Actions are clipped by the command path, not
checked (a NaN action gives NaN observations). Irregular seas only: a set-up of a regular wave is refused.
:class:`JaxVectorEnv` is a Gymnasium vector env over these functions (numpy in and out, autoresets, actions
checked).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..extras import hint
from ..realisations import spectral_terms
from ..validation import integer
from ..valves import NonlinearValves, orifice_step
from .dynamics import command_path
from .episode import EpisodeSetup, draw_episodes
from .jeffb import env_spaces
from .memory import memory_step
from .sensors import noise_std
from .settings import EnvSettings
from .stepper import N_WAVE_STATES, RECORD_CHANNELS, record_gain, step_matrices
from .task import (
    HEAVE_SCALE_M,
    OBS_BOUND,
    OUTPUT_SCALE,
    PITCH_SCALE_RAD,
    REFERENCE_SPEED_KN,
    REL_BOW_SCALE_M,
    reward_coefficients,
)

with hint():  # a missing jax named with its extra
    import jax
    import jax.numpy as jnp

BANK_SIZE = 256
"""The set-ups in a bank by default (:func:`make_params`; each drawn by the numpy env, ~1 ms each in a batch)."""


def _pytree(cls):
    """A frozen dataclass as a JAX pytree: fields marked ``static`` are its static (hashable) part."""
    names = [f.name for f in dataclasses.fields(cls)]
    static = [f.name for f in dataclasses.fields(cls) if f.metadata.get("static")]
    return jax.tree_util.register_dataclass(cls, [n for n in names if n not in static], static)


def _static(default: Any = dataclasses.MISSING) -> Any:
    return dataclasses.field(default=default, metadata={"static": True})


@_pytree
@dataclass(frozen=True)
class Bank:
    """The episode set-ups the resets draw from, stacked (K set-ups, J wave components at most, n_x states).

    Attributes:
        step: (K, n_x + 2, n_x + 3 + n) the step matrices M; outputs: (K, 2, n_x) C_o; scale: (K, n_x) D.
        speed: (K,) the speed's observation v / v_ref.
        accel, motion: (K,) the reward's coefficients of (a_B / g)^2 and (s / s_ref)^2; clearance: (K,) s / s_ref
            of bow contact.
        pitch_row: (K,) eta_B / s_ref per pitch observation (x_B theta_scale / s_ref).
        slew: (K,) the command path's largest change per step (inf: none).
        slot: (K, B + F) int32 the wave component in each slot of the spectrum (J, past the J components: none):
            the B = M // 2 + 1 bins of the real FFT for the components below the Nyquist frequency, then the last
            F bins for those folded onto them from above (at most one of each per bin).
        gain: (K, 6, B + F) complex64 the slots' spectral gains (:func:`~aalc_gym.realisations.spectral_terms`);
            start: (K, 6, B + F) complex, their values at t = 0 per unit phasor (zero where none).
        white, bias: (K, n_x + 2) the sensors' white-noise and bias standard deviations, observation units.
    """

    step: Any
    outputs: Any
    scale: Any
    speed: Any
    accel: Any
    motion: Any
    clearance: Any
    pitch_row: Any
    slew: Any
    slot: Any
    gain: Any
    start: Any
    white: Any
    bias: Any


@_pytree
@dataclass(frozen=True)
class EnvParams:
    """The env's parameters: the bank of set-ups (:class:`Bank`), the effort coefficients (n,), the contact
    penalty, the orifice valve's constants, and the static layout (sizes, the command path's kind and bounds)."""

    bank: Bank
    effort: Any
    contact_penalty: Any
    valve_weights: Any = None  # (6,) ETDRK4 weights of the orifice valve, else None
    valve_rates: Any = None  # (3,) the action's and quadratic term's rates (1/s) and the decay e = exp(-dt / tau)
    memory_step: Any = None  # (M, M + 1): the memory's step m = [A, b] [m; y] (memory.memory_step), else None
    n_u: int = _static(2)
    max_steps: int = _static(1200)
    samples: int = _static(1200)
    components: int = _static(1)
    folded_bins: int = _static(0)
    history_steps: int = _static(0)
    memory_channels: int = _static(0)
    delay_steps: int = _static(0)
    noisy: bool = _static(False)
    senses: bool = _static(False)
    observes_command: bool = _static(False)
    nonlinear: bool = _static(False)
    n_substeps: int = _static(0)
    valve_gain: float = _static(0.0)
    lower: float = _static(-1.0)
    upper: float = _static(1.0)

    @property
    def n_x(self) -> int:
        return self.n_u + N_WAVE_STATES

    @property
    def n_obs(self) -> int:
        """Size of the observation."""
        return (self.n_x + 3 + (self.n_u if self.observes_command else 0)
                + 2 * (self.history_steps + self.memory_channels))


@_pytree
@dataclass(frozen=True)
class EnvState:
    """One env's state: the working column z = [o, u] (the raw observation and the applied command), the episode's
    wave record (max_steps, 6) float32, the step k, the set-up's index in the bank, the command path's position
    (n,) and the orifice valves' dp / p_0 (n,), the sensed rows' delay line (d + 1, n_x + 2) and bias (n_x + 2,),
    the history (2, H): eta_B / s_ref and a_B / g, newest first, and their memory (2, M) (None where H or M is 0:
    a zero-size leaf would break ``lax.map``'s batches)."""

    z: Any
    record: Any
    k: Any
    index: Any
    position: Any
    pressure: Any
    sensed: Any
    bias: Any
    history: Any
    memory: Any


def settings_of(env: str | EnvSettings | dict) -> EnvSettings:
    """The settings of an id (its registered arguments), of settings or of keyword arguments."""
    if isinstance(env, str):
        env = dict(gym.spec(env).kwargs)
    return env if isinstance(env, EnvSettings) else EnvSettings.from_arguments(env)


def make_params(env: str | EnvSettings | dict, bank_size: int | None = None, seed: int = 0) -> EnvParams:
    """The :class:`EnvParams` of an id (its registered arguments), of settings or of keyword arguments, with a bank
    of the set-ups of ``bank_size`` episodes drawn by the numpy env (with ``setup_bank`` 0) from seeds ``seed`` ..
    (one set-up where they share it). ``bank_size`` defaults to the settings' ``setup_bank``, whose set-ups these
    are (seed 0), else :data:`BANK_SIZE`; another size or seed than a ``setup_bank``'s is refused."""
    settings = settings_of(env)
    if settings.setup_bank and (bank_size not in (None, settings.setup_bank) or seed != 0):
        raise ValueError(f"bank_size {bank_size} and seed {seed} with setup_bank {settings.setup_bank}: the bank is "
                         f"the settings' (bank_size {settings.setup_bank}, seed 0)")
    bank_size = integer("bank_size", settings.setup_bank or BANK_SIZE if bank_size is None else bank_size, 1)
    rngs = [seeding.np_random(seed + i)[0] for i in range(bank_size)]
    setups = [e.setup for e in draw_episodes(dataclasses.replace(settings, setup_bank=0), rngs, None)]
    if all(s is setups[0] for s in setups):
        setups = setups[:1]
    return params_of(settings, setups)


def params_of(settings: EnvSettings, setups: list[EpisodeSetup]) -> EnvParams:
    """The :class:`EnvParams` of ``settings`` with the bank of ``setups`` (irregular seas), as
    :class:`~aalc_gym.envs.stepper.BatchStepper` builds its per-craft constants; arrays in JAX's default float
    (float32, or float64 with jax_enable_x64)."""
    period_s = setups[0].components.period_s
    if period_s is None or any(s.components.period_s is None for s in setups):
        raise ValueError("the JAX env takes irregular seas only; a set-up of a regular wave has no spectrum")
    n_u = settings.n_compartments
    steps, outputs, scales = step_matrices([s.dynamics for s in setups])
    size = max(s.components.omega_rad_s.size for s in setups)
    shape = (len(setups), size)
    omega_e, gains = np.zeros(shape), np.zeros(shape + (RECORD_CHANNELS,), complex)
    start = np.zeros(shape + (RECORD_CHANNELS,), complex)
    used = np.zeros(shape, bool)
    for i, s in enumerate(setups):
        j = s.components.omega_rad_s.size
        omega_e[i, :j], gains[i, :j], used[i, :j] = s.transfer.omega_e_rad_s, record_gain(s), True
        start[i, :j] = s.components.amplitude_m[:, None] * np.hstack(
            [s.transfer.initial_state, s.transfer.channels[:, N_WAVE_STATES:]])
    samples, bins, folded, gain, _ = spectral_terms(omega_e, gains, settings.dt_s, period_s)
    # per slot rather than per component: the synthesis gathers nothing (a scatter of the components costs XLA
    # far more); the folded components reach the highest bins only, which their F slots cover
    n_bins = samples // 2 + 1
    first_folded = int(bins[used & folded].min(initial=n_bins))
    slots = np.where(folded, n_bins + bins - first_folded, bins)
    n_slots = 2 * n_bins - first_folded
    slot = np.full((len(setups), n_slots), size)
    spectral = np.zeros((len(setups), RECORD_CHANNELS, n_slots), np.complex64)
    starts = np.zeros(spectral.shape, complex)
    which, comp = np.nonzero(used)
    if np.unique(which * n_slots + slots[which, comp]).size < which.size:
        raise ValueError("two wave components of a set-up share an FFT bin (both below the Nyquist frequency or "
                         "both folded onto it); the JAX env takes one of each per bin")
    slot[which, slots[which, comp]] = comp
    spectral[which, :, slots[which, comp]], starts[which, :, slots[which, comp]] = gain[which, comp], start[which, comp]
    sigma = np.array([s.passive_std for s in setups]).T
    reward = reward_coefficients(settings.weights, sigma, n_u)
    rows = np.hstack([scales, np.broadcast_to(OUTPUT_SCALE[:, 0], (len(setups), 2))])
    white_std, bias_std = noise_std(n_u, settings.sensor_noise_scale)
    path = command_path(settings.valve_model, [s.dynamics for s in setups])
    slew = np.broadcast_to(path.slew_per_step, (len(setups),))
    real = jnp.zeros(()).dtype  # float32, or float64 with jax_enable_x64
    cast = lambda a: jnp.asarray(a, real)  # noqa: E731
    channels = settings.memory_channels
    step = cast(memory_step(channels, settings.dt_s, settings.memory_time_constant_s)) if channels else None
    bank = Bank(cast(steps), cast(outputs), cast(scales), cast([s.speed_kn / REFERENCE_SPEED_KN for s in setups]),
                cast(reward.output[0]), cast(reward.output[1]),
                cast([s.clearance_m * OUTPUT_SCALE[1, 0] for s in setups]),
                cast([s.dynamics.discrete.continuous.bow_x_m * PITCH_SCALE_RAD / REL_BOW_SCALE_M for s in setups]),
                cast(slew), jnp.asarray(slot, jnp.int32), jnp.asarray(spectral),
                jnp.asarray(starts, jnp.result_type(real, jnp.complex64)), cast(white_std * rows),
                cast(bias_std * rows))
    extra: dict[str, Any] = {}
    if isinstance(path, NonlinearValves):
        weights, action_rate, quadratic_rate, n_substeps = path.constants
        extra = {"valve_weights": cast(weights), "valve_rates": cast([action_rate, quadratic_rate, path.decay]),
                 "nonlinear": True, "n_substeps": n_substeps, "valve_gain": path.valve.gain_ratio}
    return EnvParams(bank, cast(reward.effort[0]), cast(reward.contact), n_u=n_u, max_steps=settings.max_steps,
                     samples=samples, components=size, folded_bins=n_bins - first_folded,
                     history_steps=settings.history_steps, memory_channels=settings.memory_channels,
                     memory_step=step,
                     delay_steps=settings.sensor_delay_steps,
                     noisy=settings.sensor_noise_scale > 0, senses=settings.senses,
                     observes_command=settings.observes_command, lower=float(path.lower[0]),
                     upper=float(path.upper[0]), **extra)


def _setup(params: EnvParams, index) -> Bank:
    """The bank's set-up ``index`` (the one set-up of a bank of one, whatever the index: under vmap its arrays stay
    shared, so that a batch's step is one matrix product)."""
    if params.bank.step.shape[0] == 1:
        return jax.tree.map(lambda a: a[0], params.bank)
    return jax.tree.map(lambda a: a[index], params.bank)


def draw(key, params: EnvParams) -> tuple[Any, Any, Any]:
    """A reset's random draws from ``key``: the set-up's index in the bank, the phases (B + F,) float32 in
    [0, 2 pi) of the spectrum's slots (:class:`Bank`; each component's phase, uniform and independent, as the
    numpy env draws them), and the sensors' standard normals (2, n_x + 2) float32 (the bias's, then the white
    noise's at the reset)."""
    k_index, k_phase, k_noise = jax.random.split(key, 3)
    bank = params.bank
    index = jax.random.randint(k_index, (), 0, bank.step.shape[0])
    phase = jax.random.uniform(k_phase, bank.slot.shape[1:], jnp.float32, 0, 2 * np.pi)
    return index, phase, jax.random.normal(k_noise, (2, params.n_x + 2), jnp.float32)


def slot_phase(params: EnvParams, index, phase):
    """The phases (B + F,) of set-up ``index``'s slots holding the components of ``phase`` (J,) (rad; e.g. the
    numpy env's ``phase_rad``, zero-padded to J)."""
    return jnp.append(phase, 0)[_setup(params, index).slot]


def synthesise(params: EnvParams, index, phase) -> tuple[Any, Any]:
    """The wave record (max_steps, 6) float32 of set-up ``index`` with components' ``phase`` (J,) (rad, float32),
    synthesised from its spectrum as :func:`~aalc_gym.realisations.synthesise_many` does, and its values at
    t = 0 (6,) (the first four states and the outputs, SI): :func:`synthesise_slots` of their
    :func:`slot_phase`."""
    return synthesise_slots(params, index, slot_phase(params, index, phase))


def synthesise_slots(params: EnvParams, index, phase) -> tuple[Any, Any]:
    """:func:`synthesise` of the slots' ``phase`` (B + F,) (:func:`draw`): each bin's harmonic below the Nyquist
    frequency, plus the one folded onto it (its phasor conjugated)."""
    s, n_bins, n_folded = _setup(params, index), params.samples // 2 + 1, params.folded_bins
    cos, sin = jnp.cos(phase), jnp.sin(phase)
    initial = cos @ s.start.real.T - sin @ s.start.imag.T
    sign = jnp.concatenate([jnp.ones(n_bins, jnp.float32), -jnp.ones(n_folded, jnp.float32)])
    terms = jax.lax.complex(cos, sign * sin) * s.gain  # (6, B + F)
    spectrum = terms[:, :n_bins]
    if n_folded:
        spectrum = spectrum.at[:, n_bins - n_folded :].add(terms[:, n_bins:])
    record = jnp.fft.irfft(spectrum, n=params.samples)[:, : params.max_steps].T
    return record.astype(jnp.float32), initial


def start(params: EnvParams, index, record, initial, normals) -> tuple[Any, EnvState]:
    """The observation and :class:`EnvState` at the start of an episode of set-up ``index`` with wave ``record``
    and its ``initial`` values (:func:`synthesise`), the sensors' ``normals`` (:func:`draw`): the passive steady
    state, no command yet."""
    s, n_x, n_u = _setup(params, index), params.n_x, params.n_u
    real = s.step.dtype
    x = jnp.zeros(n_x, real).at[:N_WAVE_STATES].set(s.scale[:N_WAVE_STATES] * initial[:N_WAVE_STATES])
    y = s.outputs @ x + jnp.asarray(OUTPUT_SCALE[:, 0], real) * initial[N_WAVE_STATES:]
    z = jnp.concatenate([x, y, s.speed[None], jnp.zeros(n_u, real)])
    zeros = jnp.zeros(n_u, real)
    bias = normals[0] * s.bias if params.noisy else jnp.zeros(n_x + 2, real)
    state = EnvState(z, record, jnp.zeros((), jnp.int32), index, zeros, zeros,
                     jnp.zeros((params.delay_steps + 1, n_x + 2), real), bias,
                     None, None)
    now = _sensed_now(params, s, state, normals[1])
    state = dataclasses.replace(state, sensed=jnp.broadcast_to(now, state.sensed.shape))
    sample = _sample(params, s, state)
    if params.history_steps:
        state = dataclasses.replace(state, history=jnp.broadcast_to(sample[:, None], (2, params.history_steps)))
    if params.memory_channels:  # the filters start empty
        state = dataclasses.replace(state, memory=sample[:, None] * params.memory_step[:, -1])
    return _observation(params, state), state


def reset(key, params: EnvParams) -> tuple[Any, EnvState]:
    """gymnax's ``reset(key, params)``: an episode's observation (n_obs,) float32 and :class:`EnvState`, its draws
    from ``key`` (:func:`draw`, :func:`synthesise_slots`, :func:`start`)."""
    index, phase, normals = draw(key, params)
    return start(params, index, *synthesise_slots(params, index, phase), normals)


def reset_batch(keys, params: EnvParams, batch_size: int = 64) -> tuple[Any, EnvState]:
    """``jax.vmap(reset, (0, None))(keys, params)`` (the same episodes) vmapped over ``batch_size`` keys at a time
    (``lax.map``): each batch's spectra, FFTs and records stay in the cache, about twice as fast as one vmap over
    4096 keys on a CPU."""
    return jax.lax.map(lambda key: reset(key, params), keys, batch_size=batch_size)


def step(key, state: EnvState, action, params: EnvParams) -> tuple[Any, EnvState, Any, Any, dict[str, Any]]:
    """gymnax's ``step(key, state, action, params)``: the observation, state, reward, done (the episode truncated)
    and info (``contact``, ``terminated``, ``truncated``) one step after ``state`` under ``action`` (n,) in
    [-1, 1]; ``key`` draws the sensors' white noise (:func:`advance`)."""
    shape = (params.n_x + 2,)
    normals = jax.random.normal(key, shape, jnp.float32) if params.noisy else jnp.zeros(shape, jnp.float32)
    obs, state, reward, contact = advance(params, state, action, normals)
    truncated = state.k >= params.max_steps
    return obs, state, reward, truncated, {"contact": contact, "terminated": jnp.zeros((), bool),
                                           "truncated": truncated}


def advance(params: EnvParams, state: EnvState, action, normals) -> tuple[Any, EnvState, Any, Any]:
    """The observation, state, reward and bow-contact flag one step after ``state`` under ``action`` (n,), the
    sensors' white noise from the standard ``normals`` (n_x + 2,) (:meth:`BatchStepper.step
    <aalc_gym.envs.stepper.BatchStepper.step>`)."""
    s, n_x, n_obs = _setup(params, state.index), params.n_x, params.n_x + 3
    real = s.step.dtype
    position = jnp.clip(jnp.clip(jnp.asarray(action, real), params.lower, params.upper),
                        state.position - s.slew, state.position + s.slew)
    pressure = state.pressure
    if params.nonlinear:
        pressure = orifice_step(state.pressure, position, tuple(params.valve_weights), params.valve_rates[0],
                                params.valve_rates[1], params.n_substeps, jnp.sqrt)
        decay = params.valve_rates[2]
        u = (pressure - decay * state.pressure) / ((1 - decay) * params.valve_gain)
    else:
        u = position
    z = jnp.concatenate([state.z[:n_obs], u])
    r = state.record[state.k]
    o = s.step @ z
    o = jnp.concatenate([o[:N_WAVE_STATES] + r[:N_WAVE_STATES], o[N_WAVE_STATES:n_x], o[n_x:] + r[N_WAVE_STATES:]])
    z = jnp.concatenate([o, state.z[n_x + 2 : n_obs], u])
    a_b, rel = o[n_x], o[n_x + 1]
    accel, motion = s.accel * a_b * a_b, s.motion * rel * rel
    contact = rel > s.clearance
    reward = accel + motion - params.effort @ (u * u) - params.contact_penalty * contact
    state = dataclasses.replace(state, z=z, k=state.k + 1, position=position, pressure=pressure)
    if params.senses:
        now = _sensed_now(params, s, state, normals)
        state = dataclasses.replace(state, sensed=state.sensed.at[state.k % (params.delay_steps + 1)].set(now))
    if params.history_steps:
        history = jnp.concatenate([_sample(params, s, state)[:, None], state.history[:, :-1]], axis=1)
        state = dataclasses.replace(state, history=history)
    if params.memory_channels:
        last = jnp.concatenate([state.memory, _sample(params, s, state)[:, None]], axis=1)  # [m; y] per signal
        state = dataclasses.replace(state, memory=last @ params.memory_step.T)
    return _observation(params, state), state, reward, contact


def _sensed_now(params: EnvParams, s: Bank, state: EnvState, normals):
    """The sensed rows now: true + bias + white noise (the true ones with a delay alone)."""
    now = state.z[: params.n_x + 2] + state.bias
    return now + s.white * normals if params.noisy else now


def _measured(params: EnvParams, state: EnvState):
    """The measured rows (n_x + 2,) observed now: the sensed ones of d steps ago, or the true ones."""
    if not params.senses:
        return state.z[: params.n_x + 2]
    return state.sensed[(state.k - params.delay_steps) % (params.delay_steps + 1)]


def _sample(params: EnvParams, s: Bank, state: EnvState):
    """The history's sample now (2,): the probe's wave elevation eta_B / s_ref and the bow acceleration a_B / g."""
    o, n_x = _measured(params, state), params.n_x
    eta = o[0] * (-HEAVE_SCALE_M / REL_BOW_SCALE_M) + o[n_x + 1] + s.pitch_row * o[1]
    return jnp.stack([eta, o[n_x]])


def _observation(params: EnvParams, state: EnvState):
    """(n_obs,) float32: the scaled measurements, the speed, the command path's position, the history, the memory;
    clipped."""
    parts = [_measured(params, state), state.z[params.n_x + 2 : params.n_x + 3]]
    if params.observes_command:
        parts.append(state.position)
    if params.history_steps:
        parts.append(state.history.reshape(-1))
    if params.memory_channels:
        parts.append(state.memory.reshape(-1))
    obs = jnp.concatenate(parts).astype(jnp.float32)
    return jnp.clip(obs, -OBS_BOUND, OBS_BOUND)


class JaxVectorEnv(VectorEnv):
    """A Gymnasium vector env of ``num_envs`` sub-envs over the JAX functions: each step one compiled call of the
    vmapped :func:`step`, the resets :func:`reset_batch`; numpy arrays in and out (the observations float32, the
    rewards in JAX's float). Its episodes are the JAX env's (the set-ups drawn from a bank of ``bank_size``, see
    :func:`make_params`), not the numpy vector env's: the same distribution on an id of one set-up.

    Autoreset as the numpy vector env (``AutoresetMode.NEXT_STEP``): every episode lasts ``max_steps`` and none
    terminates, so all end together, and the step after they end resets them all (zero reward, not truncated).
    Actions are checked (shape, finite) and clipped to [-1, 1] by the command path. Infos carry ``contact``.
    ``reset(seed=s)`` keys the episodes by ``jax.random.key(s)``.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, env: str | EnvSettings | dict, num_envs: int, bank_size: int | None = None, seed: int = 0):
        settings = settings_of(env)
        self.num_envs = integer("num_envs", num_envs, 1)
        self.params = make_params(settings, bank_size, seed)
        self.single_action_space, self.single_observation_space = env_spaces(settings)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._resets = jax.jit(lambda key, params: reset_batch(jax.random.split(key, num_envs), params))
        self._steps = jax.jit(lambda key, state, action, params: jax.vmap(step, (0, 0, 0, None))(
            jax.random.split(key, num_envs), state, action, params), donate_argnums=1)  # the record not copied
        self._key: Any = None
        self._state: EnvState | None = None
        self._ended = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        if options:
            raise ValueError(f"JaxVectorEnv takes no reset options, got {sorted(options)}")
        if seed is not None:
            self._key = jax.random.key(integer("seed", seed, 0))
        elif self._key is None:  # unseeded: fresh entropy, as the numpy env's generators
            self._key = jax.random.key(int(np.random.SeedSequence().generate_state(1)[0]))
        self._key, key = jax.random.split(self._key)
        obs, self._state = self._resets(key, self.params)
        self._ended = False
        return np.asarray(obs), {}

    def step(self, actions) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        if self._ended:
            obs, info = self.reset()
            false = np.zeros(self.num_envs, bool)
            return obs, np.zeros(self.num_envs, np.float32), false, false.copy(), info
        a = np.asarray(actions)
        if a.shape != self.action_space.shape:
            raise ValueError(f"action shape {a.shape} != expected {self.action_space.shape}")
        if a.dtype.kind not in "iuf" or not np.isfinite(a).all():
            raise ValueError("actions must be finite real numbers in [-1, 1]")
        self._key, key = jax.random.split(self._key)
        obs, self._state, reward, done, info = self._steps(key, self._state, a, self.params)
        done = np.asarray(done)
        self._ended = bool(done[0])
        return (np.asarray(obs), np.asarray(reward), np.asarray(info["terminated"]), done,
                {"contact": np.asarray(info["contact"])})
