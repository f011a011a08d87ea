"""RL baselines (Stable-Baselines3) on the template and primitive environments."""
