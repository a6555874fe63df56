"""The craft's uncertain parameters (aalc_gym.parameters) and their threading into the passive model."""

import numpy as np
import pytest

from aalc_gym.equations import motion_equations
from aalc_gym.parameters import DERIVATIVE_GROUPS, DERIVATIVE_NAMES, NOMINAL, ModelParameters
from aalc_gym.presets import passive_model, sea_state

OMEGA_RAD_S = np.linspace(0.3, 4.0, 40)


def frfs(model):
    frf = model.wave_frf(OMEGA_RAD_S)
    return np.stack([frf.heave, frf.pitch, frf.bow_accel, frf.rel_bow_motion])


def test_nominal_is_the_calibrated_model_exactly():
    assert passive_model(35.0, "overweight", NOMINAL) == passive_model(35.0, "overweight")
    unit = ModelParameters.scaled({"all": 1.0})
    np.testing.assert_array_equal(frfs(passive_model(40.0, "design", unit)), frfs(passive_model(40.0)))


def test_everything_scaled_alike_leaves_the_motions_unchanged():
    """All derivatives and the mass (at the same radius of gyration, CG at the reference point) times c scale
    M, B, C and the wave force (built from the same derivatives) by c: the FRFs do not move. An independent
    route through the equations: any factor applied to only a part of them would show."""
    nominal = frfs(passive_model(30.0))
    alike = frfs(passive_model(30.0, "design", ModelParameters.scaled({"all": 1.2}, mass_scale=1.2)))
    np.testing.assert_allclose(alike, nominal, rtol=1e-10, atol=1e-12 * np.abs(nominal).max())
    derivatives_only = frfs(passive_model(30.0, "design", ModelParameters.scaled({"all": 1.2})))
    assert np.abs(derivatives_only - nominal).max() > 1e-3 * np.abs(nominal).max()


@pytest.mark.parametrize("group", list(DERIVATIVE_GROUPS))
def test_a_group_scales_its_own_terms(group):
    base = motion_equations(passive_model().craft, 40.0)
    scaled = passive_model(40.0, "design", ModelParameters.scaled({group: 0.8})).equations
    part = {"stiffness": "stiffness", "damping": "damping", "acceleration": "added_mass"}[group]
    # the heave-heave entry is made by one derivative of each group alone (Z_h, Z_w, Z_wdot)
    assert getattr(scaled, part)[0, 0] == pytest.approx(0.8 * getattr(base, part)[0, 0], rel=1e-12)
    untouched = {"stiffness", "damping", "added_mass"} - {part}
    for name in untouched:
        assert getattr(scaled, name)[0, 0] == getattr(base, name)[0, 0]


def test_mass_and_cg_apply_to_the_loading_condition():
    p = ModelParameters(mass_scale=1.1, lcg_shift_m=0.5)
    craft = passive_model(40.0, "lcg_fwd_5pct", p).craft
    base = passive_model(40.0, "lcg_fwd_5pct").craft
    assert craft.mass_kg == pytest.approx(1.1 * base.mass_kg)
    assert craft.lcg_shift_m == pytest.approx(base.lcg_shift_m + 0.5)
    assert craft.radius_of_gyration_m == base.radius_of_gyration_m


def test_authority_scales_the_pressure_per_unit_command_and_nothing_else():
    from aalc_gym.actuators import Actuators
    from aalc_gym.envs.dynamics import crafts_dynamics

    actuators, weaker = Actuators(2), ModelParameters(authority_scale=0.8)
    base, weak = crafts_dynamics([passive_model(40.0, "design", p) for p in (NOMINAL, weaker)], actuators, 0.05,
                                 [NOMINAL, weaker])
    assert weak.max_pressure_pa == pytest.approx(0.8 * base.max_pressure_pa, rel=1e-12)
    np.testing.assert_allclose(weak.discrete.gamma, 0.8 * base.discrete.gamma, rtol=1e-12, atol=0)
    np.testing.assert_allclose(weak.discrete.phi, base.discrete.phi, rtol=1e-12, atol=1e-15)  # expm rounding


def test_draw_keeps_its_stream_without_an_authority_band():
    a = ModelParameters.draw(np.random.default_rng(3))
    b = ModelParameters.draw(np.random.default_rng(3), authority_band=0.2)
    assert a.authority_scale == 1.0 and a.derivative_scale == b.derivative_scale and a.mass_scale == b.mass_scale
    assert 0.8 <= b.authority_scale <= 1.2 and b.authority_scale != 1.0


def test_a_stiffer_craft_changes_the_significant_values():
    sea = sea_state(3)
    soft = passive_model(40.0, "design", ModelParameters.scaled({"stiffness": 0.8})).significant_values(sea)
    nominal = passive_model(40.0).significant_values(sea)
    assert abs(soft["bow_accel_g"] / nominal["bow_accel_g"] - 1) > 0.01


def test_draw_is_seeded_and_within_its_bands():
    a = ModelParameters.draw(np.random.default_rng(7), derivative_band=0.2, mass_band=0.05, lcg_band_m=0.5)
    assert a == ModelParameters.draw(np.random.default_rng(7), derivative_band=0.2, mass_band=0.05, lcg_band_m=0.5)
    assert a != ModelParameters.draw(np.random.default_rng(8))
    factors = np.array([getattr(a.derivative_scale, n) for n in DERIVATIVE_NAMES])
    assert np.all(np.abs(factors - 1) <= 0.2) and np.ptp(factors) > 0
    assert abs(a.mass_scale - 1) <= 0.05 and abs(a.lcg_shift_m) <= 0.5
    assert ModelParameters.draw(np.random.default_rng(7), 0.0, 0.0, 0.0) == NOMINAL


def test_dict_round_trip():
    p = ModelParameters.scaled({"damping": 0.9, "M_q": 1.3}, mass_scale=0.95, lcg_shift_m=-0.2, authority_scale=1.1)
    assert ModelParameters.from_dict(p.as_dict()) == p
    assert ModelParameters.from_dict({}) == NOMINAL


@pytest.mark.parametrize(("make", "error", "words"), [
    (lambda: ModelParameters.scaled({"stiffness": 2.0}), ValueError, "derivative_scale.Z_h"),
    (lambda: ModelParameters.scaled({"Z_x": 1.1}), ValueError, "'Z_x'"),
    (lambda: ModelParameters(mass_scale=1.5), ValueError, "mass_scale"),
    (lambda: ModelParameters(authority_scale=0.2), ValueError, "authority_scale"),
    (lambda: ModelParameters(mass_scale=float("nan")), ValueError, "mass_scale"),
    (lambda: ModelParameters(lcg_shift_m=True), TypeError, "lcg_shift_m"),
    (lambda: ModelParameters(derivative_scale=(1.0,) * 12), TypeError, "derivative_scale"),
    (lambda: ModelParameters.from_dict({"mass": 1.0}), ValueError, "'mass'"),
    (lambda: ModelParameters.draw(np.random.default_rng(0), derivative_band=0.7), ValueError, "derivative_band"),
])
def test_bad_parameters_are_refused_by_name(make, error, words):
    with pytest.raises(error, match=words.replace(".", r"\.").replace("(", r"\(")):
        make()
