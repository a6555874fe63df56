"""SAC and TQC trained by SBX (``sbx-rl``, the stable-baselines3 algorithms in JAX; extra ``sbx``) for a
configuration with ``library: sbx``, and their networks as the stable-baselines3 / sb3-contrib torch policies of
the same layers, which a run folder holds and every reader of run folders opens.

SBX takes more env steps per second on a CPU (``benchmarks/algorithm_speed.py --only sbx`` measures how many
more); XLA uses every core, torch the configuration's ``torch_threads``. The same hyperparameters drive both, but
the two libraries draw different random numbers, so a seed gives another run in each."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

INSTALL = "pip install 'aalc-gym[sbx]'"


def sbx_model(config, env, seed: int):
    """SBX's SAC or TQC on ``env`` with the hyperparameters of ``config`` (a
    :class:`~agents.runs.config.TrainConfig`, ``library: sbx``) and its networks in JAX's terms."""
    try:
        import flax.linen as nn
        import sbx
    except ImportError as err:
        raise ImportError(f"library: sbx needs SBX and JAX ({INSTALL}): {err}") from None
    kwargs = config.algorithm_kwargs()
    torch_kwargs = kwargs.pop("policy_kwargs")
    policy_kwargs: dict[str, Any] = {"net_arch": torch_kwargs["net_arch"], "n_critics": config.n_critics,
                                     "activation_fn": {"tanh": nn.tanh, "relu": nn.relu}[config.activation]}
    if config.algo == "tqc":
        policy_kwargs["n_quantiles"] = config.n_quantiles
    algorithm = {"sac": sbx.SAC, "tqc": sbx.TQC}[config.algo]
    return algorithm("MlpPolicy", env, seed=seed, verbose=0, policy_kwargs=policy_kwargs, **kwargs)


def is_sbx(model) -> bool:
    """Whether ``model`` is an SBX algorithm (its policy holds JAX parameters, not torch tensors)."""
    return type(model).__module__.split(".")[0] == "sbx"


def torch_policy(model):
    """The stable-baselines3 (SAC) or sb3-contrib (TQC) policy with the networks of the SBX ``model``: the
    actor, the critics and their targets, each dense layer's kernel transposed into a linear layer's weight.
    Its deterministic actions are SBX's to float32 rounding (tests/integration/test_sbx.py)."""
    import flax.linen as nn
    from sb3_contrib import TQC
    from stable_baselines3 import SAC

    jax_policy, name = model.policy, type(model).__name__
    if name not in ("SAC", "TQC"):
        raise TypeError(f"no torch policy for SBX's {name}: only SAC and TQC")
    activations = {nn.relu: torch.nn.ReLU, nn.tanh: torch.nn.Tanh}
    if jax_policy.activation_fn not in activations:
        raise ValueError(f"SBX {name}: activation {jax_policy.activation_fn} has no torch counterpart here")
    kwargs: dict[str, Any] = {"net_arch": {"pi": list(jax_policy.net_arch_pi), "qf": list(jax_policy.net_arch_qf)},
                              "activation_fn": activations[jax_policy.activation_fn],
                              "n_critics": jax_policy.n_critics}
    if name == "TQC":
        kwargs["n_quantiles"] = jax_policy.n_quantiles
    algorithm = SAC if name == "SAC" else TQC
    policy: Any = algorithm.policy_aliases["MlpPolicy"](model.observation_space, model.action_space,
                                                        lr_schedule=lambda _: 0.0, **kwargs)
    with torch.no_grad():
        actor = jax_policy.actor_state.params["params"]
        hidden = [m for m in policy.actor.latent_pi if isinstance(m, torch.nn.Linear)]
        for i, layer in enumerate([*hidden, policy.actor.mu, policy.actor.log_std]):
            _copy(layer, actor[f"Dense_{i}"])
        for critic, which in ((policy.critic, "params"), (policy.critic_target, "target_params")):
            for k, network in enumerate(critic.q_networks):
                if name == "SAC":  # one vmapped critic: each layer's parameters stacked over the critics
                    layers, index = getattr(jax_policy.qf_state, which)["params"]["VmapContinuousCritic_0"], k
                else:  # TQC: a critic state of its own each
                    layers, index = getattr(getattr(jax_policy, f"qf{k + 1}_state"), which)["params"], None
                for i, layer in enumerate(m for m in network if isinstance(m, torch.nn.Linear)):
                    _copy(layer, layers[f"Dense_{i}"], index)
    policy.set_training_mode(False)
    return policy


def _copy(layer: torch.nn.Linear, dense, index: int | None = None) -> None:
    """Set ``layer`` (y = x W' + b) to the flax ``dense`` layer's parameters (y = x K + b); ``index``: the critic's
    slice of stacked parameters."""
    kernel, bias = np.asarray(dense["kernel"]), np.asarray(dense["bias"])
    if index is not None:
        kernel, bias = kernel[index], bias[index]
    if kernel.T.shape != tuple(layer.weight.shape) or bias.shape != tuple(layer.bias.shape):
        raise ValueError(f"an SBX layer of kernel {kernel.shape} for a torch layer of weight "
                         f"{tuple(layer.weight.shape)}")
    layer.weight.copy_(torch.from_numpy(np.array(kernel.T)))  # copies: JAX's arrays are read-only
    layer.bias.copy_(torch.from_numpy(np.array(bias)))
