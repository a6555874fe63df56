"""The comparison on a plant (``--plant``): every entry on the plant's env, a run trained on another plant kept in
its own observation layout and named, the best classical entry per condition, and ``observe_command``."""

import json

import numpy as np
import pytest
import yaml

from aalc_gym.envs import JeffBEnv
from agents.cli.evaluate import main as evaluate
from agents.common.plants import PLANTS, differences, plant_kwargs, plant_of
from agents.controllers.classical import classical_controllers
from agents.controllers.controller import Passive
from agents.controllers.lqr import LQR
from agents.controllers.policy import PRETRAINED_DIR, SB3Policy, env_layout
from agents.evaluation.comparison import Comparison, compare, default_controllers
from agents.evaluation.reports import to_json, to_markdown
from agents.evaluation.rollouts import Condition

SEA_STATE_4 = Condition(3, 30.0, 4, "design", 1.98, 8.8)  # saturates the actuators
UP, DOWN = 0.5, -1.0
"""The central linear valve's applied command range (docs/model.md section 8: +0.1 p_0 up, -0.2 p_0 down)."""


@pytest.fixture(scope="module")
def on_the_valve():
    """The default entries (passive, the classical designs, the shipped policies, the bound) on the central valve,
    4 s of sea."""
    return compare(default_controllers(plant="valve"), [SEA_STATE_4], sea_time_s=4.0, plant="valve")


def test_every_entry_runs_on_the_valve_plant(on_the_valve):
    comp = on_the_valve
    classical = [c.name for c in classical_controllers("valve")]
    assert comp.controllers == ["passive", *classical, "ppo", "imitation_ppo", "clairvoyant"]
    for name, records in comp.records[0].items():
        assert records.command.min() >= DOWN and records.command.max() <= UP, name
        if name != "passive":
            assert records.command.max() == pytest.approx(UP), name  # the valve's up limit, not the ideal's 1
    data = to_json(comp)
    assert (data["plant"], data["plant_kwargs"], data["bounds"]) == ("valve", {"actuator": "linear"}, ["clairvoyant"])
    assert 0 < data["conditions"][0]["achievable_cut_share"]["lqr"] < 1


def test_policies_trained_on_the_ideal_actuator_are_named_on_the_valve(on_the_valve):
    """The shipped policies learned on the ideal actuator: they keep their layout (no valve channel) and are named."""
    expected = {"actuator": {"trained": "ideal", "here": "linear"}}
    assert to_json(on_the_valve)["trained_on_another_plant"] == {"ppo": expected, "imitation_ppo": expected}


def test_a_run_trained_on_another_plant_is_named_on_stderr_and_in_the_outputs(tmp_path, capsys):
    run = tmp_path / "run"
    run.mkdir()
    for path in PRETRAINED_DIR.iterdir():
        (run / path.name).write_bytes(path.read_bytes())
    config = yaml.safe_load((run / "config.yaml").read_text())
    config["env_kwargs"].update(actuator_time_constant_s=0.2, rate_limit_pa_s=2000.0)
    (run / "config.yaml").write_text(yaml.safe_dump(config))
    out = tmp_path / "out"
    evaluate(["compare", "--run", str(run), "--sea-time", "2", "--condition", "40/0.7/6", "--out", str(out)])
    warnings = [line for line in capsys.readouterr().err.splitlines() if line.startswith("warning:")]
    assert warnings == ["warning: ppo was trained on another plant than 'ideal', run here in its own observation "
                        "layout: actuator_time_constant_s trained 0.2, here 0.1; rate_limit_pa_s trained 2000.0, "
                        "here inf"]
    data = json.loads((out / "comparison.json").read_text())
    assert data["plant"] == "ideal"
    assert data["trained_on_another_plant"] == {"ppo": {"actuator_time_constant_s": {"trained": 0.2, "here": 0.1},
                                                        "rate_limit_pa_s": {"trained": 2000.0, "here": "inf"}}}
    text = (out / "comparison.md").read_text()
    assert text.startswith("Plant: ideal (the ideal actuator of aalc_gym/JeffB-v1)")
    assert "ppo was trained on another plant" in text and "rate_limit_pa_s trained 2000.0, here inf" in text


def test_the_shipped_runs_match_the_ideal_plant():
    policy = SB3Policy.from_run(PRETRAINED_DIR)
    assert policy.env_kwargs == {"history_steps": 10, "observe_command": False}
    assert differences(policy.trained_env_kwargs, plant_kwargs("ideal")) == {}


