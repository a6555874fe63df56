"""Training: SB3 / sb3-contrib / SBX training into a run folder (train, its callbacks in callbacks), Ray Tune
sweeps (sweep), Optuna studies (tune) and DAgger imitation of a classical design (imitation)."""
