"""Classical ride control by discrete LQR on the env's own model (same cost as the reward).

With the bow acceleration a_B = c_a x (+ a wave part) and the relative bow motion s = c_s x + eta_B
(c_s x = h - x_B theta), each divided by the passive craft's sigma, the reward's quadratic part is

    x' Q x + u' R u,  Q = (w_a c_a' c_a / sigma_a^2 + w_s c_s' c_s / sigma_s^2) / (w_a + w_s),  R = w_u / n I,

and the discrete algebraic Riccati equation on (phi, gamma) gives u = -K x. The contact penalty is not
quadratic and is left out; the command is clipped to the actuator's range (``ControlModel.command_lower``,
``command_upper``). Clipping lowers the loop's gain, so each design must stay stable with its gain scaled by any
factor in (0, 1] (:func:`stable_under_saturation`); one that does not, a cheap-control design that only its full
gain stabilises, is redone with the effort weight doubled until it does (:func:`saturation_safe_gain`). In calm
seas, where the reward's sigmas are small and effort nearly free, such designs saturated into limit cycles
(50 times the passive cost at 30 kn, Hs 0.05 m, Tp 5 s); at the Table 2 seas the first design passes.

* :class:`LQR` feeds back the full state only (inertial unit + pressure transducers); the waves are an
  unmeasured disturbance to it.
* :class:`ProbeLQR` adds the bow wave probe. Its wave elevation eta_B = s - (h - x_B theta) (probe minus the
  inertial unit's bow motion) drives a disturbance model designed from the sea spectrum: an autoregressive
  predictor of eta_B (Yule-Walker on the spectrum's autocorrelation in encounter time) and a causal FIR
  map from past eta_B to the wave's state increment and bow acceleration (least squares over the
  spectrum, from the craft model's wave FRFs). One Riccati equation on the augmented state [x, eta_B
  history] gives feedback plus feedforward. It knows the episode's Hs and Tp (a real system would estimate
  them from the probe record) and the design model of the wave forces; it never sees the simulator's
  exact wave force. Its history is :data:`PROBE_TAPS` long with the white-noise share :data:`NUGGET` by
  default; :meth:`ProbeLQR.long` reads :data:`LONG_TAPS` with :data:`LONG_NUGGET` and fills the history's
  taps from before the episode start with their conditional means given the samples measured so far
  (:class:`Backcast`), as a craft that has been running would have them on average. With noisy sensors
  (``ControlModel.sensor_noise_scale``) both fits and the backcast add the noise of eta_B as read
  (``ControlModel.probe_noise_m2``) to the share, as a share of eta_B's variance in the episode's sea
  (:func:`white_share`): then they are the least-squares estimators from the noisy record.
* :class:`RateProbeLQR` adds the command the actuator applied last, u_{k-1}, to the probe LQR's state and
  designs for its change du_k = u_k - u_{k-1}: the cost adds ``rate_weight`` |du|^2 to the reward's quadratic
  part (its effort on u scaled by ``effort_scale``), one Riccati equation with a cross term. It knows the
  actuator only from the control model (its command bounds and slew per step, to which it clips) and reads
  u_{k-1} from the env's documented ``command``. :meth:`RateProbeLQR.tuned` builds it with the weights tuned
  per plant (``agents/tuned/rate_probe_lqr.json``, written by ``benchmarks/tune_rate_probe_lqr.py``).
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv
from scipy.linalg import solve_discrete_are, solve_toeplitz

from aalc_gym.envs.control import ControlModel
from aalc_gym.realisations import BAND
from aalc_gym.responses import PassiveModel
from aalc_gym.state_space import DiscreteModel
from aalc_gym.validation import real
from aalc_gym.waves import Sea

from ..common.plants import plant_kwargs
from .controller import ModelController, batch, single

PROBE_TAPS = 30
"""Length of the probe's eta_B history (steps): 1.5 s at dt = 0.05 s, longer than a wave takes from the
bow to the stern (about 0.9 s at 40 kn)."""

SPECTRUM_POINTS = 600
"""Frequencies of the least-squares fits over the sea's band."""

NUGGET = 1e-2
"""White-noise share added to the probe autocorrelation at lag 0: keeps the AR predictor well conditioned
and stable for narrow-band seas."""

LONG_TAPS = 300
"""The long predictor's history (steps): 15 s at dt = 0.05 s, several wave periods."""

