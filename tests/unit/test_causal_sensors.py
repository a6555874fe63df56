"""The causal optimum over every measured channel (aalc_gym.causal_sensors, aalc_gym.envs.reference): the matrix
spectral factor, the multichannel Wiener-Hopf optimum against the probe's scalar one, and its ordering."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

import aalc_gym
from aalc_gym import causal
from aalc_gym import causal_sensors as cs
from aalc_gym.causal import adjoint
from aalc_gym.envs.reference import causal_reference, measured_sensors
from aalc_gym.envs.sensors import TYPICAL_NOISE
from aalc_gym.presets import SEA_STATES
from aalc_gym.table2 import RUNS

ROWS = {run.row: run for run in RUNS}
GRID = 2**14


def row_model(row: int):
    run = ROWS[row]
    env = gym.make(aalc_gym.ENV_IDS[0]).unwrapped
    env.reset(seed=0, options={"speed_kn": run.speed_kn, "condition": run.condition, "hs_m": run.hs_m,
                               "tp_s": SEA_STATES[run.sea_state][1]})
    return env.control_model()


@pytest.fixture(scope="module", params=[1, 4])
def case(request):
    """(model, problem, the documented sensors, their optimum) of Table 2 row 1 or 4."""
    model = row_model(request.param)
    problem = causal.from_control_model(model, GRID)
    sensors = measured_sensors(model)
    return model, problem, sensors, cs.sensor_optimum(problem, sensors)


def unit_spectrum(problem, sensors):
    _, h_v = cs.measurement_transfer(problem, sensors)
    h_v = h_v / sensors.noise_std[:, None]
    return h_v @ problem.waves @ adjoint(h_v) + np.eye(len(sensors.names))


def test_measured_channels_are_the_observations_with_their_documented_noise(case):
    model, _, sensors, _ = case
    n = model.n_compartments
    assert sensors.names == ("heave", "pitch", "heave_rate", "pitch_rate", *(f"pressure_{i + 1}" for i in range(n)),
                             "bow_accel", "rel_bow_motion")
    keys = ["heave_m", "pitch_rad", "heave_rate_m_s", "pitch_rate_rad_s"] + ["pressure_pa"] * n
    expected = [TYPICAL_NOISE[k][0] for k in keys + ["bow_accel_m_s2", "rel_bow_motion_m"]]
    np.testing.assert_array_equal(sensors.noise_std, expected)
    np.testing.assert_array_equal(measured_sensors(model, 2.0).noise_std, 2 * np.array(expected))


def test_matrix_factor_identity(case):
    """L L^* = Phi to rounding (1e-12 of its largest entry), L and 1 / L causal (their impulse responses at
    negative lags below 1e-4 of the peak, measured 3.6e-5: the circular grid's wrap of a tail that the band's
    edges make decay slowly, 1e-4 of the peak at 200 s), L's lag 0 upper triangular (to that wrap) with a
    positive diagonal."""
    _, problem, sensors, _ = case
    spectrum = unit_spectrum(problem, sensors)
    factor = cs.matrix_spectral_factor(spectrum)
    np.testing.assert_allclose(factor @ adjoint(factor), spectrum, rtol=0, atol=1e-12 * np.max(np.abs(spectrum)))
    for f in (factor, np.linalg.inv(factor)):
        impulse = np.fft.ifft(f, axis=0)
        assert np.max(np.abs(impulse[GRID // 2 + 1 :])) < 1e-4 * np.max(np.abs(impulse))
    lag0 = np.fft.ifft(factor, axis=0)[0]
    assert np.max(np.abs(np.tril(lag0, -1))) < 1e-6 * np.max(np.abs(lag0))  # measured 2e-7: the wrap
    assert np.all(np.diag(lag0).real > 0)


def test_matrix_factor_of_a_known_moving_average():
    """Phi = A A^* of a minimum-phase 2 x 2 moving average A(z) = A0 + A1 z^-1 + A2 z^-2: the factor is A times a
    constant unitary matrix (to 1e-10)."""
    theta = 2 * np.pi * np.arange(512) / 512
    coefficients = np.array([[[2.0, 0.3], [-0.4, 1.5]], [[0.5, -0.2], [0.3, 0.4]], [[0.1, 0.05], [-0.1, 0.2]]])
    a = np.tensordot(np.exp(-1j * np.outer(theta, np.arange(3))), coefficients, axes=1)
    zeros = np.roots(np.fft.ifft(np.linalg.det(a)).real[:5])  # det A(z) = z^-4 (c0 z^4 + .. + c4)
    assert np.all(np.abs(zeros) < 1)  # minimum phase
    factor = cs.matrix_spectral_factor(a @ adjoint(a))
    unitary = np.linalg.solve(a, factor)
    np.testing.assert_allclose(unitary, np.broadcast_to(unitary[0], unitary.shape), atol=1e-10)
    np.testing.assert_allclose(unitary[0] @ adjoint(unitary[0]), np.eye(2), atol=1e-10)


def test_scalar_factor_is_the_cepstrum_factor(case):
    """On one channel Wilson's factor is the cepstrum's (both minimum phase, lag 0 > 0) to 1e-3 (measured 2.8e-4
    and 6.2e-4, on either grid: the two discretisations differ next to the band's edges, where the spectrum
    jumps), and the probe's optimum from either is the same: costs to 1e-9, the laws' impulse responses to 1e-5 of
    their peak (measured 3e-7 and 1e-6)."""
    _, problem, _, _ = case
    spectrum = problem.probe_spectrum(causal.PROBE_NOISE_M)
    wilson = cs.matrix_spectral_factor(spectrum[:, None, None])[:, 0, 0]
    np.testing.assert_allclose(wilson, causal.spectral_factor(spectrum), rtol=1e-3)
    scalar = causal.causal_optimum(problem)
    multi = cs.sensor_optimum(problem, cs.probe_sensor(problem.n_x, causal.PROBE_NOISE_M))
    assert multi.cost == pytest.approx(scalar.cost, rel=1e-9)
    assert multi.noncausal_cost == pytest.approx(scalar.noncausal_cost, rel=1e-12)
    np.testing.assert_allclose(multi.impulse[:, :, 0], scalar.impulse, atol=1e-5 * np.max(np.abs(scalar.impulse)))


def test_law_cost_on_the_probe_channel_is_the_scalar_law_cost(case):
    """A probe-LQR-like law (the LQR's feedback, the probe optimum's taps) on the measured channels with noise on
    the probe alone (the others 1e-9 of theirs) costs causal.law_cost's figure with that probe noise."""
    model, problem, sensors, _ = case
    k, _ = causal.lqr(problem)
    f = causal.causal_optimum(problem).taps(100)
    quiet = dataclasses.replace(sensors, noise_std=np.r_[1e-9 * sensors.noise_std[:-1], sensors.noise_std[-1]])
    taps = cs.probe_law_taps(k, f, model.output_rows)
    expected = causal.law_cost(problem, k, f, sensors.noise_std[-1])
    assert cs.sensor_law_cost(problem, quiet, taps) == pytest.approx(expected, rel=1e-9)


