"""RL baselines: a PyG features extractor, candidate-scoring and masked SB3 policies, training.

The code here receives environment factories or objects from its caller (``benchmarks``); it
never imports ``skillkg_env`` or ``benchmarks``.

* :mod:`agents.rl.extractor`: :class:`GraphExtractor` (padded dict observation -> PyG batch ->
  relational message passing -> task and candidate embeddings).
* :mod:`agents.rl.policies`: per-candidate scoring policies for PPO and DQN, and a PPO policy
  that masks actions with a mask carried in the observation.
* :mod:`agents.rl.wrappers`: :class:`FlatActionMask` (``MultiDiscrete`` -> ``Discrete`` with the
  env's ``info["action_mask"]`` in the observation).
* :mod:`agents.rl.train`: :func:`train_ppo`, :func:`train_dqn`, :func:`load_model`.
* :mod:`agents.rl.evaluate`: :func:`run_episodes`, :func:`summarise_episodes`.
"""

from agents.rl.evaluate import Episode, model_predictor, run_episodes, summarise_episodes
from agents.rl.extractor import FeatureLayout, GraphExtractor, unpad
from agents.rl.policies import (
    CandidateActorCriticPolicy,
    CandidateDQNPolicy,
    CandidateScorer,
    MaskedActorCriticPolicy,
)
from agents.rl.train import (
    DQNConfig,
    ExtractorConfig,
    PPOConfig,
    TrainResult,
    load_model,
    run_name,
    train_dqn,
    train_ppo,
)
from agents.rl.wrappers import FlatActionMask

__all__ = [
    "CandidateActorCriticPolicy",
    "CandidateDQNPolicy",
    "CandidateScorer",
    "DQNConfig",
    "Episode",
    "ExtractorConfig",
    "FeatureLayout",
    "FlatActionMask",
    "GraphExtractor",
    "MaskedActorCriticPolicy",
    "PPOConfig",
    "TrainResult",
    "load_model",
    "model_predictor",
    "run_episodes",
    "run_name",
    "summarise_episodes",
    "train_dqn",
    "train_ppo",
    "unpad",
]
