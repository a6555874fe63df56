"""The actuator's command path (aalc_gym.actuators.IdealActuator): clip to the bounds, then the slew limit per
step against the last applied command, per craft; its state and reset."""

import numpy as np
import pytest

from aalc_gym.actuators import Actuators, IdealActuator
from aalc_gym.craft import Craft


def test_clips_then_limits_the_change_per_craft():
    path = IdealActuator(2, np.array([0.1, 0.5]))  # two crafts with their own slew
    path.reset(2)
    np.testing.assert_array_equal(path.applied, np.zeros((2, 2)))
    applied = path.apply(np.array([[3.0, 3.0], [-0.05, -0.3]]))
    np.testing.assert_allclose(applied, [[0.1, 0.5], [-0.05, -0.3]])
    assert applied is path.applied  # the state: the last applied command
    # compartment 1 slews on by each craft's slew (to 0.2, 1.0); compartment 2 reaches 0 within it
    np.testing.assert_allclose(path.apply(np.array([[3.0, 3.0], [0.0, 0.0]])), [[0.2, 1.0], [0.0, 0.0]])
    path.reset(2)
    np.testing.assert_array_equal(path.applied, np.zeros((2, 2)))


def test_without_a_slew_limit_it_only_clips():
    path = IdealActuator(3, lower=-0.2, upper=0.1)
    path.reset(1)
    command = np.array([[-5.0], [0.05], [5.0]])
    np.testing.assert_array_equal(path.apply(command), [[-0.2], [0.05], [0.1]])
    np.testing.assert_array_equal(path.lower, [-0.2] * 3)
    assert np.isinf(path.slew_per_step).all()


@pytest.mark.parametrize(("kwargs", "match"), [({"lower": 1.0, "upper": -1.0}, "bounds"),
                                               ({"slew_per_step": 0.0}, "slew_per_step"),
                                               ({"slew_per_step": np.array([0.1, -1.0])}, "slew_per_step")])
def test_refuses_empty_bounds_and_a_slew_not_positive(kwargs, match):
    with pytest.raises(ValueError, match=match):
        IdealActuator(2, **kwargs)


def test_slew_per_step_is_the_rate_limit_over_a_step():
    craft = Craft()
    actuators = Actuators(2, 0.2, 0.1, rate_limit_pa_s=2000.0)
    dp_max = 0.2 * craft.cushion_pressure_pa
    assert actuators.slew_per_step(craft, 0.05) == pytest.approx(2000.0 * 0.05 / dp_max, rel=1e-14)
    assert Actuators(2).slew_per_step(craft, 0.05) == np.inf
