"""SkillKG-Gym benchmarks: evaluation protocols and the reported numbers."""
