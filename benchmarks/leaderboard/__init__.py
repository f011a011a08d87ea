"""The leaderboard: every benchmark in one run (``skillkg leaderboard``)."""