def test_optimum_is_reached_by_its_own_law(case):
    """The optimal law's impulse response, truncated to 100 s, evaluated as a given law on y_v, costs its J."""
    _, problem, sensors, optimum = case
    assert cs.sensor_law_cost(problem, sensors, optimum.taps(2000), model_based=True) == pytest.approx(
        optimum.cost, rel=1e-4)


def test_reference_between_bound_and_causal_laws(case):
    """non-causal (every wave known) <= non-causal on the sensors < causal optimum on the sensors < every causal
    law on the same noisy channels: the LQR on the measured state, probe-LQR-like laws (eta_B from the probe less
    the measured bow motion), the probe-only optimum's law, the optimum's own law cut short or perturbed; and it
    falls with the noise floor."""
    model, problem, sensors, optimum = case
    bound = causal.noncausal_optimum(problem)
    assert bound < optimum.noncausal_cost < optimum.cost < problem.passive_cost()
    k, _ = causal.lqr(problem)
    probe_taps = causal.causal_optimum(problem).taps(400)
    zero_k = np.zeros_like(k)
    feedback = [cs.probe_law_taps(k, np.zeros((1, problem.n_u)), model.output_rows),
                cs.probe_law_taps(k, 0.5 * probe_taps, model.output_rows),
                cs.probe_law_taps(0.5 * k, probe_taps, model.output_rows),
                cs.probe_law_taps(zero_k, probe_taps, model.output_rows)]
    taps = optimum.taps(400)
    rng = np.random.default_rng(1)
    own = [optimum.taps(60), 0.9 * taps, taps + 0.02 * np.std(taps) * rng.standard_normal(taps.shape)]
    costs = [cs.sensor_law_cost(problem, sensors, f) for f in feedback]
    costs += [cs.sensor_law_cost(problem, sensors, f, model_based=True) for f in own]
    assert min(costs) > optimum.cost
    finer = cs.sensor_optimum(problem, measured_sensors(model, 0.1))
    assert bound < finer.cost < optimum.cost


