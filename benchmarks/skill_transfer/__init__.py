"""Skill transfer (the paper's Table 3): symbolic, in physics, and the scripted oracle."""
