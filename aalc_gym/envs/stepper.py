"""N crafts stepped in lock-step by batched numpy: the matrix product and the wave record of the ride-control
env, written once for :class:`~aalc_gym.envs.jeffb.JeffBEnv` (N = 1) and
:class:`~aalc_gym.envs.vector.JeffBVectorEnv`; what is observed and rewarded is the task's
(:mod:`aalc_gym.envs.task`).

The discrete model (:mod:`aalc_gym.state_space`) and the waves (:mod:`aalc_gym.realisations`) give, per craft,

    x_{k+1} = phi x_k + gamma u_k + d_k,   y_{k+1} = [a_B, s]_{k+1} = C x_{k+1} + w_{k+1}

with d the wave's state increment and w = [a_w, eta_B] the wave parts of the bow acceleration and relative
bow motion. The state is held as it is observed, D x, so that the raw observation o = [D x, Y y, v / v_ref]
(Y = diag(1/g, 1/s_ref)) tops the step's working column z = [o, u]. A step is then one matrix product for
the batch (one per craft if their dynamics differ) and the waves' part of the next observation:

    o_{k+1} = M z_k + r_k,   M = [A; C_o A],  A = [D phi D^-1, 0, D gamma],  C_o = Y C D^-1,
    r_k = [D d_k; Y (C d_k + w_{k+1})]  (on the rows of h, theta, their rates and the outputs)

The record r, synthesised at the start of the episodes, holds one column per craft, as does every array,
so that all other operations run along contiguous rows. With a sensor history (``history_steps`` H > 0) the
observation adds the last H samples of the probe's wave elevation eta_B = s - (h - x_B theta) and of the bow
acceleration, kept in a shift register; with a memory (``memory_channels`` M > 0) the outputs of M Laguerre
filters of each (:mod:`aalc_gym.envs.memory`), updated by one product ``[A, b] [m; y]`` per step. The action reaches u
through the actuator's command path (:class:`~aalc_gym.actuators.IdealActuator`: clipped to [-1, 1], then
rate-limited; or a vent valve of
:mod:`aalc_gym.valves`, whose positions the observation then carries after the speed). With sensor realism
(:mod:`aalc_gym.envs.sensors`) the observed rows of h .. s are sensed copies (bias, white noise, delay) kept
beside the true ones, which alone drive the dynamics, the reward and the info.

The single env steps its one craft by :meth:`BatchStepper.step_one`: the same state update, and the reward,
contact flag and reward terms from the same arithmetic on Python floats, which on one craft cost less than
numpy's calls on one-element arrays (the results are the batch step's, bit for bit).
"""

from __future__ import annotations

import math
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from ..actuators import CommandPath, IdealActuator, clip
from ..batch_setup import size_chunks
from ..realisations import SpectralRows, spectral_rows, synthesise, synthesise_rows
from .dynamics import CraftDynamics, command_path
from .episode import Episode, EpisodeSetup, SetupBank
from .memory import memory_step
from .sensors import noise_std
from .task import (
    HEAVE_RATE_SCALE_M_S,
    HEAVE_SCALE_M,
    INFO_ROWS,
    N_MOTION_STATES,
    OBS_BOUND,
    OUTPUT_SCALE,
    PITCH_RATE_SCALE_RAD_S,
    PITCH_SCALE_RAD,
    PRESSURE_ROWS,
    REFERENCE_SPEED_KN,
    REL_BOW_SCALE_M,
    observation_scale,
    output_matrix,
    reward_coefficients,
    reward_terms,
)

if TYPE_CHECKING:  # the settings import the stepper and the episode draw
    from .settings import EnvSettings

N_WAVE_STATES = N_MOTION_STATES
"""The wave acts on the first four states (h, theta and their rates), not on the pressures."""

RECORD_CHANNELS = 6
"""Channels of the record r_k: the first four states' and the two outputs' rows of the observation."""

EACH_CHUNK = 16
"""Episodes with set-ups of their own synthesised together: their padded working arrays stay in cache."""


