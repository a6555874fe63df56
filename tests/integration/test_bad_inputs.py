"""Bad input over the public surface, one table: env arguments, reset options, actions, make_vec, YAML fields,
train.py and evaluate.py arguments and run-folder files. Each case asserts the error's type, that its message
names the argument (and, for a file, never echoes what it holds), and that it is raised within seconds and a
bounded growth of the process's memory.

``python tests/integration/test_bad_inputs.py`` writes the summary, docs/bad-inputs.md (a test checks that it is
current).
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import sys
import tracemalloc
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import aalc_gym
from aalc_gym.envs import JeffBEnv, JeffBVectorEnv
from aalc_gym.envs.bounds import DT_RANGE_S, TP_RANGE_S, WAVELENGTH_RANGE_M
from tests.scripts import benchmark_script

ROOT = Path(__file__).resolve().parents[2]
SUMMARY = ROOT / "docs" / "bad-inputs.md"
PRETRAINED = ROOT / "agents" / "pretrained"
MAX_BYTES = 200 * 2**20
"""Most memory a refused input may take: growth of the process's peak resident memory (what torch, numpy and
Python allocate and touch), measured from Linux's high-water mark; elsewhere what tracemalloc traces."""
MAX_SECONDS = 20
BIG = 10**400
"""An integer beyond the float range."""
SECRET = "do-not-echo-me"


@dataclass(frozen=True)
class Case:
    """``call(tmp_path)`` must raise ``error`` with ``names`` in its message (``stderr`` of a CLI), and without
    ``absent`` (what a hostile file holds)."""

    surface: str
    label: str
    call: Any
    error: type
    names: str
    absent: str = SECRET


CASES: list[Case] = []


def case(surface: str, label: str, call, error: type, names: str, absent: str = SECRET) -> None:
    CASES.append(Case(surface, label, call, error, names, absent))


# -- env constructor arguments ---------------------------------------------------------------------------------

NUMERIC_KWARGS = {  # name: (below the range, above it), all finite
    "speed_kn": (24.9, 50.1),
    "max_pressure_ratio": (0.0, 1.5),
    "actuator_time_constant_s": (0.0, 11.0),
    "dt_s": (0.0, 0.6),
    "max_duration_seconds": (0.01, 3601.0),
    "accel_weight": (-1.0, 1e7),
    "motion_weight": (-1.0, 1e7),
    "effort_weight": (-0.5, 1e7),
    "contact_penalty": (-2.0, 1e7),
    "rate_limit_pa_s": (0.0, -5.0),
    "trough_depth_ratio": (-0.1, 1.1),
}
for name, (low, high) in NUMERIC_KWARGS.items():
    for label, value, error in [("NaN", math.nan, ValueError), ("-inf", -math.inf, ValueError),
                                ("bool", True, TypeError), ("str", "1", TypeError), ("complex", 1 + 0j, TypeError),
                                ("None", None, TypeError), ("below range", low, ValueError),
                                ("above range", high, ValueError)]:
        case("env argument", f"{name}={label}", lambda tmp, n=name, v=value: JeffBEnv(**{n: v}), error, name)
    if name != "rate_limit_pa_s":
        case("env argument", f"{name}=inf", lambda tmp, n=name: JeffBEnv(**{n: math.inf}), ValueError, name)

for label, kwargs, error, names in [
    ("max_duration_seconds=1e9", {"max_duration_seconds": 1e9}, ValueError, "max_duration_seconds"),
    ("3.6M steps (1 h at 1 ms)", {"dt_s": 0.001, "max_duration_seconds": 3600.0}, ValueError, "max_duration_seconds"),
    ("accel_weight=motion_weight=0", {"accel_weight": 0.0, "motion_weight": 0.0}, ValueError, "accel_weight"),
    ("speed_kn=(30,)", {"speed_kn": (30.0,)}, ValueError, "speed_kn"),
    ("speed_kn=(30, 40, 45)", {"speed_kn": (30.0, 40.0, 45.0)}, ValueError, "speed_kn"),
    ("speed_kn=(40, 30)", {"speed_kn": (40.0, 30.0)}, ValueError, "speed range"),
    ("speed_kn=(30, NaN)", {"speed_kn": (30.0, math.nan)}, ValueError, "speed_kn[1]"),
    ("speed_kn=(True, 40)", {"speed_kn": (True, 40.0)}, TypeError, "speed_kn[0]"),
    ("speed_kn=('30', 40)", {"speed_kn": ("30", 40.0)}, TypeError, "speed_kn[0]"),
    ("speed_kn=array", {"speed_kn": np.array([30.0, 40.0])}, TypeError, "speed_kn"),
    ("sea_state=5", {"sea_state": 5}, ValueError, "sea_state"),
    ("sea_state=2.0", {"sea_state": 2.0}, ValueError, "sea_state"),
    ("sea_state=True", {"sea_state": True}, ValueError, "sea_state"),
    ("sea_state='2'", {"sea_state": "2"}, ValueError, "sea_state"),
    ("sea_state=()", {"sea_state": ()}, ValueError, "sea_state"),
    ("sea_state=(2, 9)", {"sea_state": (2, 9)}, ValueError, "sea_state"),
    ("condition='heavy'", {"condition": "heavy"}, ValueError, "condition"),
    ("condition=1", {"condition": 1}, ValueError, "condition"),
    ("condition=('design', 'x')", {"condition": ("design", "x")}, ValueError, "condition"),
    ("condition=None", {"condition": None}, ValueError, "condition"),
    ("spectrum='pm'", {"spectrum": "pm"}, ValueError, "spectrum"),
    ("spectrum=None", {"spectrum": None}, ValueError, "spectrum"),
    ("n_compartments=3", {"n_compartments": 3}, ValueError, "n_compartments"),
    ("n_compartments=0", {"n_compartments": 0}, ValueError, "n_compartments"),
    ("n_compartments=8", {"n_compartments": 8}, ValueError, "n_compartments"),
    ("n_compartments=2.0", {"n_compartments": 2.0}, TypeError, "n_compartments"),
    ("n_compartments=True", {"n_compartments": True}, TypeError, "n_compartments"),
    ("n_compartments='4'", {"n_compartments": "4"}, TypeError, "n_compartments"),
    ("render_mode='human'", {"render_mode": "human"}, ValueError, "render_mode"),
    ("unknown argument", {"speed": 40.0}, TypeError, "speed"),
]:
    case("env argument", label, lambda tmp, kw=kwargs: JeffBEnv(**kw), error, names)

PLANT_KWARGS = {  # name: (the actuator it applies to, below the range, above it)
    "valve_time_constant_s": ("linear", 0.02, 0.31),
    "valve_up_ratio": ("linear", 0.0, 0.25),
    "valve_slew_per_s": ("linear", 0.0, -1.0),
    "valve_bias_share": ("nonlinear", 0.04, 0.21),
    "valve_fan_slope": ("nonlinear", 0.4, 1.6),
    "valve_open_area_ratio": ("nonlinear", 1.9, 4.1),
    "model_error_band": ("ideal", -0.1, 0.5),
    "sensor_noise_scale": ("ideal", -0.1, 11.0),
    "memory_time_constant_s": ("ideal", 0.005, 61.0),
}
for name, (actuator, low, high) in PLANT_KWARGS.items():
    for label, value, error in [("NaN", math.nan, ValueError), ("bool", True, TypeError), ("str", "1", TypeError),
                                ("below range", low, ValueError), ("above range", high, ValueError)]:
        case("env argument", f"{name}={label}" + (f" (actuator={actuator!r})" if actuator != "ideal" else ""),
             lambda tmp, n=name, v=value, a=actuator: JeffBEnv(actuator=a, **{n: v}), error, name)

for label, kwargs, error, names in [
    ("actuator='pump'", {"actuator": "pump"}, ValueError, "actuator"),
    ("actuator=None", {"actuator": None}, ValueError, "actuator"),
    ("valve='fast'", {"actuator": "linear", "valve": "fast"}, ValueError, "valve"),
    ("valve with the ideal actuator", {"valve": "slow"}, ValueError, "valve"),
    ("valve_up_ratio with the ideal actuator", {"valve_up_ratio": 0.1}, ValueError, "valve_up_ratio"),
    ("valve_bias_share with the linear valve", {"actuator": "linear", "valve_bias_share": 0.1}, ValueError,
     "valve_bias_share"),
    ("valve_up_ratio with the orifice valve", {"actuator": "nonlinear", "valve_up_ratio": 0.1}, ValueError,
     "valve_up_ratio"),
    ("valve_up_ratio above max_pressure_ratio", {"actuator": "linear", "max_pressure_ratio": 0.1,
                                                 "valve_up_ratio": 0.15}, ValueError, "valve_up_ratio"),
    ("actuator_time_constant_s with a valve", {"actuator": "linear", "actuator_time_constant_s": 0.2}, ValueError,
     "actuator_time_constant_s"),
    ("rate_limit_pa_s with a valve", {"actuator": "nonlinear", "rate_limit_pa_s": 4000.0}, ValueError,
     "rate_limit_pa_s"),
    ("sensor_delay_steps=-1", {"sensor_delay_steps": -1}, ValueError, "sensor_delay_steps"),
    ("sensor_delay_steps=21", {"sensor_delay_steps": 21}, ValueError, "sensor_delay_steps"),
    ("sensor_delay_steps=1.5", {"sensor_delay_steps": 1.5}, TypeError, "sensor_delay_steps"),
    ("sensor_delay_steps=True", {"sensor_delay_steps": True}, TypeError, "sensor_delay_steps"),
    ("memory_channels=-1", {"memory_channels": -1}, ValueError, "memory_channels"),
    ("memory_channels=65", {"memory_channels": 65}, ValueError, "memory_channels"),
    ("memory_channels=2.0", {"memory_channels": 2.0}, TypeError, "memory_channels"),
    ("memory_channels=True", {"memory_channels": True}, TypeError, "memory_channels"),
    ("observe_command=1", {"observe_command": 1}, TypeError, "observe_command"),
    ("observe_command='auto'", {"actuator": "linear", "observe_command": "auto"}, TypeError, "observe_command"),
]:
    case("env argument", label, lambda tmp, kw=kwargs: JeffBEnv(**kw), error, names)

for name in ("speed_kn", "dt_s", "max_duration_seconds", "accel_weight", "n_compartments", "history_steps",
             "memory_channels", "sensor_delay_steps", "rate_limit_pa_s", "sea_state"):
    case("env argument", f"{name}=10**400", lambda tmp, n=name: JeffBEnv(**{n: BIG}), ValueError, name)
case("env argument", "speed_kn=(30, 10**400)", lambda tmp: JeffBEnv(speed_kn=(30.0, BIG)), ValueError, "speed_kn[1]")
case("env argument", "valve_slew_per_s=10**400 (actuator='linear')",
     lambda tmp: JeffBEnv(actuator="linear", valve_slew_per_s=BIG), ValueError, "valve_slew_per_s")