def test_causal_reference(case):
    model, problem, sensors, optimum = case
    reference = causal_reference(model, n=GRID)
    assert reference.cost == optimum.cost and reference.sensor_noncausal_cost == optimum.noncausal_cost
    assert reference.relative_cost == reference.cost / reference.passive_cost
    assert reference.lower_bound(0.3) == 0.3
    assert reference.lower_bound(0.01) == reference.relative_cost
    assert reference.noncausal_cost == causal.noncausal_optimum(problem)
    assert reference.passive_cost == problem.passive_cost()
    assert reference.noise_scale == 1.0 and reference.channels == sensors.names
    np.testing.assert_array_equal(reference.noise_std, sensors.noise_std)


def test_bad_inputs():
    model = row_model(1)
    problem = causal.from_control_model(model, 256)
    sensors = measured_sensors(model)
    with pytest.raises(ValueError, match="noise_scale"):
        causal_reference(model, 0.0)
    with pytest.raises(ValueError, match="noise_scale"):
        causal_reference(model, 11.0)
    with pytest.raises(ValueError, match="clairvoyant_cost"):
        causal_reference(model, n=256).lower_bound(float("nan"))
    with pytest.raises(ValueError, match="regular wave"):
        causal_reference(dataclasses.replace(model, sea=None))
    with pytest.raises(ValueError, match="noise_std"):
        dataclasses.replace(sensors, noise_std=np.zeros(len(sensors.names)))
    with pytest.raises(ValueError, match="channels"):
        dataclasses.replace(sensors, names=sensors.names[:-1])
    with pytest.raises(ValueError, match="positive definite"):
        cs.matrix_spectral_factor(-np.ones((256, 2, 2)) * np.eye(2))
    with pytest.raises(ValueError, match="even"):
        cs.matrix_spectral_factor(np.ones((255, 1, 1)))
    with pytest.raises(ValueError, match="unstable"):
        cs.sensor_law_cost(problem, sensors, cs.probe_law_taps(-50 * np.ones((problem.n_u, problem.n_x)),
                                                               np.zeros((1, problem.n_u)), model.output_rows))
    with pytest.raises(ValueError, match="taps must be"):
        cs.sensor_law_cost(problem, sensors, np.ones((3, 3)))


