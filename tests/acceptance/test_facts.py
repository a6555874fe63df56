"""The paper's statements about the craft (F1-F7, docs/model.md section 9), each measured on the calibrated
model with the bands written out here, and the scorecard that reports them."""

import numpy as np
import pytest

from aalc_gym import facts
from aalc_gym.presets import passive_model

SPEEDS_KN = (25.0, 30.0, 35.0, 40.0, 45.0, 50.0)


@pytest.fixture(scope="module")
def card():
    model = passive_model(40.0)
    return {f.key: f for f in facts.scorecard(model.craft, model.excitation)}


def test_f1_lightly_damped_mode_near_3_rad_s():
    assert 2.8 <= facts.force_peak_rad_s(passive_model(40.0), 1) <= 3.3
    for v in SPEEDS_KN:
        assert 2.6 <= facts.force_peak_rad_s(passive_model(v), 1) <= 3.4
    assert 2.5 <= facts.force_peak_rad_s(passive_model(40.0), 0) <= 3.3


@pytest.mark.parametrize("speed_kn", [30.0, 40.0])
def test_f2_impulse_response_period_2_s(speed_kn):
    period = facts.impulse_period_s(passive_model(speed_kn))
    assert 1.85 <= period <= 2.15
    # independent route: the damped period of the least-damped pole pair of the equations of motion
    eq = passive_model(speed_kn).equations
    m_inv = np.linalg.inv(eq.mass)
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-m_inv @ eq.stiffness, -m_inv @ eq.damping]])
    poles = np.linalg.eigvals(a)
    oscillatory = poles[poles.imag > 0]
    least_damped = oscillatory[np.argmax(oscillatory.real)]
    assert period == pytest.approx(2 * np.pi / least_damped.imag, rel=0.03)


def test_f3_heave_and_bow_motion_underdamped_near_3_rad_s():
    model = passive_model(40.0)
    (w_h, r_h), (w_b, r_b) = facts.wave_peak(model, "heave"), facts.wave_peak(model, "bow_motion")
    assert 2.6 <= w_h <= 3.6 and r_h > 1.0
    assert 2.6 <= w_b <= 3.6 and r_b > 1.0
    assert r_b > r_h


@pytest.mark.parametrize("speed_kn", SPEEDS_KN)
def test_f4_pitch_less_damped_than_heave(speed_kn):
    model = passive_model(speed_kn)
    assert facts.force_magnification(model, 1) > facts.force_magnification(model, 0)


@pytest.mark.parametrize("response", ["heave", "pitch_per_slope"])
def test_f5_wave_magnification_grows_with_speed(response):
    peaks = [facts.wave_peak(passive_model(v), response)[1] for v in (30.0, 40.0, 50.0)]
    assert peaks[0] < peaks[1] < peaks[2]


def test_f6_regular_wave_contact_onset_at_40_kn():
    model = passive_model(40.0)
    onset, ratios = facts.contact_onset_m(model, np.linspace(1.0, 6.0, 501))
    assert 0.63 <= onset.min() <= 0.77
    assert 1.5 <= ratios[np.argmin(onset)] <= 2.5
    assert facts.contact_onset_m(model, np.linspace(0.25, 1.0, 76))[0].min() >= 1.2


@pytest.mark.parametrize("speed_kn", [30.0, 40.0])
@pytest.mark.parametrize("ratio", [5.0, 10.0])
def test_f7_long_waves_contoured(speed_kn, ratio):
    assert facts.heave_rao(passive_model(speed_kn), ratio) >= 0.95


def test_every_fact_holds_in_the_scorecard(card):
    assert list(card) == ["F1", "F2", "F3", "F4", "F5", "F6", "F7"]
    failed = [f"{f.key}: {c.name} = {c.value}" for f in card.values() for c in f.checks if not c.passed]
    assert not failed


def test_scorecard_reports_a_failing_check():
    """A craft that breaks a fact is reported as failing (k_yy = 0.20 L moves the mode above 3.3 rad/s)."""
    from dataclasses import replace

    model = passive_model(40.0)
    craft = replace(model.craft, radius_of_gyration_m=0.20 * model.craft.length_m)
    card = {f.key: f for f in facts.scorecard(craft, model.excitation)}
    assert not card["F1"].passed
    assert "FAIL" in facts.markdown(list(card.values()))


def test_miss_is_zero_inside_and_grows_outside():
    inside, outside = facts.Check("x", 0.70, 0.63, 0.77), facts.Check("x", 0.84, 0.63, 0.77)
    assert facts.miss(inside) == 0 and facts.miss(outside) == pytest.approx(0.5)
    assert facts.miss(facts.Check("x", 0.75, 0.63, 0.77), margin=0.03) == pytest.approx(0.01 / 0.14)
    assert facts.miss(facts.Check("y", 0.9, 0.95, None)) == pytest.approx(0.05 / 0.95)


def test_scorecard_json_round_trip(card):
    data = facts.to_json(list(card.values()))
    assert [d["fact"] for d in data] == list(card)
    assert all(d["passed"] for d in data)
    assert {"name", "value", "lower", "upper", "unit", "passed"} == set(data[0]["checks"][0])