LONG_NUGGET = 1e-6
"""The long predictor's white-noise share besides the sensors' own (:func:`white_share`): a near-exact predictor
of the band-limited probe signal where the probe is exact (the comparison's)."""

LONG_NAME = "probe_lqr_long"
"""The comparison's name of the probe LQR with the long predictor and the backcast (:meth:`ProbeLQR.long`)."""

TUNED_DIR = Path(__file__).parents[1] / "tuned"
"""The weights tuned per plant, ``<controller name>.json`` (package data)."""

RIDGE = 1e-3
"""Tikhonov weight of the FIR fit, relative to the mean diagonal of its normal matrix: neighbouring taps of
a band-limited probe signal are nearly collinear, and an unregularised fit has large alternating taps that
amplify the difference between a realisation and the spectrum."""


GAIN_FACTORS = np.linspace(0.01, 1.0, 100)
"""The factors on a design's gain at which :func:`stable_under_saturation` checks the closed loop: a clipped
command is the linear law's times a factor in (0, 1]."""

MAX_EFFORT_DOUBLINGS = 60


def stable_under_saturation(phi: np.ndarray, gamma: np.ndarray, gain: np.ndarray) -> bool:
    """Whether x+ = (phi - f gamma K) x is stable (spectral radius < 1) for every factor f of :data:`GAIN_FACTORS`.

    The states that neither the input nor the other states drive (:func:`autonomous_states`: the probe history's
    wave model) keep their own eigenvalues in every closed loop (it is block triangular), so their block is checked
    once and the factors' eigenvalues are those of the driven states alone."""
    alone = autonomous_states(phi, gamma)
    driven = np.setdiff1d(np.arange(phi.shape[0]), alone)
    if alone.size and np.abs(np.linalg.eigvals(phi[np.ix_(alone, alone)])).max() >= 1:
        return False
    a, b, k = phi[np.ix_(driven, driven)], gamma[driven], gain[:, driven]
    return all(np.abs(np.linalg.eigvals(a - f * b @ k)).max() < 1 for f in GAIN_FACTORS)