def test_plant_differences_compare_the_values_the_env_holds():
    assert differences({"actuator": "linear"}, {"actuator": "linear", "valve": "central",
                                                "valve_slew_per_s": 10.0}) == {}
    assert differences(PLANTS["valve"], PLANTS["valve_slow"]) == {
        "valve": ("central", "slow"), "valve_time_constant_s": (0.1, 0.2), "valve_slew_per_s": (10.0, 5.0)}
    assert differences({"sensor_noise_scale": 1.0}, {}) == {"sensor_noise_scale": (1.0, 0.0)}
    assert plant_kwargs("aalc_gym/JeffBValveRandom-v1") == {"actuator": "linear", "model_error_band": 0.2,
                                                            "sensor_noise_scale": 1.0}
    with pytest.raises(ValueError, match="valid values: ideal, valve, valve_slow, valve_nonlinear"):
        plant_kwargs("valves")


def test_plant_of_names_the_nominal_plant_of_an_env():
    assert [plant_of(PLANTS[name]) for name in PLANTS] == list(PLANTS)
    assert plant_of({"actuator": "linear", "model_error_band": 0.2, "sensor_noise_scale": 1.0}) == "valve"
    assert plant_of({"actuator": "linear", "valve": "slow", "speed_kn": 30.0}) == "valve_slow"
    with pytest.raises(ValueError, match="rate_limit_pa_s .* none of the plants ideal, valve"):
        plant_of({"rate_limit_pa_s": 1000.0})


def test_best_classical_is_the_classical_entry_of_least_cost():
    costs = {"passive": 1.0, "lqr": 0.4, "probe_lqr": 0.3, "ppo": 0.1}  # ppo is cheapest, but learned
    results = [{name: {"cost": c, "quadratic_cost": c} for name, c in costs.items()}]
    comp = Comparison([SEA_STATE_4], list(costs), results, [{}], 1.0, 1.0, [0], 0.05, [], ["lqr", "probe_lqr"],
                      "ideal", {}, {})
    assert comp.best_classical(0) == "probe_lqr"
    results[0]["lqr"]["cost"] = 0.3  # a tie: the first
    assert comp.best_classical(0) == "lqr"
    assert Comparison([SEA_STATE_4], list(costs), results, [{}], 1.0, 1.0, [0], 0.05, [], [], "ideal", {},
                      {}).best_classical(0) is None


def test_best_classical_is_reported_in_every_output(on_the_valve):
    comp = on_the_valve
    costs = {name: comp.results[0][name]["cost"] for name in ("lqr", "probe_lqr")}
    best = min(costs, key=costs.__getitem__)
    entry = to_json(comp)["conditions"][0]["best_classical"]
    assert entry["controller"] == best and entry["results"] == comp.results[0][best]
    assert entry["results"]["cost"] == min(costs.values())
    assert f"| best classical: {best} |" in to_markdown(comp)


def test_default_controllers_per_plant():
    for plant in ("ideal", "valve_nonlinear"):
        entries = default_controllers([], plant=plant)
        classical = [c.name for c in classical_controllers(plant)]
        assert [c.name for c in entries][:-1] == ["passive", *classical]
        assert [c.classical for c in entries] == [False, *[True] * len(classical), False]
    assert default_controllers([], plant="ideal")[-1].bound
    assert not default_controllers([], plant="valve_nonlinear")[-1].bound  # an estimate on the linearised valve
    with pytest.raises(ValueError, match="plant"):
        default_controllers([], plant="pump")


def test_ideal_plant_is_the_default_comparison():
    """``plant="ideal"`` makes exactly the env of a comparison without a plant: the same records."""
    cond = Condition(1, 40.0, 2, "design", 0.67, 6.0)
    default = compare([Passive(), LQR()], [cond], sea_time_s=2.0)
    ideal = compare([Passive(), LQR()], [cond], sea_time_s=2.0, plant="ideal")
    assert default.results == ideal.results
    np.testing.assert_array_equal(default.records[0]["lqr"].command, ideal.records[0]["lqr"].command)


@pytest.mark.parametrize("actuator", ["ideal", "linear", "nonlinear"])
def test_observe_command_sets_the_channel_and_nothing_else(actuator):
    """With and without the command channel the craft is stepped alike: the other channels are the same."""
    action = np.array([0.8, -0.6], np.float32)
    observed = {}
    for observe in (True, False):
        env = JeffBEnv(actuator=actuator, observe_command=observe)
        env.reset(seed=3)
        for _ in range(5):
            obs, *_ = env.step(action)
        observed[observe] = obs
        index = env.control_model().observation_index
        assert ("command_1" in index) == observe and obs.shape == (9 + 2 * observe,)
    np.testing.assert_array_equal(observed[True][:9], observed[False])
    if actuator == "ideal":  # the channel is the last applied command
        np.testing.assert_array_equal(observed[True][9:], action)
    assert env_layout({"actuator": actuator, "history_steps": 2}) == {"history_steps": 2,
                                                                      "observe_command": actuator != "ideal"}
