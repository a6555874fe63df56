"""What a run is and how it is kept: its training configuration and budgets (config, budget), the safe run-folder
format (run_folder, with the policy's JSON spec in policy_spec and VecNormalize's statistics in normalization),
SB3 and rl-zoo3 layouts (run_layouts), SBX policies saved as torch (sbx_models), one writer per folder (lock)."""