def autonomous_states(phi: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """Indices of the states of x+ = phi x + gamma u that no input and no state outside them drives."""
    alone = ~np.any(gamma != 0, axis=1)
    while True:
        keep = alone & ~np.any((phi != 0) & ~alone[None, :], axis=1)
        if np.array_equal(keep, alone):
            return np.flatnonzero(alone)
        alone = keep


def saturation_safe_gain(phi: np.ndarray, gamma: np.ndarray, rows: np.ndarray, effort: float,
                         rate: float | None = None) -> np.ndarray:
    """:func:`lqr_gain` (or with ``rate``, :func:`rate_gain`) with the effort weight doubled until the design is
    :func:`stable_under_saturation` (the rate design on its state augmented with u_{k-1})."""
    a, b = (phi, gamma) if rate is None else rate_system(phi, gamma)
    weight = effort
    for _ in range(MAX_EFFORT_DOUBLINGS):
        gain = lqr_gain(phi, gamma, rows, weight) if rate is None else rate_gain(phi, gamma, rows, weight, rate)
        if stable_under_saturation(a, b, gain):
            return gain
        weight = max(2 * weight, 1e-9)
    raise ValueError(f"no effort weight up to 2^{MAX_EFFORT_DOUBLINGS} x {effort:g} gives a design stable under "
                     f"saturation")


def lqr_gain(phi: np.ndarray, gamma: np.ndarray, rows: np.ndarray, effort: float) -> np.ndarray:
    """Gain K of u = -K x minimising sum |rows x|^2 + effort |u|^2 for x+ = phi x + gamma u."""
    q = rows.T @ rows
    r = effort * np.eye(gamma.shape[1])
    p = solve_discrete_are(phi, gamma, q, r)
    return np.linalg.solve(r + gamma.T @ p @ gamma, gamma.T @ p @ phi)


class LQR(ModelController):
    """Full-state LQR with the reward's cost (see the module docstring); one gain per sub-env of a batch."""

    name = "lqr"

    def design(self, models: list[ControlModel]) -> None:
        """The gains (N, n, n_x) of the episodes of ``models``."""
        gains = []
        for model in models:
            rows, _, effort = model.cost_rows()
            gains.append(saturation_safe_gain(model.discrete.phi, model.discrete.gamma, rows, effort))
        self.gains = np.stack(gains)
        self.command_bounds = models[0].command_lower, models[0].command_upper

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        return self.command(single(env).measured_state[None])[0]

    def act_batch(self, obs: np.ndarray, envs: VectorEnv) -> np.ndarray:
        return self.command(batch(envs).measured_state)

    def command(self, states: np.ndarray) -> np.ndarray:
        """The clipped commands (N, n) float32 for the states (N, n_x)."""
        u = -np.einsum("nij,nj->ni", self.gains, states)
        return np.clip(u, *self.command_bounds).astype(np.float32)


class ProbeLQR(ModelController):
    """LQR on [x, eta_B history] with a wave model designed from the spectrum (see the module docstring); one
    gain and probe history per sub-env of a batch. ``effort_scale`` multiplies the reward's effort weight in
    the design (1: the reward's own cost); ``nugget`` is the AR predictor's white-noise share; with
    ``backcast`` the history's samples from before the episode start are their conditional means given the
    samples measured so far (:class:`Backcast`), else zeros."""

    name = "probe_lqr"

    def __init__(self, taps: int = PROBE_TAPS, effort_scale: float = 1.0, nugget: float = NUGGET,
                 backcast: bool = False):
        if taps < 1:
            raise ValueError(f"taps must be >= 1, got {taps!r}")
        self.taps = int(taps)
        self.effort_scale = real("effort_scale", effort_scale, 0.0, 1e6, low_open=True)
        self.nugget = real("nugget", nugget, 0.0, 1.0, low_open=True)
        self.backcast = bool(backcast)
        self._backcasts: dict[bytes, Backcast] = {}

    @staticmethod
    def long() -> ProbeLQR:
        """The probe LQR with the long predictor (:data:`LONG_TAPS`, :data:`LONG_NUGGET`) and the backcast, the
        reward's own weights, named :data:`LONG_NAME`."""
        lqr = ProbeLQR(LONG_TAPS, nugget=LONG_NUGGET, backcast=True)
        lqr.name = LONG_NAME
        return lqr

    def design(self, models: list[ControlModel]) -> None:
        """The gains (N, n, n_z) of the episodes of ``models``, their probe histories emptied."""
        self.gains = np.stack([self.design_gain(model) for model in models])
        self.start_probe(models)

    def start_probe(self, models: list[ControlModel]) -> None:
        """Empty the probe histories of the episodes of ``models`` and read the probe's channel and the bounds."""
        self.history = np.zeros((len(models), self.taps))
        self.samples = 0  # the samples each history holds since the episode start
        if self.backcast:
            keys = [self._backcast(m) for m in models]
            self.backcast_groups = [(self._backcasts[key], np.array([i for i, k in enumerate(keys) if k == key]))
                                    for key in dict.fromkeys(keys)]
        model = models[0]  # the layout and the bow's position are the env's, the same in every episode
        self.bow_row = model.output_rows[1]
        index = model.observation_index["rel_bow_motion"]
        self.probe = (index, model.observation_scale[index])
        self.command_bounds = model.command_lower, model.command_upper

    def _backcast(self, model: ControlModel) -> bytes:
        """The key of the :class:`Backcast` of ``model``'s sea (built once per sea, speed, step and noise)."""
        sea = probe_sea(model)
        autocorr = probe_autocorrelation(model.passive, model.dt_s, replace(sea, hs_m=1.0), self.taps)
        share = white_share(self.nugget, model.probe_noise_m2, sea.hs_m, autocorr[0])
        key = autocorr.tobytes() + np.float64(share).tobytes()
        if key not in self._backcasts:
            self._backcasts[key] = Backcast(autocorr, share)
        return key

    def design_gain(self, model: ControlModel) -> np.ndarray:
        return self.solve(*probe_model(model, self.taps, self.nugget))

    def solve(self, phi: np.ndarray, gamma: np.ndarray, rows: np.ndarray, effort: float) -> np.ndarray:
        """The gain of the design problem of :func:`probe_system`."""
        return saturation_safe_gain(phi, gamma, rows, self.effort_scale * effort)

    def act(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        e = single(env)
        return self.commands(np.asarray(obs)[None], e.measured_state[None], e.command[None])[0]

    def act_batch(self, obs: np.ndarray, envs: VectorEnv) -> np.ndarray:
        e = batch(envs)
        return self.commands(obs, e.measured_state, e.command)

    def commands(self, obs: np.ndarray, states: np.ndarray, applied: np.ndarray) -> np.ndarray:
        """The commands (N, n) float32 for the observations (N, n_obs), measured states (N, n_x) and the commands
        the actuator applied last step (N, n; the designs in delta-u form and the MPC start from them): here the
        linear law clipped to the command bounds (it updates the probe histories: once per step)."""
        return np.clip(self.batch_law(obs, states), *self.command_bounds).astype(np.float32)

    def law(self, obs: np.ndarray, env: gym.Env) -> np.ndarray:
        """The linear control law's command before clipping (it updates the probe history: once per step)."""
        return self.batch_law(np.asarray(obs)[None], single(env).measured_state[None])[0]

    def batch_law(self, obs: np.ndarray, states: np.ndarray) -> np.ndarray:
        """:meth:`law` for the observations (N, n_obs) and states (N, n_x) of a batch: commands (N, n)."""
        return -np.einsum("nij,nj->ni", self.gains, self.augmented_state(obs, states))

    def augmented_state(self, obs: np.ndarray, states: np.ndarray) -> np.ndarray:
        """[x, eta_B history] (N, n_x + taps) of a batch, the histories updated with this step's probe (once per
        step)."""
        return np.hstack([states, self.record_probe(obs, states)])

    def record_probe(self, obs: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Push this step's eta_B (probe minus the bow motion, m) of each sub-env into the histories (N, taps)."""
        index, scale = self.probe
        eta_bow = obs[:, index].astype(float) / scale - states @ self.bow_row
        self.history = np.roll(self.history, 1, axis=1)
        self.history[:, 0] = eta_bow
        self.samples = min(self.samples + 1, self.taps)
        if not self.backcast or self.samples == self.taps:
            return self.history
        filled = self.history.copy()
        for backcast, rows in self.backcast_groups:
            filled[rows] = backcast.fill(self.history[rows], self.samples)
        return filled


class RateProbeLQR(ProbeLQR):
    """The probe LQR on [x, eta_B history, u_{k-1}] with input du_k = u_k - u_{k-1} (see the module docstring).

    Per step the design cost is |rows x + wave rows| ^2 + effort_scale (w_u / n) |u_k|^2 + rate_weight |du_k|^2,
    with du in fractions of dp_max per control step; ``rate_weight`` 0 gives the probe LQR's commands.
    """

    name = "rate_probe_lqr"

    def __init__(self, rate_weight: float = 0.0, effort_scale: float = 1.0, taps: int = PROBE_TAPS,
                 nugget: float = NUGGET, backcast: bool = False):
        super().__init__(taps, effort_scale, nugget, backcast)
        self.rate_weight = real("rate_weight", rate_weight, 0.0, 1e6)

    @classmethod
    def tuned(cls, plant: str) -> RateProbeLQR:
        """The controller with the weights tuned for ``plant`` (a name of :data:`agents.common.plants.PLANTS`)."""
        weights = tuned_weights(cls.name, plant)
        return cls(weights["rate_weight"], weights["effort_scale"])

    def design(self, models: list[ControlModel]) -> None:
        super().design(models)
        self.slew = models[0].command_slew_per_step

    def solve(self, phi: np.ndarray, gamma: np.ndarray, rows: np.ndarray, effort: float) -> np.ndarray:
        return saturation_safe_gain(phi, gamma, rows, self.effort_scale * effort, self.rate_weight)

    def commands(self, obs: np.ndarray, states: np.ndarray, applied: np.ndarray) -> np.ndarray:
        """The commands (N, n) float32 from the observations, states and last applied commands (N, n): u_{k-1}
        plus the designed change, clipped to the slew per step and to the command bounds."""
        z = np.hstack([states, self.record_probe(obs, states), applied])
        du = -np.einsum("nij,nj->ni", self.gains, z)
        u = applied + np.clip(du, -self.slew, self.slew)
        return np.clip(u, *self.command_bounds).astype(np.float32)


def probe_sea(model: ControlModel) -> Sea:
    """The episode's sea (``model.sea``: the sea oracle); ValueError for a regular wave."""
    if model.sea is None:
        raise ValueError("the probe's wave model is designed from the sea spectrum: it needs irregular waves")
    return model.sea


def probe_model(model: ControlModel, taps: int,
                nugget: float = NUGGET) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """:func:`probe_system` with the wave model of the episode's sea (:func:`probe_sea`) and the noise of its
    sensors (``model.probe_noise_m2``)."""
    return probe_system(model, probe_sea(model), taps, nugget, model.probe_noise_m2)


def probe_system(model: ControlModel, sea: Sea, taps: int, nugget: float = NUGGET,
                 noise_m2: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The probe LQR's design problem for ``model`` with the wave model of ``sea`` and eta_B read with white
    noise of variance ``noise_m2`` (m^2): the augmented (phi, gamma) on [x, eta_B history (taps)], the cost rows
    on that state and the reward's effort weight per compartment."""
    d = model.discrete
    fir, ar = wave_model(model.passive, d, sea, taps, nugget, noise_m2)
    n_x, p = d.phi.shape[0], taps
    companion = np.zeros((p, p))
    companion[0] = ar
    companion[1:, :-1] = np.eye(p - 1)
    phi = np.block([[d.phi, fir[:n_x]], [np.zeros((p, n_x)), companion]])
    gamma = np.vstack([d.gamma, np.zeros((p, d.gamma.shape[1]))])
    rows, scale, effort = model.cost_rows()
    wave_rows = np.stack([scale[0] * fir[n_x], scale[1] * np.eye(p)[0]])
    return phi, gamma, np.hstack([rows, wave_rows]), effort


def rate_gain(phi: np.ndarray, gamma: np.ndarray, rows: np.ndarray, effort: float, rate: float) -> np.ndarray:
    """Gain K of du = -K [z, u_{k-1}] minimising sum |rows z|^2 + effort |u|^2 + rate |du|^2 for
    z+ = phi z + gamma u, u = u_{k-1} + du (the state augmented with the last command)."""
    n_z, n = gamma.shape
    a, b = rate_system(phi, gamma)
    last = np.hstack([np.zeros((n, n_z)), np.eye(n)])  # u_{k-1} from the augmented state
    q = np.pad(rows.T @ rows, ((0, n), (0, n))) + effort * last.T @ last
    s = effort * last.T
    r = (effort + rate) * np.eye(n)
    p = solve_discrete_are(a, b, q, r, s=s)
    return np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a + s.T)


def rate_system(phi: np.ndarray, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The system on [z, u_{k-1}] with input du: z+ = phi z + gamma (u_{k-1} + du), u_k = u_{k-1} + du."""
    n_z, n = gamma.shape
    return np.block([[phi, gamma], [np.zeros((n, n_z)), np.eye(n)]]), np.vstack([gamma, np.eye(n)])


def tuned_weights(name: str, plant: str) -> dict[str, float]:
    """The weights of controller ``name`` tuned for ``plant``, from ``agents/tuned/<name>.json``."""
    plant_kwargs(plant)  # ValueError naming the valid plants
    table = json.loads((TUNED_DIR / f"{name}.json").read_text())
    if plant not in table:
        raise ValueError(f"{name} has no weights tuned for plant {plant!r}; tuned: {', '.join(table)}")
    return dict(table[plant]["weights"])


def wave_model(passive: PassiveModel, discrete: DiscreteModel, sea: Sea, taps: int, nugget: float = NUGGET,
               noise_m2: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Disturbance model of the probe's wave elevation eta_B (m) at steps k, k-1, .., k-taps+1, read with white
    noise of variance ``noise_m2`` (m^2).

    Returns ``fir`` (n_x + 1, taps): the wave's state increment d_k (first n_x rows) and bow acceleration
    (m/s^2, last row) ~ fir @ history, fitted by spectrum-weighted least squares with a Tikhonov weight of
    :data:`RIDGE` plus the noise's share; and ``ar`` (taps,): the one-step predictor eta_{k+1} ~ ar @ history
    from the encounter-time autocorrelation of eta_B, its lag 0 times 1 + the white share
    (:func:`white_share`: ``nugget`` plus the noise's). The normal matrix of the FIR fit is the autocorrelation's
    Toeplitz matrix, so with the noise's share on its diagonal both are the least-squares estimators from the
    noisy record. Both fits are per metre of eta_B: they weigh the spectrum's shape at Hs 1 m (whose density
    does not underflow in a calm sea), and depend on Hs only through the noise's share.
    """
    omega, weight = spectral_band(replace(sea, hs_m=1.0))
    frf = passive.wave_frf(omega)
    cont = discrete.continuous
    increment = discrete.wave_input(frf.omega_e_rad_s, frf.force)
    accel = frf.force @ (cont.bow @ cont.accel_w)
    target = np.column_stack([increment, accel]) / frf.wave_at_bow[:, None]  # per metre of eta_B
    delay = np.exp(-1j * np.outer(frf.omega_e_rad_s * discrete.dt_s, np.arange(taps)))
    w = np.sqrt(weight)[:, None]
    design = np.vstack([(w * delay).real, (w * delay).imag])
    rhs = np.vstack([(w * target).real, (w * target).imag])
    autocorr = autocorrelation(frf.omega_e_rad_s, weight, discrete.dt_s, taps + 1)
    noise_share = white_share(0.0, noise_m2, sea.hs_m, autocorr[0])
    normal = design.T @ design
    ridge = (RIDGE + noise_share) * np.trace(normal) / taps * np.eye(taps)
    fir = np.linalg.solve(normal + ridge, design.T @ rhs).T

    column = autocorr[:taps].copy()
    column[0] *= 1 + nugget + noise_share
    ar = solve_toeplitz(column, autocorr[1:])
    return fir, ar


def white_share(nugget: float, noise_m2: float, hs_m: float, variance_m2: float) -> float:
    """The wave predictor's white-noise share of eta_B's variance at lag 0: ``nugget`` plus the reading's white
    noise ``noise_m2`` (m^2) over eta_B's variance in a sea of ``hs_m`` (m), ``variance_m2`` being that at Hs
    1 m (m^2); ``nugget`` alone for an exact reading."""
    return nugget + noise_m2 / (hs_m**2 * variance_m2) if noise_m2 else nugget


def probe_autocorrelation(passive: PassiveModel, dt_s: float, sea: Sea, lags: int) -> np.ndarray:
    """(lags,) the autocorrelation R(j dt) of eta_B in encounter time (m^2), j = 0 .. lags - 1: the sea's
    density over its band (:func:`spectral_band`) times cos(omega_e j dt)."""
    omega, weight = spectral_band(sea)
    return autocorrelation(passive.wave_frf(omega).omega_e_rad_s, weight, dt_s, lags)


def spectral_band(sea: Sea) -> tuple[np.ndarray, np.ndarray]:
    """The wave models' frequencies (:data:`SPECTRUM_POINTS` over :data:`BAND` times the peak, rad/s) and the
    sea's variance at each (its density times the spacing, m^2)."""
    lo, hi = (f * sea.peak_frequency_rad_s for f in BAND)
    omega = np.linspace(lo, hi, SPECTRUM_POINTS)
    return omega, sea.density(omega) * (omega[1] - omega[0])


def autocorrelation(omega_e_rad_s: np.ndarray, weight: np.ndarray, dt_s: float, lags: int) -> np.ndarray:
    """(lags,) sum_i weight_i cos(omega_e,i j dt), j = 0 .. lags - 1: the autocorrelation of components of
    variance ``weight`` (m^2) at encounter frequencies ``omega_e_rad_s``."""
    return np.cos(np.outer(dt_s * np.arange(lags), omega_e_rad_s)) @ weight


class Backcast:
    """The conditional mean of a probe history's samples from before the episode start given those measured
    since, for a Gaussian eta_B of autocorrelation ``autocorr`` (taps,) with lag 0 times 1 + ``nugget``: with
    m samples known (history positions 0 .. m-1, newest first), positions m .. taps-1 are R_um R_mm^-1 of them
    (R the Toeplitz matrix of the autocorrelation). A linear law on the filled history is a law on the known
    samples with gains of its own for each m, causal. The maps are built once per m and kept."""

    def __init__(self, autocorr: np.ndarray, nugget: float):
        column = np.asarray(autocorr, float).copy()
        column[0] *= 1 + nugget
        lag = np.abs(np.subtract.outer(np.arange(column.size), np.arange(column.size)))
        self.covariance = column[lag]
        self._maps: dict[int, np.ndarray] = {}

    def map(self, known: int) -> np.ndarray:
        """(taps - known, known) the unknown positions' conditional means per known sample."""
        if known not in self._maps:
            c = self.covariance
            self._maps[known] = np.linalg.solve(c[:known, :known], c[:known, known:]).T
        return self._maps[known]

    def fill(self, histories: np.ndarray, known: int) -> np.ndarray:
        """The histories (N, taps) with their positions from ``known`` on replaced by the conditional means."""
        out = histories.copy()
        out[:, known:] = histories[:, :known] @ self.map(known).T
        return out