def test_matrix_factor_of_a_rational_spectrum_is_the_kalman_factor():
    """A rational spectrum, x_{k+1} = A x_k + B w_k, y_k = C x_k + v_k (w, v white, covariances I and R): the
    Kalman predictor's innovations form (the filter Riccati equation) gives Phi = L_K L_K^* with
    L_K = (I + C (zI - A)^-1 K) Re^1/2, causal and minimum phase; Wilson's factor is L_K times a constant unitary
    matrix (to 1e-9), its inverse causal to rounding (negative lags below 1e-12 of the peak)."""
    rng = np.random.default_rng(0)
    n_x, p, n = 4, 3, 1024
    a = rng.standard_normal((n_x, n_x))
    a *= 0.9 / np.max(np.abs(np.linalg.eigvals(a)))
    b, c = rng.standard_normal((n_x, 2)), rng.standard_normal((p, n_x))
    r = np.diag([0.2, 0.5, 1.0])
    z = np.exp(2j * np.pi * np.arange(n) / n)[:, None, None]
    resolvent = np.linalg.inv(z * np.eye(n_x) - a)
    h = c @ resolvent @ b
    spectrum = h @ adjoint(h) + r
    riccati = solve_discrete_are(a.T, c.T, b @ b.T, r)
    innovation = c @ riccati @ c.T + r
    gain = a @ riccati @ c.T @ np.linalg.inv(innovation)
    kalman = (np.eye(p) + c @ resolvent @ gain) @ np.linalg.cholesky(innovation)
    np.testing.assert_allclose(kalman @ adjoint(kalman), spectrum, atol=1e-10 * np.max(np.abs(spectrum)))
    assert np.max(np.abs(np.linalg.eigvals(a - gain @ c))) < 1  # L_K minimum phase
    factor = cs.matrix_spectral_factor(spectrum)
    np.testing.assert_allclose(factor @ adjoint(factor), spectrum, atol=1e-12 * np.max(np.abs(spectrum)))
    unitary = np.linalg.solve(kalman, factor)
    np.testing.assert_allclose(unitary, np.broadcast_to(unitary[0], unitary.shape), atol=1e-9)
    np.testing.assert_allclose(unitary[0] @ adjoint(unitary[0]), np.eye(p), atol=1e-9)
    for f in (factor, np.linalg.inv(factor)):
        impulse = np.fft.ifft(f, axis=0)
        assert np.max(np.abs(impulse[n // 2 + 1 :])) < 1e-12 * np.max(np.abs(impulse))


def probe_and_others(problem, sensors, scale):
    """The probe's wave elevation eta_B at its 0.03 m beside the measured channels other than the relative bow
    motion (the state, the bow acceleration) at ``scale`` times their documented noise."""
    probe = cs.probe_sensor(problem.n_x, causal.PROBE_NOISE_M)
    keep = slice(0, -1)
    return cs.Sensors(np.vstack([sensors.rows[keep], probe.rows]), np.vstack([sensors.wave[keep], probe.wave]),
                      np.r_[scale * sensors.noise_std[keep], probe.noise_std], (*sensors.names[:-1], "eta_B"))


def test_other_channels_only_lower_the_probe_optimum(case):
    """The probe's optimum with the other measured channels added: equal to the probe-only optimum (1e-6) when
    their noise is 1e6 times the documented figure, and falling as it falls (10 and 1 times), each below the
    probe-only optimum; their non-causal counterparts likewise."""
    _, problem, sensors, _ = case
    alone = causal.causal_optimum(problem)
    far = cs.sensor_optimum(problem, probe_and_others(problem, sensors, 1e6))
    assert far.cost == pytest.approx(alone.cost, rel=1e-6)
    assert far.noncausal_cost == pytest.approx(alone.noncausal_cost, rel=1e-6)
    near = [cs.sensor_optimum(problem, probe_and_others(problem, sensors, s)) for s in (10.0, 1.0)]
    assert alone.cost > near[0].cost > near[1].cost
    assert alone.noncausal_cost > near[0].noncausal_cost > near[1].noncausal_cost
