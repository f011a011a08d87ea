"""Template-selection agents (pattern matching, DistMult, TransE, LINE-BFS, R-GCN) and RL baselines.

Agents read the knowledge base (``kg``); they never import ``skillkg_env`` or ``benchmarks``.
"""