# -- reset options ---------------------------------------------------------------------------------------------

for label, options, error, names in [
    ("speed_kn=60", {"speed_kn": 60.0}, ValueError, "speed_kn"),
    ("speed_kn=NaN", {"speed_kn": math.nan}, ValueError, "speed_kn"),
    ("speed_kn=True", {"speed_kn": True}, TypeError, "speed_kn"),
    ("speed_kn='40'", {"speed_kn": "40"}, TypeError, "speed_kn"),
    ("speed_kn=40j", {"speed_kn": 40j}, TypeError, "speed_kn"),
    ("sea_state=7", {"sea_state": 7}, ValueError, "sea_state"),
    ("sea_state=2.0", {"sea_state": 2.0}, ValueError, "sea_state"),
    ("sea_state=True", {"sea_state": True}, ValueError, "sea_state"),
    ("hs_m=-1", {"hs_m": -1.0, "tp_s": 7.0}, ValueError, "hs_m"),
    ("hs_m=0", {"hs_m": 0.0, "tp_s": 7.0}, ValueError, "hs_m"),
    ("hs_m=NaN", {"hs_m": math.nan, "tp_s": 7.0}, ValueError, "hs_m"),
    ("hs_m=inf", {"hs_m": math.inf, "tp_s": 7.0}, ValueError, "hs_m"),
    ("hs_m=True", {"hs_m": True, "tp_s": 7.0}, TypeError, "hs_m"),
    ("hs_m='1'", {"hs_m": "1", "tp_s": 7.0}, TypeError, "hs_m"),
    ("hs_m=3.2 (above the cushion)", {"hs_m": 3.2, "tp_s": 9.0}, ValueError, "hs_m"),
    ("hs_m=1e300 (was an OverflowError)", {"hs_m": 1e300, "tp_s": 8.0}, ValueError, "hs_m must be in (0, 6] m"),
    ("tp_s=0.1 (2M wave components)", {"hs_m": 1.0, "tp_s": 0.1}, ValueError, "tp_s"),
    ("tp_s=0", {"hs_m": 1.0, "tp_s": 0.0}, ValueError, "tp_s"),
    ("tp_s=3 at 50 kn over 3600 s (171 000 components)", {"hs_m": 1.0, "tp_s": 3.0, "speed_kn": 50.0}, ValueError,
     "tp_s"),
    ("tp_s=25", {"hs_m": 1.0, "tp_s": 25.0}, ValueError, "tp_s"),
    ("tp_s=NaN", {"hs_m": 1.0, "tp_s": math.nan}, ValueError, "tp_s"),
    ("tp_s=inf", {"hs_m": 1.0, "tp_s": math.inf}, ValueError, "tp_s"),
    ("tp_s=1+2j", {"hs_m": 1.0, "tp_s": 1 + 2j}, TypeError, "tp_s"),
    ("hs_m alone", {"hs_m": 1.0}, ValueError, "tp_s"),
    ("tp_s alone", {"tp_s": 8.0}, ValueError, "hs_m"),
    ("sea_state with hs_m/tp_s", {"sea_state": 3, "hs_m": 1.0, "tp_s": 8.0}, ValueError, "sea_state"),
    ("spectrum='pm'", {"spectrum": "pm"}, ValueError, "spectrum"),
    ("spectrum=1", {"spectrum": 1}, ValueError, "spectrum"),
    ("condition='heavy'", {"condition": "heavy"}, ValueError, "condition"),
    ("condition=0", {"condition": 0}, ValueError, "condition"),
    ("waves='tsunami'", {"waves": "tsunami"}, ValueError, "waves"),
    ("waves=None", {"waves": None}, ValueError, "waves"),
    ("regular wave_height_m=-0.5", {"waves": "regular", "wave_height_m": -0.5}, ValueError, "wave_height_m"),
    ("regular wave_height_m=0", {"waves": "regular", "wave_height_m": 0.0}, ValueError, "wave_height_m"),
    ("regular wave_height_m=NaN", {"waves": "regular", "wave_height_m": math.nan}, ValueError, "wave_height_m"),
    ("regular wave_height_m='1'", {"waves": "regular", "wave_height_m": "1"}, TypeError, "wave_height_m"),
    ("regular wave_height_m=3.1 (above the cushion)", {"waves": "regular", "wave_height_m": 3.1,
                                                        "wavelength_m": 100.0}, ValueError, "wave_height_m"),
    ("regular wavelength_m=1e12", {"waves": "regular", "wavelength_m": 1e12}, ValueError, "wavelength_m"),
    ("regular wavelength_m=5", {"waves": "regular", "wavelength_m": 5.0}, ValueError, "wavelength_m"),
    ("regular wavelength_m=-1", {"waves": "regular", "wavelength_m": -1.0}, ValueError, "wavelength_m"),
    ("regular wavelength_m=NaN", {"waves": "regular", "wavelength_m": math.nan}, ValueError, "wavelength_m"),
    ("regular wavelength_m=True", {"waves": "regular", "wavelength_m": True}, TypeError, "wavelength_m"),
    ("regular wave steeper than 1/7", {"waves": "regular", "wave_height_m": 2.5, "wavelength_m": 12.0},
     ValueError, "wave_height_m / wavelength_m"),
    ("regular wave_height_m=1e300", {"waves": "regular", "wave_height_m": 1e300}, ValueError,
     "wave_height_m / wavelength_m = 2.04e+298"),
    ("regular with hs_m", {"waves": "regular", "hs_m": 1.0}, ValueError, "hs_m"),
    ("regular with tp_s", {"waves": "regular", "tp_s": 8.0}, ValueError, "tp_s"),
    ("regular with sea_state", {"waves": "regular", "sea_state": 3}, ValueError, "sea_state"),
    ("regular with spectrum", {"waves": "regular", "spectrum": "jonswap"}, ValueError, "spectrum"),
    ("irregular with wave_height_m", {"wave_height_m": 0.5}, ValueError, "wave_height_m"),
    ("irregular with wavelength_m", {"waves": "irregular", "wavelength_m": 50.0}, ValueError, "wavelength_m"),
    ("model_parameters a list", {"model_parameters": [1.0]}, TypeError, "model_parameters"),
    ("model_parameters=True", {"model_parameters": True}, TypeError, "model_parameters"),
    ("model_parameters unknown key", {"model_parameters": {"scale_Z_x": 1.0}}, ValueError, "scale_Z_x"),
    ("model_parameters scale_M_q=2", {"model_parameters": {"scale_M_q": 2.0}}, ValueError, "scale_M_q"),
    ("model_parameters scale_Z_h=NaN", {"model_parameters": {"scale_Z_h": math.nan}}, ValueError, "scale_Z_h"),
    ("model_parameters scale_Z_h='1'", {"model_parameters": {"scale_Z_h": "1"}}, TypeError, "scale_Z_h"),
    ("model_parameters mass_scale=1.5", {"model_parameters": {"mass_scale": 1.5}}, ValueError, "mass_scale"),
    ("model_parameters lcg_shift_m=5", {"model_parameters": {"lcg_shift_m": 5.0}}, ValueError, "lcg_shift_m"),
    ("unknown option", {"speed": 40.0}, ValueError, "speed"),
    ("speed_kn=10**400", {"speed_kn": BIG}, ValueError, "speed_kn"),
    ("hs_m=10**400", {"hs_m": BIG, "tp_s": 7.0}, ValueError, "hs_m"),
    ("tp_s=10**400", {"hs_m": 1.0, "tp_s": BIG}, ValueError, "tp_s"),
    ("regular wavelength_m=10**400", {"waves": "regular", "wavelength_m": BIG}, ValueError, "wavelength_m"),
    ("model_parameters mass_scale=10**400", {"model_parameters": {"mass_scale": BIG}}, ValueError, "mass_scale"),
    ("options a list", [("speed_kn", 40.0)], TypeError, "options"),
]:
    long = "3600" in label
    case("reset option", label, lambda tmp, o=options, d=3600.0 if long else 60.0:
         JeffBEnv(max_duration_seconds=d).reset(seed=0, options=o), error, names)
case("reset option", "hs_m=6.5 with trough_depth_ratio=0 (no cushion limit)", lambda tmp: JeffBEnv(
    trough_depth_ratio=0.0).reset(seed=0, options={"hs_m": 6.5, "tp_s": 9.0}), ValueError, "hs_m must be in (0, 6] m")

for label, seed, error in [("seed=-1", -1, gym.error.Error), ("seed=1.5", 1.5, gym.error.Error)]:
    case("reset option", label, lambda tmp, s=seed: JeffBEnv().reset(seed=s), error, "Seed")

# -- actions ---------------------------------------------------------------------------------------------------


def step(action):
    env = JeffBEnv(n_compartments=4)
    env.reset(seed=0)
    return env.step(action)


for label, action, error in [
    ("NaN", [math.nan, 0, 0, 0], ValueError), ("inf", [0, math.inf, 0, 0], ValueError),
    ("-inf", [0, 0, -math.inf, 0], ValueError), ("shape (3,)", np.zeros(3), ValueError),
    ("shape (4, 1)", np.zeros((4, 1)), ValueError), ("scalar", 0.0, ValueError),
    ("complex", np.zeros(4, complex), TypeError), ("strings", ["0", "0", "0", "0"], TypeError),
    ("bools", np.ones(4, bool), TypeError), ("objects", [None] * 4, TypeError),
    ("a dict", {"u": 0}, ValueError), ("10**400", [BIG, 0, 0, 0], TypeError),
]:
    case("action", label, lambda tmp, a=action: step(a), error, "action")


def valve_step(action):
    env = JeffBEnv(actuator="nonlinear")
    env.reset(seed=0)
    return env.step(action)


for label, action, error in [("NaN on the orifice valve", [math.nan, 0], ValueError),
                             ("shape (4,) on the orifice valve", np.zeros(4), ValueError)]:
    case("action", label, lambda tmp, a=action: valve_step(a), error, "action")


def vector_step(actions):
    envs = JeffBVectorEnv(num_envs=2, n_compartments=4)
    envs.reset(seed=0)
    return envs.step(actions)


for label, actions, error in [("vector NaN", np.full((2, 4), math.nan), ValueError),
                              ("vector shape (3, 4)", np.zeros((3, 4)), ValueError),
                              ("vector complex", np.zeros((2, 4), complex), TypeError)]:
    case("action", label, lambda tmp, a=actions: vector_step(a), error, "action")

# -- make_vec and the vector env -------------------------------------------------------------------------------


