"""Gymnasium environments of SkillKG-Gym.

Importing this package registers the environments (``gymnasium.register`` calls with string
entry points, nothing else). The environments arrive with the simulation and environment
issues; until then no id is registered.
"""
