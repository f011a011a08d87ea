"""Speed benchmarks: knowledge-base queries, the environments, the simulation."""