def step_matrices(dynamics: list[CraftDynamics]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Of crafts with ``dynamics``, stacked: the step matrices M (N, n_x + 2, n_x + 3 + n), [D x_{k+1}, Y y_{k+1}] - r_k
    from the working column z_k = [o_k, u_k]; the scaled outputs C_o = Y C D^-1 (N, 2, n_x), Y y - Y w from D x;
    and the observation scales D (N, n_x) (:func:`.task.observation_scale`)."""
    phi = np.stack([d.discrete.phi for d in dynamics])
    gamma = np.stack([d.discrete.gamma for d in dynamics])
    n, n_x, n_u = gamma.shape
    scale = np.empty((n, n_x))
    scale[:, :N_WAVE_STATES] = observation_scale(dynamics[0])[:N_WAVE_STATES]
    scale[:, N_WAVE_STATES:] = 1 / np.array([d.max_pressure_pa for d in dynamics])[:, None]
    c = np.zeros((n, 2, n_x))
    c[:, 0] = [d.bow_accel for d in dynamics]
    c[:, 1, :2] = [d.discrete.continuous.bow for d in dynamics]  # s = h - x_B theta + eta_B
    outputs = OUTPUT_SCALE * c / scale[:, None]
    a = np.zeros((n, n_x, n_x + 3 + n_u))
    a[:, :, :n_x] = scale[:, :, None] * phi / scale[:, None]
    a[:, :, n_x + 3 :] = scale[:, :, None] * gamma
    return np.concatenate([a, outputs @ a], axis=1), outputs, scale


def record_gain(setup) -> np.ndarray:
    """(n, 6) complex: the record r_k's channels per unit phasor of each wave component of ``setup``
    (an :class:`~aalc_gym.envs.episode.EpisodeSetup`): D d_k on h, theta and their rates, then Y (C d_k + w_{k+1})
    (:func:`record_gains` of one set-up)."""
    transfer, dyn = setup.transfer, setup.dynamics
    outputs = output_matrix(dyn)[:, :N_WAVE_STATES].T
    return record_gains(transfer.channels[None], transfer.omega_e_rad_s[None], setup.components.amplitude_m[None],
                        outputs[None], dyn.discrete.dt_s)[0]


def record_gains(channels: np.ndarray, omega_e_rad_s: np.ndarray, amplitude_m: np.ndarray, outputs: np.ndarray,
                 dt_s: float) -> np.ndarray:
    """:func:`record_gain` of N set-ups from their transfers' ``channels`` (N, J, 6) at encounter frequencies
    ``omega_e_rad_s`` (N, J) (rad/s), the components' amplitudes (N, J) (m), and the transposed motion columns of
    their output matrices ``outputs`` (N, 4, 2) (:func:`.task.output_matrix`), at steps of ``dt_s`` (s)."""
    increment, waves = channels[..., :N_WAVE_STATES], channels[..., N_WAVE_STATES:]
    ahead = np.exp(1j * omega_e_rad_s * dt_s)[..., None]  # w at t_{k+1}
    bow = increment @ outputs + ahead * waves
    scale = np.array([1 / HEAVE_SCALE_M, 1 / PITCH_SCALE_RAD, 1 / HEAVE_RATE_SCALE_M_S, 1 / PITCH_RATE_SCALE_RAD_S])
    gain = np.concatenate([increment * scale, bow * OUTPUT_SCALE[:, 0]], axis=-1)
    return amplitude_m[..., None] * gain


class BatchStepper:
    """The state and episode data of N crafts, and the arithmetic of one step.

    ``settings`` (:class:`~aalc_gym.envs.settings.EnvSettings`) give the actuators, dt_s, max_steps and the
    reward weights; :meth:`start` begins N episodes.
    """

    def __init__(self, settings: EnvSettings, n: int):
        self.n = int(n)
        self.n_u = settings.actuators.n_compartments
        self.n_x = self.n_u + N_WAVE_STATES
        self.n_obs = self.n_x + 3
        self.history_steps = settings.history_steps
        self.dt_s = settings.dt_s
        self.max_steps = settings.max_steps
        self._weights = settings.weights
        self._valve = settings.valve_model
        self._observes_command = settings.observes_command
        self._senses = settings.senses
        self._noise_std = noise_std(self.n_u, settings.sensor_noise_scale)
        self._delay_steps = settings.sensor_delay_steps
        self.actuator: CommandPath = IdealActuator(self.n_u)
        """The command path (:class:`~aalc_gym.actuators.CommandPath`) of the current episodes' crafts."""
        self.actuator.reset(self.n)
        # the records are synthesised in float32; a batch keeps them so (half the memory and traffic), a single
        # craft in float64 (the same values), which spares its tiny per-step additions a cast
        dtype = np.float64 if self.n == 1 else np.float32
        self._record = np.empty((self.max_steps, RECORD_CHANNELS, self.n), dtype)  # r_k, k = 0..max_steps - 1
        self._columns = [np.zeros((self.n_obs + self.n_u, self.n)) for _ in range(2)]  # z_k and z_{k+1}, in turn
        self._history = np.zeros((2, self.history_steps, self.n))  # eta_B / s_ref, a_B / g; newest first
        self.memory_channels = settings.memory_channels
        self._memory_step = memory_step(self.memory_channels, self.dt_s, settings.memory_time_constant_s)
        # [m; y] per signal in two buffers used in turn: a step is one product from one into the other
        self._memories = [np.zeros((2, self.memory_channels + 1, self.n)) for _ in range(2)]
        n_measured = self.n_x + 2
        self._sensed = np.zeros((self._delay_steps + 1, n_measured, self.n))  # ring of the sensed rows
        self._measured = self._sensed[0]  # the rows observed now (delayed)
        self._white = np.zeros((n_measured, 1))  # white-noise std per row, observation units
        self._bias = np.zeros((n_measured, 1))
        self._errors: np.ndarray | None = None  # (max_steps + 1, n_x + 2, N) standard normals
        self._current = 0
        self.k = 0
        self._bank: tuple[SetupBank, SpectralRows] | None = None  # a setup bank's spectra, prepared once

    @property
    def nbytes(self) -> int:
        """Memory of the per-episode arrays (wave record, state, per-craft constants), bytes."""
        arrays = [a for a in vars(self).values() if isinstance(a, np.ndarray)] + self._columns + self._memories
        arrays.append(self.actuator.applied)
        return sum(a.nbytes for a in arrays)

    def start(self, episodes: list[Episode]) -> None:
        """Begin one episode per craft at its passive steady state, all pressures at their design value."""
        if len(episodes) != self.n:
            raise ValueError(f"need {self.n} episodes, got {len(episodes)}")
        setups = [e.setup for e in episodes]
        shared = all(s.dynamics is setups[0].dynamics for s in setups)
        per_craft = [s.dynamics for s in (setups[:1] if shared else setups)]
        steps, scaled_outputs, scales = step_matrices(per_craft)
        self._step, outputs = _product(_stack(steps)), _product(_stack(scaled_outputs))
        scale = scales.T  # (n_x, N or 1)
        self._state_scale = scale
        # the info from the raw observation's rows: h, theta (deg), rates, dp (Pa), then a_B (g) and s (m)
        info_scale = 1 / scale
        info_scale[1] *= 180 / math.pi
        ones = np.ones_like(scale[:1])
        info_scale = np.vstack([info_scale, ones, REL_BOW_SCALE_M * ones])
        # full rows, one column per craft: numpy multiplies those faster than a broadcast column
        self._info_scale = np.ascontiguousarray(np.broadcast_to(info_scale, (len(info_scale), self.n)))
        self.actuator = command_path(self._valve, per_craft)
        self.actuator.reset(self.n)
        sigma = np.array([s.passive_std for s in setups]).T  # (2, N): sigma_a (m/s^2), sigma_s (m)
        self._reward = reward_coefficients(self._weights, sigma, self.n_u)
        self._clearance_obs = np.array([s.clearance_m for s in setups]) * OUTPUT_SCALE[1]
        # per craft: the coefficients of (a_B / g)^2 and (s / s_ref)^2 and the clearance in s / s_ref, rows (N,);
        # one craft's as floats, for the scalar arithmetic of step_one
        coefficients = (*self._reward.output, self._clearance_obs)
        self._per_craft = tuple(c.item() for c in coefficients) if self.n == 1 else coefficients
        zeros = np.zeros(self.n)
        self._terms: tuple[tuple[Any, Any], Any, Any] = (zeros, zeros), zeros, np.zeros(self.n, bool)  # no step yet
        bow_x_m = np.array([s.dynamics.discrete.continuous.bow_x_m for s in setups])
        # eta_B / s_ref from the raw observation's rows h, theta and s
        self._wave_rows = (-HEAVE_SCALE_M / REL_BOW_SCALE_M, bow_x_m * PITCH_SCALE_RAD / REL_BOW_SCALE_M)

        z = self._columns[0]
        z[:] = 0.0  # no command before the first step
        initial = np.empty((RECORD_CHANNELS, self.n))  # x (first four states) and w at t = 0, SI
        groups: dict[int, list[int]] = {}
        for i, s in enumerate(setups):
            groups.setdefault(id(s), []).append(i)
        if len(groups) > 1 and all(s.components.period_s is not None for s in setups):
            bank = episodes[0].bank
            if bank is not None and all(e.bank is bank for e in episodes):
                initial[:] = self._synthesise_bank(bank, episodes).T
            else:
                initial[:] = self._synthesise_each(episodes).T
            groups = {}
        for members in groups.values():
            s = setups[members[0]]
            phases = np.stack([episodes[i].phase_rad for i in members])
            start = s.components.amplitude_m[:, None] * np.hstack([s.transfer.initial_state,
                                                                   s.transfer.channels[:, N_WAVE_STATES:]])
            args = s.transfer.omega_e_rad_s, record_gain(s), phases, self.dt_s, s.components.period_s
            if members[-1] - members[0] + 1 == len(members):  # contiguous: synthesise in place
                rows = slice(members[0], members[-1] + 1)
                initial[:, rows] = synthesise(*args, self._record[:, :, rows], start).T
            else:
                out = np.empty(self._record.shape[:2] + (len(members),), self._record.dtype)
                initial[:, members] = synthesise(*args, out, start).T
                self._record[:, :, members] = out
        z[:N_WAVE_STATES] = scale[:N_WAVE_STATES] * initial[:N_WAVE_STATES]
        outputs(z[: self.n_x], out=z[self.n_x : self.n_x + 2])
        z[self.n_x : self.n_x + 2] += OUTPUT_SCALE * initial[N_WAVE_STATES:]
        z[self.n_x + 2] = [s.speed_kn / REFERENCE_SPEED_KN for s in setups]
        self._columns[1][:] = z
        self._current = 0
        self.k = 0
        if self._senses:
            self._start_sensors(episodes, scale)
        if self.history_steps:  # before the first step the history holds the first samples
            self._sense(self._history[:, 0])
            self._history[:, 1:] = self._history[:, :1]
        if self.memory_channels:  # the filters start empty
            self._memories[1][:] = 0.0
            self._update_memory()

    def _synthesise_each(self, episodes: list[Episode]) -> np.ndarray:
        """Write the records of episodes of irregular seas with set-ups of their own, synthesised together in
        chunks (:func:`~aalc_gym.realisations.synthesise_rows`, their components padded to the chunk's longest);
        returns their values at t = 0 (N, 6)."""
        initial = np.empty((self.n, RECORD_CHANNELS))
        for rows in size_chunks([e.phase_rad.size for e in episodes], EACH_CHUNK):
            chunk = [episodes[i] for i in rows]
            out = np.empty(self._record.shape[:2] + (len(rows),), self._record.dtype)
            initial[rows] = synthesise_rows(self._spectral_rows([e.setup for e in chunk]), None,
                                            _padded_phases(chunk), out)
            self._record[:, :, rows] = out
        return initial

    def _synthesise_bank(self, bank: SetupBank, episodes: list[Episode]) -> np.ndarray:
        """:meth:`_synthesise_each` of episodes whose set-ups all come from ``bank``: the bank's spectra prepared
        once (kept while the stepper's episodes come from it), each episode's row gathered from them."""
        if self._bank is None or self._bank[0] is not bank:
            self._bank = bank, self._spectral_rows([e.setup for e in bank.episodes])
        index = np.array([e.bank_index for e in episodes])
        rows = self._bank[1]
        return synthesise_rows(rows, index, _padded_phases(episodes, rows.used.shape[1]), self._record)

    def _spectral_rows(self, setups: list[EpisodeSetup]) -> SpectralRows:
        """The :class:`~aalc_gym.realisations.SpectralRows` of the records of ``setups`` (irregular seas of one
        record period), their components padded to the longest."""
        count = np.array([s.components.omega_rad_s.size for s in setups])
        shape = (len(setups), int(count.max()))
        omega_e, amplitude = np.zeros(shape), np.zeros(shape)
        channels = np.zeros(shape + (RECORD_CHANNELS,), complex)
        start = np.zeros(shape + (RECORD_CHANNELS,), complex)
        outputs = np.empty((len(setups), N_WAVE_STATES, 2))
        for i, (s, size) in enumerate(zip(setups, count.tolist(), strict=True)):
            omega_e[i, :size] = s.transfer.omega_e_rad_s
            amplitude[i, :size] = s.components.amplitude_m
            channels[i, :size] = s.transfer.channels
            start[i, :size, :N_WAVE_STATES] = s.transfer.initial_state
            outputs[i] = output_matrix(s.dynamics)[:, :N_WAVE_STATES].T
        start[..., N_WAVE_STATES:] = channels[..., N_WAVE_STATES:]
        start *= amplitude[..., None]
        gain = record_gains(channels, omega_e, amplitude, outputs, self.dt_s)
        period_s = setups[0].components.period_s
        assert period_s is not None  # irregular seas
        return spectral_rows(omega_e, gain, count, self.dt_s, period_s, start)

    @property
    def _raw_observation(self) -> np.ndarray:
        """(n_obs, N) the raw observation now."""
        return self._columns[self._current][: self.n_obs]

    @property
    def command(self) -> np.ndarray:
        """(N, n) the command of the last step (fractions of dp_max), clipped and rate-limited."""
        return self.actuator.applied.T.copy()

    @property
    def state(self) -> np.ndarray:
        """(N, n_x) the true states [h (m), theta (rad), dh/dt (m/s), dtheta/dt (rad/s), dp_1..dp_n (Pa)]."""
        return (self._raw_observation[: self.n_x] / self._state_scale).T

    @property
    def measured_state(self) -> np.ndarray:
        """(N, n_x) the states as the sensors give them (with noise, bias and delay; :attr:`state` if none), SI."""
        return (self._measurement()[: self.n_x] / self._state_scale).T

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance every craft by one step under ``actions`` (N, n) in [-1, 1]; returns the reward (N,) and
        whether the bow touched the water (N,) bool."""
        outputs, effort = self._advance(self._checked(actions, (self.n, self.n_u)))
        return self._reward_of(outputs[0], outputs[1], effort[0])

    def step_one(self, action: np.ndarray) -> tuple[float, bool]:
        """:meth:`step` of the one craft (N = 1) under ``action`` (n,): its reward and contact flag as Python
        scalars, the same arithmetic run on floats rather than on one-element arrays (fewer numpy calls)."""
        if self.n != 1:
            raise RuntimeError(f"step_one steps a single craft; this stepper has {self.n}: use step")
        outputs, effort = self._advance(self._checked(action, (self.n_u,))[None])
        a_b, s = outputs[:, 0].tolist()
        return self._reward_of(a_b, s, effort.item())

    def _checked(self, actions: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
        """``actions`` as an array of ``shape``, real and finite, else a TypeError or ValueError naming them."""
        if self.k >= self.max_steps:
            raise RuntimeError(f"the episodes ended (truncated after {self.max_steps} steps): reset first")
        a = np.asarray(actions)
        if a.shape != shape:
            raise ValueError(f"action shape {a.shape} != expected {shape}")
        if a.dtype.kind not in "iuf":
            raise TypeError(f"actions must be real numbers in [-1, 1], got an array of dtype {a.dtype}")
        if not _finite_sum(a) and not np.isfinite(a).all():  # a finite sum: all finite
            raise ValueError(f"action {a} has NaN or infinite entries; actions must be finite in [-1, 1]")
        return a

    def _advance(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Step the state under checked ``actions`` (N, n); returns the new outputs [a_B / g, s / s_ref] (2, N)
        and the effort (1, N) of the applied command, sum_i w_u / n u_i^2."""
        z, z_next = self._columns[self._current], self._columns[1 - self._current]
        u = z[self.n_obs :]
        u[:] = self.actuator.apply(actions.T)
        o = z_next[: self.n_x + 2]
        self._step(z, out=o)
        r = self._record[self.k]
        o[:N_WAVE_STATES] += r[:N_WAVE_STATES]
        outputs = o[self.n_x :]
        outputs += r[N_WAVE_STATES:]
        self._current, self.k = 1 - self._current, self.k + 1
        if self._senses:
            self._sense_rows()
        if self.history_steps:
            self._history[:, 1:] = self._history[:, :-1]
            self._sense(self._history[:, 0])
        if self.memory_channels:
            self._update_memory()
        return outputs, self._reward.effort.dot(u * u)

    def _update_memory(self) -> None:
        """One step of the memory's filters on this step's sample: m = A m + b y, for both signals."""
        last, now = self._memories[1], self._memories[0]
        self._sense(last[:, -1])
        np.matmul(self._memory_step, last, out=now[:, :-1])
        self._memories.reverse()

    def _reward_of(self, a_b: Any, s: Any, effort: Any) -> tuple[Any, Any]:
        """The reward and the contact flag from the outputs a_B / g and s / s_ref and the effort: rows (N,) of
        the crafts, or with one craft Python floats (the coefficients are then floats too); keeps the terms."""
        accel_c, motion_c, clearance = self._per_craft
        accel, motion = accel_c * a_b, motion_c * s  # the two weighted motion terms (<= 0); in place on rows
        accel *= a_b
        motion *= s
        contact = s > clearance
        self._terms = (accel, motion), effort, contact
        reward = accel + motion
        reward -= effort
        reward -= self._reward.contact * contact
        return reward, contact

    def _start_sensors(self, episodes: list[Episode], state_scale: np.ndarray) -> None:
        """The episodes' sensor errors in the observation's units, and the delay line filled with the reset's
        sensed rows."""
        rows = np.vstack([state_scale, np.broadcast_to(OUTPUT_SCALE, (2, state_scale.shape[1]))])
        white_std, bias_std = self._noise_std
        self._white = white_std[:, None] * rows  # (n_x + 2, N or 1)
        draws = [e.sensor_errors for e in episodes if e.sensor_errors is not None]
        if not draws:  # a delay alone
            self._bias, self._errors = np.zeros((len(rows), 1)), None
        else:
            errors = np.stack(draws, axis=2)  # (max_steps + 2, n_x + 2, N) float32
            self._bias = errors[0] * (bias_std[:, None] * rows)
            self._errors = errors[1:]
        self._sense_rows()
        self._sensed[:] = self._sensed[0]

    def _sense_rows(self) -> None:
        """The sensed rows now (true + bias + white noise) into the delay line; :attr:`_measured` the delayed."""
        d = self._delay_steps
        now = self._sensed[self.k % (d + 1)]
        np.add(self._raw_observation[: self.n_x + 2], self._bias, out=now)
        if self._errors is not None:
            now += self._white * self._errors[self.k]
        self._measured = self._sensed[(self.k - d) % (d + 1)]

    def _measurement(self) -> np.ndarray:
        """(n_x + 2, N) the measured rows of the observation now: the sensed ones, or the true ones."""
        return self._measured if self._senses else self._raw_observation

    def _sense(self, out: np.ndarray) -> None:
        """Write the probe's wave elevation eta_B / s_ref and the bow acceleration a_B / g now into ``out`` (2, N)."""
        o = self._measurement()
        heave, pitch = self._wave_rows
        np.multiply(o[0], heave, out=out[0])
        out[0] += o[self.n_x + 1]
        out[0] += pitch * o[1]
        out[1] = o[self.n_x]

    def observation(self) -> np.ndarray:
        """(N, n + 7 + n_c + 2 H + 2 M) float32: the scaled, clipped measurements, then with a vent valve its
        n_c = n positions, the history and the memory (see the env's manual); a transposed view of a fresh
        (n_obs, N) array, so that its making stays row-wise."""
        parts = [self._measured, self._raw_observation[self.n_x + 2 :]] if self._senses else [self._raw_observation]
        if self._observes_command:
            parts.append(self.actuator.position)
        if self.history_steps:
            parts.append(self._history.reshape(-1, self.n))
        if self.memory_channels:
            parts += list(self._memories[1][:, :-1])  # the memory now
        obs = (np.concatenate(parts) if len(parts) > 1 else parts[0]).astype(np.float32)
        return clip(obs, -OBS_BOUND, OBS_BOUND).T

    def info_values(self) -> np.ndarray:
        """(n_x + 2, N) fresh: h (m), theta (deg), dh/dt (m/s), dtheta/dt (rad/s), dp_1..dp_n (Pa), a_B (g) and
        s (m) now; :data:`INFO_ROWS` names them."""
        return self._raw_observation[: self.n_x + 2] * self._info_scale

    def info(self, contact: np.ndarray) -> dict[str, np.ndarray]:
        """The step info as arrays over the crafts (see the env's manual for the keys)."""
        values = self.info_values()
        info = {key: values[row] for key, row in INFO_ROWS.items()}
        info["pressures_pa"] = values[PRESSURE_ROWS].T
        info["contact"] = contact
        info["time_s"] = np.full(self.n, self.k * self.dt_s)
        return info

    def reward_terms(self) -> dict[str, Any]:
        """The last step's reward by term, each (N,) (a float after :meth:`step_one`), adding up to the reward
        (:func:`.task.reward_terms`)."""
        return reward_terms(self._reward.contact, *self._terms)


def _finite_sum(a: np.ndarray) -> bool:
    """Whether the sum of ``a``'s entries is finite (then every entry is): one craft's few entries summed as
    Python floats, a batch's by one reduction."""
    return math.isfinite(sum(a.tolist()) if a.ndim == 1 else np.add.reduce(a, axis=None))


def _stack(matrices: np.ndarray) -> np.ndarray:
    """The one shared matrix of a stack (1, ., .), or the crafts' stacked matrices (N, ., .)."""
    return matrices[0] if len(matrices) == 1 else matrices


def _product(matrix: np.ndarray):
    """``f(z, out)`` = matrix @ z column by column: one product for a shared matrix (m, n) (``ndarray.dot``, the
    same BLAS product as ``np.matmul`` with less overhead per call), else each craft's own (N, m, n)."""
    if matrix.ndim == 2:
        return matrix.dot
    return partial(np.einsum, "nij,jn->in", matrix)


def _padded_phases(episodes: list[Episode], width: int | None = None) -> np.ndarray:
    """(N, J) the phases (rad) of ``episodes``' components, zero-padded to ``width`` J, by default the longest."""
    phases = np.zeros((len(episodes), width or max(e.phase_rad.size for e in episodes)))
    for row, e in zip(phases, episodes, strict=True):
        row[: e.phase_rad.size] = e.phase_rad
    return phases