def make_vec(num_envs=2, **kwargs):
    return gym.make_vec(aalc_gym.ENV_IDS[0], num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


for label, num_envs, error in [("num_envs=0", 0, ValueError), ("num_envs=-1", -1, ValueError),
                               ("num_envs=2.7", 2.7, TypeError), ("num_envs=True", True, TypeError),
                               ("num_envs='4'", "4", TypeError), ("num_envs=1e9", 1e9, TypeError),
                               ("num_envs=10**9", 10**9, ValueError), ("num_envs=100000", 100_000, ValueError)]:
    case("make_vec", label, lambda tmp, n=num_envs: make_vec(n), error, "num_envs")
case("make_vec", "num_envs=60000 x 1 h episodes (21 GB of records)",
     lambda tmp: make_vec(60_000, max_duration_seconds=3600.0), ValueError, "num_envs")
case("make_vec", "num_envs=10**400", lambda tmp: make_vec(BIG), ValueError, "num_envs")
case("make_vec", "dt_s=NaN", lambda tmp: make_vec(dt_s=math.nan), ValueError, "dt_s")
case("make_vec", "render_mode='rgb_array'", lambda tmp: JeffBVectorEnv(2, render_mode="rgb_array"), ValueError,
     "render")
for label, seed, error in [("seed list too long", [1, 2, 3], ValueError), ("seed=2.5", 2.5, TypeError),
                           ("seed=[-1, 0]", [-1, 0], ValueError), ("seed='0'", "0", TypeError)]:
    case("make_vec", label, lambda tmp, s=seed: JeffBVectorEnv(num_envs=2).reset(seed=s), error, "seed")

# -- YAML fields of a training configuration -------------------------------------------------------------------


def nested(depth: int, leaf: Any = 1) -> Any:
    """``leaf`` in ``depth`` nested lists."""
    for _ in range(depth):
        leaf = [leaf]
    return leaf


def alias_bomb(levels: int = 9) -> str:
    """YAML of a few hundred bytes whose nested aliases stand for 9**levels strings."""
    lines = ['a0: &a0 ["x","x","x","x","x","x","x","x","x"]']
    lines += [f"a{i}: &a{i} [{','.join([f'*a{i - 1}'] * 9)}]" for i in range(1, levels)]
    return "\n".join(lines) + f"\nn_envs: *a{levels - 1}\n"


def config(**fields):
    from agents.runs.config import TrainConfig

    return TrainConfig.from_mapping(fields, "ppo.yaml")


for field, values in {
    "total_timesteps": [("true", True, TypeError), ("0", 0, ValueError), ("-5", -5, ValueError),
                        ("2.5", 2.5, TypeError), ("'100'", "100", TypeError), ("1e20", 1e20, TypeError),
                        ("10**11", 10**11, ValueError)],
    "n_envs": [("10**400", BIG, ValueError), ("0", 0, ValueError), ("2.7", 2.7, TypeError), ("true", True, TypeError),
               ("2000", 2000, ValueError)],
    "vec_env": [("ray", "ray", ValueError), ("1", 1, ValueError)],
    "torch_threads": [("0", 0, ValueError), ("1.5", 1.5, TypeError)],
    "learning_rate": [("10**400", BIG, ValueError), ("0", 0.0, ValueError), ("-1", -1.0, ValueError),
                      ("NaN", math.nan, ValueError),
                      ("'3e-4' (YAML reads a string)", "3e-4", TypeError), ("2", 2.0, ValueError)],
    "lr_schedule": [("cosine", "cosine", ValueError)],
    "n_steps": [("0", 0, ValueError), ("1.5", 1.5, TypeError)],
    "batch_size": [("1", 1, ValueError), ("0", 0, ValueError), ("larger than a rollout", 10**6, ValueError)],
    "n_epochs": [("0", 0, ValueError), ("10001", 10001, ValueError)],
    "gamma": [("10**400", BIG, ValueError), ("0", 0.0, ValueError), ("1.5", 1.5, ValueError),
              ("NaN", math.nan, ValueError),
              ("true", True, TypeError)],
    "gae_lambda": [("-0.1", -0.1, ValueError), ("1.1", 1.1, ValueError)],
    "clip_range": [("0", 0.0, ValueError), ("-0.2", -0.2, ValueError)],
    "ent_coef": [("-1", -1.0, ValueError), ("NaN", math.nan, ValueError)],
    "vf_coef": [("-1", -1.0, ValueError)],
    "max_grad_norm": [("0", 0.0, ValueError), ("inf", math.inf, ValueError)],
    "net_arch": [("nested 5000 deep", nested(5000), TypeError), ("[10**400]", [BIG], ValueError),
                 ("[0]", [0], ValueError), ("[64, -1]", [64, -1], ValueError), ("'64'", "64", TypeError),
                 ("[64.5]", [64.5], TypeError), ("[true]", [True], TypeError), ("[100000]", [10**5], ValueError),
                 ("20 layers", [8] * 20, TypeError)],
    "log_std_init": [("100", 100.0, ValueError), ("NaN", math.nan, ValueError)],
    "norm_obs": [("'yes'", "yes", TypeError), ("1", 1, TypeError)],
    "norm_reward": [("0", 0, TypeError)],
    "clip_obs": [("-1", -1.0, ValueError), ("0", 0.0, ValueError), ("NaN", math.nan, ValueError)],
    "eval_freq_steps": [("0", 0, ValueError)],
    "n_eval_episodes": [("0", 0, ValueError)],
    "checkpoint_freq_steps": [("-1", -1, ValueError)],
    "critic_warmup_steps": [("-1", -1, ValueError), ("0.5", 0.5, TypeError)],
    "activation": [("sigmoid", "sigmoid", ValueError), ("1", 1, ValueError)],
    "use_sde": [("'true'", "true", TypeError)],
    "sde_sample_freq": [("-2", -2, ValueError), ("1.5", 1.5, TypeError)],
    "env_id": [("CartPole-v1", "CartPole-v1", ValueError), ("3", 3, ValueError)],
    "env_kwargs": [("a list", [1, 2], TypeError), ("speed_kn: 60", {"speed_kn": 60.0}, ValueError),
                   ("dt_s: NaN", {"dt_s": math.nan}, ValueError), ("max_duration_seconds: 1e9",
                                                                  {"max_duration_seconds": 1e9}, ValueError),
                   ("motion_weight: NaN", {"motion_weight": math.nan}, ValueError),
                   ("speed_kn: 10**400", {"speed_kn": BIG}, ValueError)],
}.items():
    for label, value, error in values:
        case("YAML field", f"{field}: {label}", lambda tmp, f=field, v=value: config(**{f: v}), error, field)
case("YAML field", "env_kwargs: {foo: 1}", lambda tmp: config(env_kwargs={"foo": 1}), TypeError, "foo")
case("YAML field", "learning_rat (unknown)", lambda tmp: config(learning_rat=1e-3), ValueError, "learning_rat")
case("YAML field", "n_steps x n_envs above the rollout bound", lambda tmp: config(n_steps=10**6, n_envs=8),
     ValueError, "n_steps x n_envs")
for label, fields, error, names in [
    ("algo: dqn", {"algo": "dqn"}, ValueError, "algo"),
    ("algo: 3", {"algo": 3}, ValueError, "algo"),
    ("algo: [sac]", {"algo": ["sac"]}, ValueError, "algo"),
    ("ppo with buffer_size (SAC's)", {"buffer_size": 1000}, ValueError, "buffer_size"),
    ("ppo with ent_coef: auto", {"ent_coef": "auto"}, TypeError, "ent_coef"),
    ("ppo_lstm with critic_warmup_steps (PPO's)", {"algo": "ppo_lstm", "critic_warmup_steps": 10}, ValueError,
     "critic_warmup_steps"),
    ("ppo_lstm: lstm_hidden_size: 0", {"algo": "ppo_lstm", "lstm_hidden_size": 0}, ValueError, "lstm_hidden_size"),
    ("ppo_lstm: n_lstm_layers: 11", {"algo": "ppo_lstm", "n_lstm_layers": 11}, ValueError, "n_lstm_layers"),
    ("sac with n_epochs (PPO's)", {"algo": "sac", "n_epochs": 5}, ValueError, "n_epochs"),
    ("sac with log_std_init", {"algo": "sac", "log_std_init": -1.0}, ValueError, "log_std_init"),
    ("sac: buffer_size: 0", {"algo": "sac", "buffer_size": 0}, ValueError, "buffer_size"),
    ("sac: buffer_size: 1.5", {"algo": "sac", "buffer_size": 1.5}, TypeError, "buffer_size"),
    ("sac: buffer_size above the replay bound", {"algo": "sac", "buffer_size": 10**8}, ValueError, "buffer_size"),
    ("sac: learning_starts: -1", {"algo": "sac", "learning_starts": -1}, ValueError, "learning_starts"),
    ("sac: train_freq: 0", {"algo": "sac", "train_freq": 0}, ValueError, "train_freq"),
    ("sac: gradient_steps: 0", {"algo": "sac", "gradient_steps": 0}, ValueError, "gradient_steps"),
    ("sac: tau: 0", {"algo": "sac", "tau": 0.0}, ValueError, "tau"),
    ("sac: tau: 1.5", {"algo": "sac", "tau": 1.5}, ValueError, "tau"),
    ("sac: ent_coef: autox", {"algo": "sac", "ent_coef": "autox"}, TypeError, "ent_coef"),
    ("sac: ent_coef: auto_-1", {"algo": "sac", "ent_coef": "auto_-1"}, ValueError, "ent_coef"),
    ("sac: ent_coef: auto_x", {"algo": "sac", "ent_coef": "auto_x"}, TypeError, "ent_coef"),
    ("sac: ent_coef: NaN", {"algo": "sac", "ent_coef": math.nan}, ValueError, "ent_coef"),
    ("sac: n_critics: 0", {"algo": "sac", "n_critics": 0}, ValueError, "n_critics"),
    ("sac: n_critics: 11", {"algo": "sac", "n_critics": 11}, ValueError, "n_critics"),
    ("tqc: n_quantiles: 0", {"algo": "tqc", "n_quantiles": 0}, ValueError, "n_quantiles"),
    ("tqc: dropping every quantile", {"algo": "tqc", "n_quantiles": 5, "top_quantiles_to_drop_per_net": 5},
     ValueError, "top_quantiles_to_drop_per_net"),
    ("crossq with tau (no target network)", {"algo": "crossq", "tau": 0.01}, ValueError, "tau"),
    ("crossq: policy_delay: 0", {"algo": "crossq", "policy_delay": 0}, ValueError, "policy_delay"),
]:
    case("YAML field", label, lambda tmp, f=fields: config(**f), error, names)
case("YAML field", "file: a list, not a mapping", lambda tmp: yaml_file(tmp, "- 1\n- 2\n"), ValueError, "ppo.yaml")


def yaml_file(tmp: Path, text: str):
    from agents.runs.config import TrainConfig

    path = tmp / "ppo.yaml"
    path.write_bytes(text.encode(errors="surrogateescape"))
    return TrainConfig.from_yaml(path)


def special_file(tmp: Path, path: Path, link: str | None, text: str = "") -> None:
    """``path`` made a symbolic link to ``link`` (``TMP`` for the case's folder; ``text`` written there first) or,
    without one, a named pipe."""
    if path.exists() or path.is_symlink():
        path.unlink()
    if link is None:
        os.mkfifo(path)
        return
    target = Path(link.replace("TMP", str(tmp)))
    if text:
        target.write_text(text)
    path.symlink_to(target)


def special_yaml(tmp: Path, link: str | None):
    from agents.runs.config import TrainConfig

    special_file(tmp, tmp / "ppo.yaml", link)
    return TrainConfig.from_yaml(tmp / "ppo.yaml")


for label, text in [("YAML syntax error", "n_envs: [1, 2\n"),
                    ("python tag", "n_envs: !!python/object/apply:os.getpid []\n"),
                    (f"nested aliases (a {len(alias_bomb())}-byte bomb)", alias_bomb()),
                    ("nested 10000 deep", "n_envs: " + "[" * 10_000 + "]" * 10_000 + "\n"),
                    ("an integer of 5000 digits", "n_envs: " + "9" * 5000 + "\n"),
                    ("a syntax error beside a secret", f"n_envs: [{SECRET}\nfoo: : {SECRET}\n"),
                    ("not UTF-8", "n_envs: 1\n\udcff\n"),
                    ("larger than 32 kB", "# a comment\n" * 3000)]:
    case("YAML field", f"file: {label}", lambda tmp, t=text: yaml_file(tmp, t), ValueError, "ppo.yaml")
for label, link in [("a link to /dev/urandom", "/dev/urandom"), ("a link to /dev/zero", "/dev/zero"),
                    ("a named pipe", None), ("a link to a folder", "TMP")]:
    case("YAML field", f"file: {label}", lambda tmp, li=link: special_yaml(tmp, li), ValueError, "ppo.yaml")

# -- train.py and evaluate.py arguments ------------------------------------------------------------------------


def cli(module: str, argv: list[str], tmp: Path):
    """Run ``module.main(argv)`` in-process; its errors are argparse's: SystemExit(2), one line on stderr."""
    import importlib

    main = importlib.import_module(module).main
    argv = [a.replace("TMP", str(tmp)) for a in argv]
    main(argv)


for label, argv, names in [
    ("--timesteps 0", ["--timesteps", "0"], "--timesteps"), ("--timesteps -1", ["--timesteps", "-1"], "--timesteps"),
    ("--timesteps 2.5", ["--timesteps", "2.5"], "--timesteps"),
    ("--timesteps abc", ["--timesteps", "abc"], "--timesteps"),
    ("--timesteps nan", ["--timesteps", "nan"], "--timesteps"),
    ("--timesteps 1e20", ["--timesteps", "1e20"], "--timesteps"),
    ("--n-envs 0", ["--n-envs", "0"], "--n-envs"), ("--n-envs 2.7", ["--n-envs", "2.7"], "--n-envs"),
    ("--seed -1", ["--seed", "-1"], "--seed"), ("--seed 1.5", ["--seed", "1.5"], "--seed"),
    ("--compare-seconds nan", ["--compare-seconds", "nan"], "--compare-seconds"),
    ("--compare-seconds -1", ["--compare-seconds", "-1"], "--compare-seconds"),
    ("--compare-seconds inf", ["--compare-seconds", "inf"], "--compare-seconds"),
    ("--compare-seconds 1e12", ["--compare-seconds", "1e12"], "--compare-seconds"),
    ("--env-id Foo-v0", ["--env-id", "Foo-v0", "--out", "TMP/run"], "env_id"),
    ("--config missing", ["--config", "TMP/missing.yaml"], "missing.yaml"),
    ("--resume on an empty folder", ["--resume", "--out", "TMP"], "--resume"),
    ("--resume with --overwrite", ["--resume", "--overwrite"], "--overwrite"),
    ("--resume with --seed", ["--resume", "--seed", "3", "--out", "TMP"], "--seed"),
    ("--out a file", ["--out", "TMP/file", "--timesteps", "8"], "--out"),
    ("--out not empty", ["--out", "TMP", "--timesteps", "8"], "--overwrite"),
    ("--init-from missing", ["--init-from", "TMP/missing", "--out", "TMP/run"], "missing"),
    ("--init-from with --resume", ["--init-from", "TMP", "--resume", "--out", "TMP"], "--init-from"),
    ("--init-from with --seeds", ["--init-from", "TMP", "--seeds", "0", "1", "--out", "TMP/run"], "--init-from"),
    ("--timesteps of 400 digits", ["--timesteps", str(BIG)], "--timesteps"),
    ("--seed of 400 digits", ["--seed", str(BIG)], "--seed"),
    ("--n-envs of 400 digits", ["--n-envs", str(BIG)], "--n-envs"),
    ("--compare-seconds of 400 digits", ["--compare-seconds", str(BIG)], "--compare-seconds"),
    ("--config of nested aliases", ["--config", "TMP/bomb.yaml", "--out", "TMP/run"], "bomb.yaml"),
    ("--config a link to /dev/urandom", ["--config", "TMP/urandom.yaml", "--out", "TMP/run"], "urandom.yaml"),
    ("--algo dqn", ["--algo", "dqn"], "--algo"),
    ("--algo with --config", ["--algo", "sac", "--config", "ppo.yaml"], "--config"),
    ("--algo sac with --init-from", ["--algo", "sac", "--init-from", "TMP/missing", "--out", "TMP/run"],
     "--init-from"),
    ("--algo with --resume", ["--algo", "sac", "--resume", "--out", "TMP/sacrun"], "--algo"),
    ("--resume of a SAC run", ["--resume", "--out", "TMP/sacrun", "--timesteps", "50"], "--resume"),
    ("--time-budget 0", ["--time-budget", "0"], "--time-budget"),
    ("--time-budget -1", ["--time-budget", "-1"], "--time-budget"),
    ("--time-budget nan", ["--time-budget", "nan"], "--time-budget"),
    ("--time-budget inf", ["--time-budget", "inf"], "--time-budget"),
    ("--time-budget 1e12", ["--time-budget", "1e12"], "--time-budget"),
    ("--time-budget abc", ["--time-budget", "abc"], "--time-budget"),
]:
    case("train.py argument", label, lambda tmp, a=argv: cli("train", a, tmp), SystemExit, names)

for label, argv, names in [
    ("--sea-time 0", ["--sea-time", "0"], "--sea-time"), ("--sea-time -1", ["--sea-time", "-1"], "--sea-time"),
    ("--sea-time nan", ["--sea-time", "nan"], "--sea-time"), ("--sea-time inf", ["--sea-time", "inf"], "--sea-time"),
    ("--sea-time 1e12", ["--sea-time", "1e12"], "--sea-time"), ("--sea-time abc", ["--sea-time", "abc"], "--sea-time"),
    ("--sea-time of 400 digits", ["--sea-time", str(BIG)], "--sea-time"),
    ("--run whose config.yaml is nested aliases", ["--run", "TMP/bombrun"], "config.yaml"),
    ("--run whose policy.json links to /dev/zero", ["--run", "TMP/zerorun"], "policy.json"),
    ("--condition 35/1.2/0.1", ["--condition", "35/1.2/0.1"], "Tp"),
    ("--condition 35/1.2", ["--condition", "35/1.2"], "condition"),
    ("--condition 35/x/8", ["--condition", "35/x/8"], "condition"),
    ("--condition 60/1.2/8", ["--condition", "60/1.2/8"], "speed"),
    ("--condition 35/-1/8", ["--condition", "35/-1/8"], "Hs"),
    ("--condition 35/4/8", ["--condition", "35/4/8"], "Hs"),
    ("--condition 35/1e-7/8 (calm: costs relative to a vanishing passive cost)", ["--condition", "35/1e-7/8"],
     "Hs must be in [0.01"),
    ("--condition 35/nan/8", ["--condition", "35/nan/8"], "Hs"),
    ("--condition 35/1.2/8/heavy", ["--condition", "35/1.2/8/heavy"], "loading"),
    ("--run missing", ["--run", "TMP/missing"], "missing"),
    ("--run a file", ["--run", "TMP/file"], "file"),
    ("--run of pickles", ["--run", "TMP/pickled"], "--trust-pickle"),
    ("--plant valves", ["--plant", "valves"], "valve_nonlinear"),
    ("unknown subcommand", ["tables"], "tables"),
]:
    argv = argv if label == "unknown subcommand" else ["compare", *argv, "--out", "TMP/out"]
    case("evaluate.py argument", label, lambda tmp, a=argv: cli("evaluate", a, tmp), SystemExit, names)

# -- run-folder files ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Special:
    """A file made a symbolic link to ``link`` (``TMP``: the case's folder; ``text`` written there first) or, with
    no link, a named pipe."""

    link: str | None = None
    text: str = ""


@dataclass(frozen=True)
class Tensors:
    """Weights changed by ``change`` (a function of the tensors by name)."""

    change: Any


def run_folder(tmp: Path, name: str, edit) -> None:
    """The shipped run folder with ``name`` edited by ``edit`` (a JSON document to change, bytes, a
    :class:`Special` file or :class:`Tensors`)."""
    import safetensors.torch

    from agents.runs.run_folder import load_run

    folder = tmp / "run"
    folder.mkdir()
    for path in PRETRAINED.iterdir():
        (folder / path.name).write_bytes(path.read_bytes())
    path = folder / name
    if isinstance(edit, bytes):
        path.write_bytes(edit)
    elif edit is None:
        path.unlink()
    elif isinstance(edit, Special):
        special_file(tmp, path, edit.link, edit.text)
    elif isinstance(edit, Tensors):
        safetensors.torch.save_file(edit.change(safetensors.torch.load_file(path)), path)
    else:
        data = json.loads(path.read_text())
        edit(data)
        path.write_text(json.dumps(data))
    load_run(folder)


def setter(*keys_value):
    *keys, value = keys_value

    def edit(data):
        for key in keys[:-1]:
            data = data[key]
        data[keys[-1]] = value

    return edit


for name, label, edit, error, names in [
    ("policy.json", "not JSON", b"{", ValueError, "policy.json"),
    ("policy.json", "a list", b"[]", ValueError, "policy.json"),
    ("policy.json", "format", setter("format", "other"), ValueError, "policy.json"),
    ("policy.json", "version 2", setter("version", 2), ValueError, "version"),
    ("policy.json", "algorithm 'Evil'", setter("algorithm", "Evil"), ValueError, "algorithm"),
    ("policy.json", "algorithm 3", setter("algorithm", 3), ValueError, "algorithm"),
    ("policy.json", "policy_class os.system", setter("policy_class", "os.system"), ValueError, "os.system"),
    ("policy.json", "policy_class builtins.eval", setter("policy_class", "builtins.eval"), ValueError, "builtins"),
    ("policy.json", "policy_class a torch layer", setter("policy_class", "torch.nn.modules.linear.Linear"),
     ValueError, "BasePolicy"),
    ("policy.json", "activation_fn subprocess.Popen", setter("policy_kwargs", "activation_fn",
                                                             {"class": "subprocess.Popen"}), ValueError, "subprocess"),
    ("policy.json", "net_arch [60000, 60000] (29 GB)", setter("policy_kwargs", "net_arch", [60000, 60000]),
     ValueError, "net_arch"),
    ("policy.json", "net_arch [10**6]", setter("policy_kwargs", "net_arch", [10**6]), ValueError, "integers"),
    ("policy.json", "net_arch [-3]", setter("policy_kwargs", "net_arch", [-3]), ValueError, "net_arch"),
    ("policy.json", "log_std_init NaN", setter("policy_kwargs", "log_std_init", math.nan), ValueError, "nan"),
    ("policy.json", "observation shape [0]", setter("observation_space", "shape", [0]), ValueError, "shape"),
    ("policy.json", "observation shape 10**9", setter("observation_space", "shape", [10**9]), ValueError, "shape"),
    ("policy.json", "observation dtype int8", setter("observation_space", "dtype", "int8"), ValueError, "dtype"),
    ("policy.json", "observation low > high", setter("observation_space", "low", [11.0] * 11), ValueError, "low"),
    ("policy.json", "action space Dict", setter("action_space", {"type": "Dict"}), ValueError, "space"),
    ("policy.json", "normalized 'yes'", setter("normalized", "yes"), ValueError, "normalized"),
    ("policy.json", "missing field", lambda d: d.pop("policy_kwargs"), ValueError, "policy.json"),
    ("policy.safetensors", "missing", None, FileNotFoundError, "policy.safetensors"),
    ("policy.safetensors", "truncated", (PRETRAINED / "policy.safetensors").read_bytes()[:1000], ValueError,
     "policy.safetensors"),
    ("policy.safetensors", "garbage", b"\x00" * 64, ValueError, "policy.safetensors"),
    ("policy.json", "another network than the weights", setter("policy_kwargs", "net_arch", [32]), ValueError,
     "policy.safetensors"),
    ("vecnormalize.json", "not JSON", b"garbage", ValueError, "vecnormalize.json"),
    ("vecnormalize.json", "missing", None, FileNotFoundError, "vecnormalize.json"),
    ("vecnormalize.json", "missing field", lambda d: d.pop("epsilon"), ValueError, "epsilon"),
    ("vecnormalize.json", "obs_var < 0", lambda d: d["obs_var"].__setitem__(0, -1.0), ValueError, "variances"),
    ("vecnormalize.json", "obs_mean NaN", lambda d: d["obs_mean"].__setitem__(0, math.nan), ValueError, "obs_mean"),
    ("vecnormalize.json", "obs_mean of strings", setter("obs_mean", ["0"] * 11), ValueError, "obs_mean"),
    ("vecnormalize.json", "clip_obs -1", setter("clip_obs", -1.0), ValueError, "clip_obs"),
    ("vecnormalize.json", "epsilon 0", setter("epsilon", 0.0), ValueError, "epsilon"),
    ("vecnormalize.json", "gamma 2", setter("gamma", 2.0), ValueError, "gamma"),
    ("vecnormalize.json", "norm_obs 'true'", setter("norm_obs", "true"), ValueError, "norm_obs"),
    ("vecnormalize.json", "obs_mean and obs_var lengths differ", setter("obs_var", [1.0] * 3), ValueError, "obs_var"),
    ("vecnormalize.json", "larger than 16 MB", b" " * (17 * 2**20), ValueError, "vecnormalize.json"),
    ("status.json", "status 'weird'", setter("status", "weird"), ValueError, "status"),
    ("status.json", "timesteps -1", setter("timesteps", -1), ValueError, "timesteps"),
    ("status.json", "not JSON", b"{", ValueError, "status.json"),
    ("config.yaml", "a python tag", b"seed: !!python/object/apply:os.getpid []\n", ValueError, "config.yaml"),
    ("config.yaml", "a list", b"- 1\n", ValueError, "config.yaml"),
]:
    case("run-folder file", f"{name}: {label}", lambda tmp, n=name, e=edit: run_folder(tmp, n, e), error, names)


def first_changed(change):
    """Weights whose first tensor is changed by ``change``."""
    def edit(tensors):
        first = sorted(tensors)[0]
        return {**tensors, first: change(tensors[first])}

    return Tensors(edit)


def sac_spec(n_critics: int, net_arch: list[int]):
    def edit(spec):
        spec.update(algorithm="SAC", policy_class="stable_baselines3.sac.policies.SACPolicy",
                    policy_kwargs={"net_arch": net_arch, "n_critics": n_critics})

    return edit


for name, label, edit, error, names in [
    ("config.yaml", f"nested aliases (a {len(alias_bomb())}-byte bomb)", alias_bomb().encode(), ValueError,
     "config.yaml"),
    ("config.yaml", "a link to /dev/urandom", Special("/dev/urandom"), ValueError, "config.yaml"),
    ("config.yaml", "a named pipe", Special(), ValueError, "config.yaml"),
    ("config.yaml", "an integer of 5000 digits", b"seed: " + b"9" * 5000 + b"\n", ValueError, "config.yaml"),
    ("config.yaml", "nested 10000 deep", b"seed: " + b"[" * 10_000 + b"]" * 10_000, ValueError, "config.yaml"),
    ("config.yaml", "a syntax error beside a secret", f"seed: [{SECRET}\nfoo: : {SECRET}\n".encode(), ValueError,
     "config.yaml"),
    ("policy.json", "a link to /dev/zero", Special("/dev/zero"), ValueError, "policy.json"),
    ("policy.json", "a named pipe", Special(), ValueError, "policy.json"),
    ("policy.json", "a link to a folder", Special("TMP"), ValueError, "policy.json"),
    ("policy.json", "log_std_init of 400 digits", setter("policy_kwargs", "log_std_init", BIG), ValueError,
     "policy.json"),
    ("policy.json", "observation low of 400 digits", lambda d: d["observation_space"]["low"].__setitem__(0, BIG),
     ValueError, "policy.json"),
    ("policy.json", "nested 100000 deep", b"[" * 100_000 + b"]" * 100_000, ValueError, "policy.json"),
    ("policy.json", "net_arch 16 x 4096 (268M parameters)", setter("policy_kwargs", "net_arch", [4096] * 16),
     ValueError, "parameters"),
    ("policy.json", "pi and vf 16 x 4096 each", setter("policy_kwargs", "net_arch", {"pi": [4096] * 16,
                                                                                    "vf": [4096] * 16}),
     ValueError, "parameters"),
    ("policy.json", "net_arch of 1000 layers", setter("policy_kwargs", "net_arch", [8] * 1000), ValueError,
     "1000 entries"),
    ("policy.json", "SAC, 10 critics of 16 x 2048", sac_spec(10, [2048] * 16), ValueError, "parameters"),
    ("policy.json", "SAC, n_critics 10000", sac_spec(10_000, [8]), ValueError, "n_critics"),
    ("policy.json", "a PPO policy class under algorithm SAC", setter("algorithm", "SAC"), ValueError,
     "not a policy of SAC"),
    ("policy.json", "a recurrent policy class under algorithm PPO",
     setter("policy_class", "sb3_contrib.common.recurrent.policies.RecurrentActorCriticPolicy"), ValueError,
     "not a policy of PPO"),
    ("policy.json", "normalized false beside statistics of normalised observations", setter("normalized", False),
     ValueError, "contradict"),
    ("policy.json", "Discrete start of 19 digits", setter("action_space", {"type": "Discrete", "n": 2,
                                                                            "start": 10**18}), ValueError, "start"),
    ("policy.safetensors", "a link to /dev/zero", Special("/dev/zero"), ValueError, "policy.safetensors"),
    ("policy.safetensors", "a named pipe", Special(), ValueError, "policy.safetensors"),
    ("policy.safetensors", "integer weights", Tensors(lambda t: {k: v.to(torch_dtype("int64")) for k, v in t.items()}),
     ValueError, "int64"),
    ("policy.safetensors", "boolean weights", first_changed(lambda v: v > 0), ValueError, "torch.bool"),
    ("policy.safetensors", "float64 weights", first_changed(lambda v: v.double()), ValueError, "float64"),
    ("policy.safetensors", "NaN weights", first_changed(lambda v: v * math.nan), ValueError, "NaN"),
    ("policy.safetensors", "infinite weights", first_changed(lambda v: v + math.inf), ValueError, "infinite"),
    ("policy.safetensors", "a tensor of another shape", first_changed(lambda v: v.reshape(-1).repeat(2)),
     ValueError, "policy.safetensors"),
    ("policy.safetensors", "an extra tensor", Tensors(lambda t: {**t, "extra": next(iter(t.values()))[:1].clone()}),
     ValueError, "extra"),
    ("policy.safetensors", "a tensor missing", Tensors(lambda t: dict(sorted(t.items())[1:])), ValueError,
     "missing"),
    ("vecnormalize.json", "a link to /dev/zero", Special("/dev/zero"), ValueError, "vecnormalize.json"),
    ("vecnormalize.json", "obs_count of 400 digits", setter("obs_count", BIG), ValueError, "vecnormalize.json"),
    ("vecnormalize.json", "obs_mean of 400-digit integers", setter("obs_mean", [BIG] * 11), ValueError,
     "vecnormalize.json"),
    ("vecnormalize.json", "nested 100000 deep", b"[" * 100_000 + b"]" * 100_000, ValueError, "vecnormalize.json"),
    ("vecnormalize.json", "norm_obs false beside a policy of normalised observations", setter("norm_obs", False),
     ValueError, "contradict"),
    ("status.json", "a link to another JSON file", Special("TMP/other.json", json.dumps({"token": SECRET})),
     ValueError, "status.json"),
    ("status.json", "a link to a JSON list", Special("TMP/other.json", json.dumps([SECRET] * 3)), ValueError,
     "status.json"),
    ("status.json", "a secret as its status", setter("status", SECRET), ValueError, "status.json"),
    ("status.json", "a secret as its timesteps", setter("timesteps", SECRET), ValueError, "timesteps"),
    ("status.json", "a link to /dev/zero", Special("/dev/zero"), ValueError, "status.json"),
    ("status.json", "timesteps of 400 digits", setter("timesteps", BIG), ValueError, "status.json"),
]:
    case("run-folder file", f"{name}: {label}", lambda tmp, n=name, e=edit: run_folder(tmp, n, e), error, names)




def torch_dtype(name: str):
    import torch

    return getattr(torch, name)


def evaluations(tmp: Path, write) -> None:
    """A run folder whose ``evaluations.npz`` ``write(path)`` writes, turned into its learning curve."""
    from agents.training.train import write_learning_curve

    folder = tmp / "run"
    folder.mkdir()
    write(folder / "evaluations.npz")
    write_learning_curve(folder, 1200)


def npz(**arrays):
    return lambda path: np.savez(path, **arrays)


def zip_of_zeros(path: Path) -> None:
    """A 200 kB zip whose ``results.npy`` is 100 MB of zeros."""
    import zipfile

    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z, z.open("results.npy", "w") as f:
        for _ in range(100):
            f.write(bytes(2**20))


STEPS, RESULTS = np.arange(1, 4) * 1000, -np.ones((3, 8))
for label, write, names in [
    ("object arrays (pickles)", npz(timesteps=STEPS, results=np.array([None, 1], object), ep_lengths=RESULTS),
     "objects"),
    ("not a zip", lambda path: path.write_bytes(b"garbage"), "evaluations.npz"),
    ("no results", npz(timesteps=STEPS, ep_lengths=RESULTS), "results"),
    ("results of another length", npz(timesteps=STEPS, results=RESULTS[:2], ep_lengths=RESULTS[:2]), "shapes"),
    ("strings", npz(timesteps=STEPS, results=RESULTS.astype(str), ep_lengths=RESULTS), "numeric"),
    ("100 MB uncompressed", zip_of_zeros, "evaluations.npz"),
    ("a link to /dev/zero", lambda path: path.symlink_to("/dev/zero"), "evaluations.npz"),
]:
    case("run-folder file", f"evaluations.npz: {label}", lambda tmp, w=write: evaluations(tmp, w), ValueError, names,
         absent="allow_pickle")


def optimizer_state(tmp: Path, write) -> None:
    """The shipped policy's optimizer restored from an ``optimizer.pt`` that ``write(path)`` writes."""
    from agents.runs.run_folder import load_run, restore_optimizers

    folder = tmp / "run"
    folder.mkdir()
    write(folder / "optimizer.pt")
    restore_optimizers(load_run(PRETRAINED).policy, folder)


class Payload:
    """Unpickling it would call ``os.getpid``."""

    def __reduce__(self):
        return os.getpid, ()


for label, write, names in [
    ("a pickled payload", lambda path: __import__("torch").save({"": Payload()}, path), "optimizer.pt"),
    ("not a torch file", lambda path: path.write_bytes(b"garbage"), "optimizer.pt"),
    ("another policy's state", lambda path: __import__("torch").save({"other": {}}, path), "optimizer.pt"),
    ("a link to /dev/zero", lambda path: path.symlink_to("/dev/zero"), "optimizer.pt"),
    ("a named pipe", lambda path: os.mkfifo(path), "optimizer.pt"),
]:
    case("run-folder file", f"optimizer.pt: {label}", lambda tmp, w=write: optimizer_state(tmp, w), ValueError, names,
         absent="weights_only")


def trusted_pickled_model(tmp: Path, cut: bool) -> None:
    """A trusted folder whose model.zip is a zip without a model, or such a zip cut in half."""
    import io
    import zipfile

    from agents.runs.run_folder import load_run

    folder = tmp / "zipped"
    folder.mkdir()
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as z:
        z.writestr("policy.pth", b"\0" * 4096)
    data = buffer.getvalue()
    (folder / "model.zip").write_bytes(data[: len(data) // 2] if cut else data)
    load_run(folder, trust_pickle=True)


case("run-folder file", "model.zip (trusted): a zip without a model", lambda tmp: trusted_pickled_model(tmp, False),
     ValueError, "model.zip")
case("run-folder file", "model.zip (trusted): truncated", lambda tmp: trusted_pickled_model(tmp, True), ValueError,
     "model.zip")


# -- destructive flags, concurrent runs, late checks and resource bounds ---------------------------------------


def shipped_run(tmp: Path, name: str = "shipped") -> Path:
    """A copy of the shipped run folder in ``tmp``."""
    folder = tmp / name
    folder.mkdir()
    for path in PRETRAINED.iterdir():
        (folder / path.name).write_bytes(path.read_bytes())
    return folder


def busy(tmp: Path, argv: list[str]):
    """``train.py argv`` while another writer holds the lock of the run folder ``TMP/shipped``."""
    import fcntl

    from agents.runs.lock import LOCK_FILE

    fd = os.open(shipped_run(tmp) / LOCK_FILE, os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.write(fd, f"{os.getpid()}\n".encode())
        cli("train", argv, tmp)
    finally:
        os.close(fd)


def not_a_run(tmp: Path, argv: list[str]):
    """``train.py argv`` with ``TMP/project``: a folder holding a ``status.json`` and a ``.git``."""
    (tmp / "project" / ".git").mkdir(parents=True)
    (tmp / "project" / "status.json").write_text('{"status": "complete"}')
    cli("train", argv, tmp)


def linked_run(tmp: Path, module: str, argv: list[str]):
    """``module argv`` with ``TMP/link``: a symbolic link to a run folder."""
    (tmp / "link").symlink_to(shipped_run(tmp))
    cli(module, argv, tmp)


def edited_run(tmp: Path, argv: list[str], edit) -> None:
    """``evaluate.py argv`` with ``TMP/shipped`` edited by ``edit``."""
    edit(shipped_run(tmp))
    cli("evaluate", argv, tmp)


def nan_weights(folder: Path) -> None:
    import safetensors.torch

    tensors = safetensors.torch.load_file(folder / "policy.safetensors")
    next(iter(tensors.values())).view(-1)[0] = math.nan
    safetensors.torch.save_file(tensors, folder / "policy.safetensors")


def other_layout(folder: Path) -> None:
    config = (folder / "config.yaml").read_text()
    (folder / "config.yaml").write_text(config.replace("history_steps: 10", "history_steps: 3"))


TRAIN = ["--timesteps", "8", "--compare-seconds", "0"]
for label, call, names in [
    ("--resume on a folder another run is writing", lambda tmp: busy(tmp, ["--resume", "--out", "TMP/shipped"]),
     "in use by process"),
    ("--overwrite on a folder another run is writing",
     lambda tmp: busy(tmp, ["--overwrite", "--out", "TMP/shipped", *TRAIN]), "in use by process"),
    ("--overwrite on a folder that is not a run (.git)",
     lambda tmp: not_a_run(tmp, ["--overwrite", "--out", "TMP/project", *TRAIN]), "not a run folder"),
    ("--overwrite through a symbolic link", lambda tmp: linked_run(tmp, "train", ["--overwrite", "--out", "TMP/link",
                                                                               *TRAIN]), "symbolic link"),
    ("--resume through a symbolic link", lambda tmp: linked_run(tmp, "train", ["--resume", "--out", "TMP/link"]),
     "symbolic link"),
    ("--compare-seconds 0.01 (less than one step)", lambda tmp: cli("train", ["--compare-seconds", "0.01"], tmp),
     "--compare-seconds"),
]:
    case("train.py argument", label, call, SystemExit, names)

for label, argv, names in [
    ("compare --out a file", ["compare", "--out", "TMP/file"], "--out"),
    ("compare --out below a file", ["compare", "--out", "TMP/file/out"], "--out"),
    ("compare --sea-time 0.01 (less than one step)", ["compare", "--sea-time", "0.01"], "--sea-time"),
    ("compare --run given twice", ["compare", "--run", str(PRETRAINED), "--run", str(PRETRAINED / "."), "--out",
                                   "TMP/out"], "twice"),
    ("passive --out a file", ["passive", "--out", "TMP/file"], "--out"),
]:
    case("evaluate.py argument", label, lambda tmp, a=argv: cli("evaluate", a, tmp), SystemExit, names)

# -- statistics of the comparison's scores (agents.evaluation.stats) ----------------------------------------------


def stats_cli(tmp: Path, argv: list[str], bns: str = "0.5"):
    """``python -m agents.evaluation.stats`` on an episodes.csv of two controllers in one condition (score ``bns``)."""
    from agents.evaluation.episodes import COLUMNS

    path = tmp / "episodes.csv"
    rows = [{**dict.fromkeys(COLUMNS, "1"), "controller": name, "training_seed": "", "bns": bns, "loading": "design"}
            for name in ("probe_lqr", "lqr")]
    path.write_text(",".join(COLUMNS) + "\n" + "".join(",".join(r[c] for c in COLUMNS) + "\n" for r in rows))
    cli("agents.evaluation.stats", [a.replace("FILE", str(path)) for a in argv], tmp)


def statistic(call: str, *args, **kwargs):
    from agents.evaluation import stats

    getattr(stats, call)(*args, **kwargs)


for label, argv, names in [
    ("not an episodes.csv", ["TMP/file"], "header"),
    ("a folder", ["TMP/pickled"], "pickled"),
    ("--against an entry it does not hold", ["FILE", "--against", "ppo"], "against 'ppo'"),
    ("--entry without '='", ["FILE", "--entry", "ppo"], "--entry 'ppo'"),
    ("--entry pooling one controller twice", ["FILE", "--entry", "a=lqr", "--entry", "b=lqr"], "pooled twice"),
    ("--reps 0", ["FILE", "--reps", "0"], "reps"),
    ("--seed -1", ["FILE", "--seed", "-1"], "seed"),
    ("--out a file", ["FILE", "--out", "TMP/file"], "--out"),
]:
    case("statistics argument", label, lambda tmp, a=argv: stats_cli(tmp, a), SystemExit, names)
case("statistics argument", "episodes without a score", lambda tmp: stats_cli(tmp, ["FILE"], bns=""), SystemExit,
     "no bound-normalised score")
case("statistics argument", "a score that is NaN", lambda tmp: stats_cli(tmp, ["FILE"], bns="nan"), SystemExit,
     "scores must be finite")
for label, call, args, kwargs, names in [
    ("NaN score", "aggregates", ({"lqr": [[0.5, math.nan]]},), {}, "lqr: scores must be finite"),
    ("empty matrix", "aggregates", ({"lqr": np.empty((0, 2))},), {}, "lqr: the score matrix is empty"),
    ("1-D scores", "aggregates", ({"lqr": [0.5, 0.6]},), {}, "lqr: a score matrix is (runs, tasks)"),
    ("no entries", "aggregates", ({},), {}, "no entries"),
    ("entries of other tasks", "aggregates", ({"lqr": np.ones((2, 2)), "ppo": np.ones((2, 3))},), {}, "ppo: 3 tasks"),
    ("P(improvement) of other tasks", "probability_of_improvement", (np.ones((2, 2)), np.ones((2, 3))), {},
     "y: 3 tasks"),
    ("reps=0", "aggregates", ({"lqr": np.ones((2, 2))},), {"reps": 0}, "reps"),
    ("seed=2**32", "aggregates", ({"lqr": np.ones((2, 2))},), {"seed": 2**32}, "seed"),
    ("NaN threshold", "performance_profile", ({"lqr": np.ones((2, 2))},), {"taus": [0.0, math.nan]}, "taus"),
]:
    case("statistics", label, lambda tmp, c=call, a=args, k=kwargs: statistic(c, *a, **k), ValueError, names)
for label, kwargs, names in [("sea_state=5", {"sea_state": 5}, "sea_state"),
                             ("spectrum='pm'", {"spectrum": "pm"}, "spectrum"),
                             ("speed_kn=(45, 30)", {"speed_kn": (45.0, 30.0)}, "speed range")]:
    for env_id in ("aalc_gym/JeffBTrainHeldIn-v1", "aalc_gym/JeffBHeldOut-v1"):
        case("env argument", f"{env_id.split('/')[1]} {label}", lambda tmp, e=env_id, k=kwargs: gym.make(e, **k),
             ValueError, names)

case("evaluate.py argument", "compare --out a symbolic link",
     lambda tmp: linked_run(tmp, "evaluate", ["compare", "--out", "TMP/link"]), SystemExit, "symbolic link")
for label, edit, names in [("compare --run with NaN weights", nan_weights, "NaN or infinite"),
                           ("compare --run whose observations do not fit its env", other_layout, "shape")]:
    case("evaluate.py argument", label, lambda tmp, e=edit: edited_run(
        tmp, ["compare", "--run", "TMP/shipped", "--out", "TMP/out"], e), SystemExit, names)

for label, argv, names in [
    ("demo --out a file", ["demo", "--out", "TMP/file"], "--out"),
    ("demo --seconds 0.01 (less than one step)", ["demo", "--seconds", "0.01"], "--seconds"),
    ("demo --seconds nan", ["demo", "--seconds", "nan"], "--seconds"),
    ("demo --seed -1", ["demo", "--seed", "-1"], "--seed"),
    ("demo --seconds 0.5 (under the comparison's 1 s)", ["demo", "--seconds", "0.5"], "--seconds must be in [1"),
    ("demo --row 6", ["demo", "--row", "6"], "--row"),
    ("demo --row in full-width digits", ["demo", "--row", "\uff12"], "ASCII"),
]:
    case("aalc-gym demo argument", label, lambda tmp, a=argv: cli("aalc_gym.__main__", a, tmp), SystemExit, names)
case("aalc-gym demo argument", "demo --run with NaN weights",
     lambda tmp: (nan_weights(shipped_run(tmp)), cli("aalc_gym.__main__", ["demo", "--run", "TMP/shipped"], tmp)),
     SystemExit, "NaN or infinite")

for label, fields, names in [
    ("checkpoint_freq_steps: 1 (a checkpoint per vector step)", {"checkpoint_freq_steps": 1}, "checkpoint_freq_steps"),
    ("checkpoint_freq_steps: 100 over 10**9 steps", {"checkpoint_freq_steps": 100, "total_timesteps": 10**9},
     "checkpoint_freq_steps"),
    ("rollout of 1.5 GiB (history_steps 1000, n_steps 100000 x 2)",
     {"n_steps": 100_000, "n_envs": 2, "env_kwargs": {"history_steps": 1000}}, "n_steps x n_envs"),
]:
    case("YAML field", label, lambda tmp, f=fields: config(**f), ValueError, names)


# -- what a file or a configuration holds, the leaderboard, sweeps and tuning: bounded, checked before work -------


def episodes_file(tmp: Path, rows: int, vary: str, field: str = "1") -> Path:
    """An ``episodes.csv`` of ``rows`` rows that differ in ``vary`` (``episode_seed``, ``row``: a condition each,
    or ``controller``), its ``plant_kwargs`` field ``field``; written line by line (no rows held)."""
    from agents.evaluation.episodes import COLUMNS

    path = tmp / "many.csv"
    base = {**dict.fromkeys(COLUMNS, "1"), "controller": "probe_lqr", "training_seed": "", "bns": "0.5",
            "loading": "design", "plant_kwargs": field}
    with path.open("w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for i in range(rows):
            f.write(",".join(str(i) if c == vary else base[c] for c in COLUMNS) + "\n")
    return path


def stats_of(tmp: Path, rows: int, vary: str, field: str = "1", argv: tuple[str, ...] = ()):
    cli("agents.evaluation.stats", [str(episodes_file(tmp, rows, vary, field)), *argv], tmp)


for label, rows, vary, field, names in [
    ("150 000 episode seeds of one controller", 150_000, "episode_seed", "1", "more than 10000 runs"),
    ("75 000 conditions", 75_000, "row", "1", "more than 500 conditions"),
    ("150 000 controllers", 150_000, "controller", "1", "more than 500 controllers"),
    ("a field of 200 kB", 1, "row", "x" * 200_000, "not CSV"),
    ("a field of 5000 characters", 1, "row", "x" * 5000, "a field of 5000 characters"),
]:
    case("statistics argument", label, lambda tmp, r=rows, v=vary, f=field: stats_of(tmp, r, v, f), SystemExit,
         names)
for label, argv, names in [
    ("--reps 1e9", ["FILE", "--reps", "1e9"], "reps must be an integer [1, 20000]"),
    ("--reps 1000000000", ["FILE", "--reps", "1000000000"], "reps must be an integer [1, 20000]"),
    ("--reps in full-width digits", ["FILE", "--reps", "\uff11\uff10"], "ASCII"),
]:
    case("statistics argument", label, lambda tmp, a=argv: stats_cli(tmp, a), SystemExit, names)
case("statistics", "reps=10**9", lambda tmp: statistic("aggregates", {"lqr": np.ones((2, 2))}, reps=10**9), ValueError,
     "reps")
case("statistics", "2000 resamples of 60 000 scores",
     lambda tmp: statistic("aggregates", {"lqr": np.ones((10_000, 6))}), ValueError, "give reps at most 1666")
case("statistics", "P(improvement): 2000 resamples of 2 x 30 000 scores",
     lambda tmp: statistic("probability_of_improvement", np.ones((10_000, 3)), np.ones((10_000, 3))), ValueError,
     "resampled")
case("statistics", "a profile of 2000 resamples of 60 000 scores",
     lambda tmp: statistic("performance_profile", {"lqr": np.ones((10_000, 6))}), ValueError, "resampled")
case("statistics argument", "--reps 20000 over 10 000 episodes", lambda tmp: stats_of(
    tmp, 10_000, "episode_seed", argv=("--reps", "20000")), SystemExit, "give reps at most 10000")

LAYERS = [4096] * 16
for label, fields in [
    ("SAC net_arch 16 x 4096 over 64 steps", {"algo": "sac", "net_arch": LAYERS}),
    ("TQC net_arch 16 x 4096 over 64 steps", {"algo": "tqc", "net_arch": LAYERS}),
    ("PPO net_arch 16 x 4096 over 64 steps", {"algo": "ppo", "net_arch": LAYERS}),
    ("SAC pi_net_arch 16 x 4096 over 64 steps", {"algo": "sac", "net_arch": [64], "pi_net_arch": LAYERS}),
]:
    case("YAML field", label, lambda tmp, f=fields: config(total_timesteps=64, **f), ValueError, "parameters")

for label, edit, names in [
    ("obs_var 0 with epsilon 1e-300 (a scale of 1e150)",
     lambda d: (d["obs_var"].__setitem__(0, 0.0), d.__setitem__("epsilon", 1e-300)), "obs_var[0] + epsilon"),
    ("clip_obs 1e300", setter("clip_obs", 1e300), "clip_obs must be at most"),
]:
    case("run-folder file", f"vecnormalize.json: {label}", lambda tmp, e=edit: run_folder(tmp, "vecnormalize.json", e),
         ValueError, names)


def leaderboard_cli(tmp: Path, argv: list[str]):
    """``benchmarks/leaderboard.py argv`` in-process (its arguments are refused before anything runs)."""
    module = benchmark_script("leaderboard")
    (tmp / "runs").mkdir(exist_ok=True)
    module.main([a.replace("TMP", str(tmp)) for a in argv])


BOARD = ["--runs", "TMP/runs", "--out", "TMP/board"]
for label, argv, names in [
    ("--sea-time nan", ["--sea-time", "nan", *BOARD], "--sea-time"),
    ("--sea-time 0.05 (one step)", ["--sea-time", "0.05", *BOARD], "--sea-time must be in [1, 7200] s"),
    ("--sea-time in full-width digits", ["--sea-time", "\uff16\uff10", *BOARD], "ASCII"),
    ("--out /dev/null", ["--runs", "TMP/runs", "--out", "/dev/null"], "/dev/null is a file"),
    ("--out a file", ["--runs", "TMP/runs", "--out", "TMP/file"], "--out"),
    ("--reps 1000000000", ["--reps", "1000000000", *BOARD], "--reps must be an integer [1, 20000]"),
    ("--bootstrap-seed -1", ["--bootstrap-seed", "-1", *BOARD], "--bootstrap-seed"),
    ("--runs /nonexistent", ["--runs", "/nonexistent", "--out", "TMP/board"], "--runs /nonexistent"),
    ("--plants ideal ideal", ["--plants", "ideal", "ideal", *BOARD], "each plant once"),
    ("--plants foil", ["--plants", "foil", *BOARD], "--plants"),
    ("--retrain without --runs (the stored runs)", ["--retrain", "sac", "--out", "TMP/board"], "give the folder"),
    ("--retrain with --seeds 0 0", ["--retrain", "sac", "--seeds", "0", "0", *BOARD], "each seed once"),
    ("--retrain ppo_heldin on the valve", ["--retrain", "ppo_heldin", "--plants", "valve", *BOARD], "ideal plant"),
    ("--retrain dqn", ["--retrain", "dqn", *BOARD], "--retrain"),
    ("--budget 0", ["--retrain", "sac", "--budget", "0", *BOARD], "--budget"),
    ("--curves with --retrain", ["--retrain", "sac", "--curves", "TMP", *BOARD], "checkpoints: not with --retrain"),
]:
    case("leaderboard argument", label, lambda tmp, a=argv: leaderboard_cli(tmp, a), SystemExit, names)

for label, argv, names in [
    ("--init-from DIR --out DIR --overwrite (the source replaced)",
     ["--init-from", "TMP/shipped", "--out", "TMP/shipped", "--overwrite", *TRAIN], "--init-from"),
    ("--init-from DIR --out DIR/sub", ["--init-from", "TMP/shipped", "--out", "TMP/shipped/sub", *TRAIN],
     "holds --out"),
    ("--init-from inside --out", ["--init-from", "TMP/shipped", "--out", "TMP", "--overwrite", *TRAIN],
     "is inside --out"),
]:
    case("train.py argument", label, lambda tmp, a=argv: (shipped_run(tmp), cli("train", a, tmp)), SystemExit, names)
for label, argv, names in [
    ("--seeds 0 0", ["--seeds", "0", "0"], "--seeds must be distinct"),
    ("--grid of an unknown setting", ["--seeds", "0", "1", "--grid", "nosuch=[1, 2]"], "--grid"),
    ("--grid of an unknown env argument", ["--grid", "env_kwargs.nosuch=[1, 2]"], "'nosuch'; valid: speed_kn"),
    ("--grid learning_rate=[-1, 0.001]", ["--grid", "learning_rate=[-1, 0.001]"], "learning_rate must be in"),
    ("--grid env_kwargs.speed_kn=[30, 99]", ["--grid", "env_kwargs.speed_kn=[30, 99]"], "speed_kn must be in"),
    ("--grid net_arch=[[4096] x 16]", ["--grid", f"net_arch=[{LAYERS}]"], "parameters"),
    ("--grid gamma given twice", ["--grid", "gamma=[0.9]", "--grid", "gamma=[0.95]"], "given twice"),
    ("--grid of 10 201 trials", ["--grid", f"gamma={[0.9] * 101}", "--grid", f"gae_lambda={[0.9] * 101}"],
     "trials"),
    ("--grid 'x=' (no values)", ["--grid", "gamma="], "non-empty list"),
]:
    case("train.py argument", f"sweep {label}", lambda tmp, a=argv: cli("train", [*a, "--out", "TMP/sweep", *TRAIN],
                                                                         tmp), SystemExit, names)

TUNE = ["--out", "TMP/tune"]
for label, argv, names in [
    ("--timesteps 1e10", ["--timesteps", "1e10"], "--timesteps"),
    ("--timesteps 10**10 (40 000 checkpoints)", ["--timesteps", str(10**10)], "checkpoint_freq_steps"),
    ("--timesteps 0", ["--timesteps", "0"], "--timesteps"),
    ("--trials 1e9", ["--trials", "1e9"], "--trials"),
    ("--trials 0", ["--trials", "0"], "--trials"),
    ("--time-budget nan", ["--time-budget", "nan"], "--time-budget"),
    ("--time-budget 0", ["--time-budget", "0"], "--time-budget"),
    ("--sampler-seed -1", ["--sampler-seed", "-1"], "--sampler-seed"),
    ("--prune-warmup -1", ["--prune-warmup", "-1"], "--prune-warmup"),
    ("--trials in full-width digits", ["--trials", "\uff11\uff12"], "ASCII"),
    ("--out a file", ["--out", "TMP/file"], "--out"),
]:
    case("tune argument", label, lambda tmp, a=argv: cli("agents.training.tune", [*TUNE, *a], tmp), SystemExit,
         names)

for label, argv, names in [
    ("compare --algo without --run", ["compare", "--algo", "sac", "--out", "TMP/out"], "--algo"),
    ("compare --condition in full-width digits", ["compare", "--condition", "\uff13\uff15/1.2/8", "--out",
                                                  "TMP/out"], "ASCII"),
    ("compare --condition of Arabic-Indic digits", ["compare", "--condition", "35/\u0661.2/8", "--out", "TMP/out"],
     "ASCII"),
    ("compare --sea-time 0.05 (one-step episodes)", ["compare", "--sea-time", "0.05"], "--sea-time must be in [1"),
    ("compare --sea-time 0.5", ["compare", "--sea-time", "0.5"], "--sea-time must be in [1"),
]:
    case("evaluate.py argument", label, lambda tmp, a=argv: cli("evaluate", a, tmp), SystemExit, names)


# -- the tests -------------------------------------------------------------------------------------------------

def _alarm(signum, frame):
    raise TimeoutError(f"no answer within {MAX_SECONDS} s")


@pytest.fixture(scope="module")
def imported():
    """The modules the commands import once their arguments parse and a policy's first build imports (torch:
    seconds, more under tracemalloc), loaded before the cases, so that a case times its refusal alone."""
    import agents.training.train  # noqa: F401
    from agents.runs.run_folder import load_run

    load_run(PRETRAINED)


@pytest.fixture
def cli_files(tmp_path, imported):
    """What the CLI cases refer to: a file, a non-empty folder, a pickled run folder."""
    (tmp_path / "file").write_text("not a folder")
    (tmp_path / "pickled").mkdir()
    (tmp_path / "pickled" / "vecnormalize.pkl").write_bytes(b"\x80\x04K\x01.")
    (tmp_path / "bomb.yaml").write_text(alias_bomb())
    (tmp_path / "urandom.yaml").symlink_to("/dev/urandom")
    (tmp_path / "sacrun").mkdir()  # a SAC run's status and configuration (enough to be refused --resume)
    (tmp_path / "sacrun" / "status.json").write_text('{"status": "complete", "timesteps": 20, "total_timesteps": 20}')
    sac = yaml.safe_load((ROOT / "agents" / "sac.yaml").read_text())
    (tmp_path / "sacrun" / "config.yaml").write_text(yaml.safe_dump({"seed": 0, **sac}))
    for name, file, link in [("bombrun", "config.yaml", None), ("zerorun", "policy.json", "/dev/zero")]:
        (tmp_path / name).mkdir()
        for path in PRETRAINED.glob("*.*"):
            (tmp_path / name / path.name).symlink_to(path)
        (tmp_path / name / file).unlink()
        if link is None:
            (tmp_path / name / file).write_text(alias_bomb())
        else:
            (tmp_path / name / file).symlink_to(link)
    return tmp_path


def test_enough_distinct_bad_inputs():
    labels = [(c.surface, c.label) for c in CASES]
    assert len(set(labels)) == len(labels) >= 150


def _memory_kb(field: str) -> int:
    return int(re.search(rf"{field}:\s+(\d+) kB", Path("/proc/self/status").read_text()).group(1))


def _high_water_mark_resets() -> bool:
    """Whether Linux's peak resident memory of this process (VmHWM) can be reset to the current (VmRSS)."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return _memory_kb("VmHWM") <= _memory_kb("VmRSS") + 1024
    except (OSError, AttributeError):
        return False


RESIDENT = _high_water_mark_resets()


@pytest.mark.parametrize("bad", CASES, ids=lambda c: f"{c.surface}: {c.label}")
def test_bad_input_is_refused_clearly(bad, cli_files, capsys):
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(MAX_SECONDS)
    if RESIDENT:
        Path("/proc/self/clear_refs").write_text("5")
        start_kb = _memory_kb("VmRSS")
    else:
        tracemalloc.start()
    try:
        with pytest.raises(bad.error) as raised:
            bad.call(cli_files)
        peak = (_memory_kb("VmHWM") - start_kb) * 1024 if RESIDENT else tracemalloc.get_traced_memory()[1]
    finally:
        if not RESIDENT:
            tracemalloc.stop()
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert peak < MAX_BYTES, f"took {peak / 2**20:.0f} MB"
    if bad.error is SystemExit:
        assert raised.value.code == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err
        message = err.strip().splitlines()[-1]
        assert ": error: " in message  # argparse's one line (after the usage)
    else:
        message = str(raised.value)
    assert bad.names in message, message
    assert bad.absent not in message, message
    assert len(message) < 2000, f"a message of {len(message)} characters"


# -- properties ------------------------------------------------------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(st.one_of(st.floats(max_value=TP_RANGE_S[0], exclude_max=True), st.floats(min_value=TP_RANGE_S[1],
                                                                                  exclude_min=True)))
def test_any_modal_period_outside_its_range_is_refused(tp_s):
    with pytest.raises(ValueError, match="tp_s"):
        JeffBEnv().reset(seed=0, options={"hs_m": 1.0, "tp_s": tp_s})


@settings(max_examples=60, deadline=None)
@given(st.floats(min_value=WAVELENGTH_RANGE_M[0], max_value=WAVELENGTH_RANGE_M[1]), st.floats(0.01, 3.0))
def test_regular_waves_in_range_reset_or_are_refused_by_name(wavelength_m, height_m):
    env = JeffBEnv(max_duration_seconds=1.0)
    try:
        obs, _ = env.reset(seed=0, options={"waves": "regular", "wavelength_m": wavelength_m,
                                            "wave_height_m": height_m})
    except ValueError as err:
        assert "wave_height_m" in str(err)
        assert height_m / wavelength_m > 1 / 7 or height_m / 2 >= 1.524
    else:
        assert np.isfinite(obs).all()


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(sorted(set(NUMERIC_KWARGS) - {"rate_limit_pa_s"})),
       st.one_of(st.just(math.nan), st.just(math.inf), st.booleans(), st.text(max_size=3), st.complex_numbers()))
def test_no_numeric_argument_takes_a_non_finite_or_non_real_value(name, value):
    with pytest.raises((TypeError, ValueError), match=name):
        JeffBEnv(**{name: value})


@settings(max_examples=30, deadline=None)
@given(st.floats(min_value=DT_RANGE_S[0], max_value=DT_RANGE_S[1]), st.floats(min_value=1.0, max_value=3600.0))
def test_timing_is_accepted_or_refused_by_the_step_bound(dt_s, duration_s):
    try:
        env = JeffBEnv(dt_s=dt_s, max_duration_seconds=duration_s)
    except ValueError as err:
        assert "max_duration_seconds" in str(err) and duration_s / dt_s > 199_999
    else:
        assert 1 <= env.max_steps <= 200_000


# -- the summary in docs/ --------------------------------------------------------------------------------------

def summary() -> str:
    surfaces = list(dict.fromkeys(c.surface for c in CASES))
    lines = [
        "# Bad input: what is refused, and how",
        "",
        "Generated by `python tests/integration/test_bad_inputs.py` from its table of cases, each of them checked:",
        "the error's type, that its message names the argument and never echoes what a hostile file holds, at",
        "most 20 s and 200 MB (growth of the peak resident memory on Linux, else what tracemalloc traces).",
        "Command-line errors are argparse's: exit status 2 and one line `PROG: error: ...` on stderr.",
        "Bounds are documented in the manual of `aalc_gym.envs.JeffBEnv` and in `docs/environment.md`.",
        "",
        f"{len(CASES)} distinct bad inputs.",
        "",
        "| input class | inputs | errors | examples |",
        "|---|---|---|---|",
    ]
    for surface in surfaces:
        cases = [c for c in CASES if c.surface == surface]
        errors = Counter("exit 2 (argparse)" if c.error is SystemExit else c.error.__name__
                         if c.error.__module__ == "builtins" else f"{c.error.__module__}.{c.error.__name__}"
                         for c in cases)
        examples = "; ".join(f"`{c.label}`" for c in cases[:: max(1, len(cases) // 4)][:4])
        lines.append(f"| {surface} | {len(cases)} | "
                     + ", ".join(f"{name} {n}" for name, n in errors.most_common()) + f" | {examples} |")
    return "\n".join(lines) + "\n"


def test_summary_is_current():
    """The summary holds labels and counts, no computed figure: it is compared exactly."""
    assert SUMMARY.read_text() == summary(), "run python tests/integration/test_bad_inputs.py"


if __name__ == "__main__":
    SUMMARY.write_text(summary())
    print(f"wrote {SUMMARY}: {len(CASES)} cases")
    sys.exit(0)
