"""aalc-gym: active ride control of the JEFF(B) air cushion landing craft.

The physics (craft, waves, excitation, frequency response, state space, actuators) is pure numpy/scipy;
importing the package also registers the Gymnasium ids ``aalc_gym/JeffB-v1``, ``aalc_gym/JeffBRandom-v1``,
``aalc_gym/JeffBTrain-v1`` and the vent-valve variants ``aalc_gym/JeffBValve-v1``,
``aalc_gym/JeffBValveRandom-v1``, ``aalc_gym/JeffBValveNonlinear-v1`` and ``aalc_gym/JeffBValveTrain-v1``, and
the held-out split ``aalc_gym/JeffBTrainHeldIn-v1`` / ``aalc_gym/JeffBHeldOut-v1`` (:data:`ENV_IDS`).
"""

from .envs import ENV_IDS, register_envs

__version__ = "0.1.0"

register_envs()

__all__ = ["ENV_IDS", "__version__"]
