"""SB3 policies that score candidates, and one that masks invalid actions given in the observation.

* :class:`CandidateActorCriticPolicy` (PPO) and :class:`CandidateDQNPolicy` (DQN): the action
  logits (or Q-values) are one score per candidate prior, ``score_i = MLP([t, c_i, t * c_i,
  extras])`` over the task embedding ``t`` and candidate ``i``'s embedding ``c_i`` read out by
  :class:`~agents.rl.extractor.GraphExtractor`; absent candidates get :data:`MASKED_LOGIT`.
  The same weights score every slot, so what is learnt about a candidate is not tied to its
  action index.
* :class:`MaskedActorCriticPolicy` (PPO, ``Discrete`` actions): reads a ``MultiBinary`` mask
  from the observation key ``action_mask`` (see :class:`agents.rl.wrappers.FlatActionMask`) and
  gives masked actions :data:`MASKED_LOGIT`, in rollouts and in the PPO update alike (the mask
  is stored with the observation), an in-SB3 stand-in for sb3-contrib's ``MaskablePPO``.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.distributions import Distribution
from stable_baselines3.common.policies import MultiInputActorCriticPolicy
from stable_baselines3.dqn.policies import MultiInputPolicy as DQNMultiInputPolicy
from stable_baselines3.dqn.policies import QNetwork
from torch import Tensor, nn

from agents.rl.extractor import FeatureLayout, GraphExtractor

__all__ = [
    "MASKED_LOGIT",
    "CandidateActorCriticPolicy",
    "CandidateDQNPolicy",
    "CandidateScorer",
    "MaskedActorCriticPolicy",
]

#: Logit (or Q-value) of an unavailable action: finite, so entropies stay finite.
MASKED_LOGIT = -1e8


class CandidateScorer(nn.Module):
    """One score per candidate from a :class:`FeatureLayout` feature vector.

    Args:
        layout: The extractor's output layout.
        hidden: Hidden size of the scoring MLP.

    Shapes:
        ``features [B, layout.features_dim] -> scores [B, C]``.
    """

    def __init__(self, layout: FeatureLayout, hidden: int = 64) -> None:
        super().__init__()
        self.layout = layout
        in_dim = 3 * layout.hidden + layout.extra_dim
        self.mlp = nn.Sequential(nn.Linear(in_dim, hidden), nn.ReLU(), nn.Linear(hidden, 1))

    def forward(self, features: Tensor) -> Tensor:
        """Score every candidate; masked ones get :data:`MASKED_LOGIT`."""
        task, cands, mask, extras = self.layout.split(features)
        c = self.layout.n_candidates
        task = task.unsqueeze(1).expand(-1, c, -1)
        extras = extras.unsqueeze(1).expand(-1, c, -1)
        scores = self.mlp(torch.cat([task, cands, task * cands, extras], dim=-1)).squeeze(-1)
        return scores.masked_fill(~mask, MASKED_LOGIT)


def _layout(extractor: nn.Module) -> FeatureLayout:
    if not isinstance(extractor, GraphExtractor):
        raise TypeError(
            "candidate-scoring policies need features_extractor_class=GraphExtractor (they read "
            f"its task and candidate embeddings), got {type(extractor).__name__}"
        )
    return extractor.layout


class CandidateActorCriticPolicy(MultiInputActorCriticPolicy):
    """PPO/A2C policy whose action logits are :class:`CandidateScorer` scores.

    Takes :class:`MultiInputActorCriticPolicy`'s arguments; ``net_arch`` defaults to
    ``dict(pi=[], vf=[64, 64])`` (the actor must see the raw layout, so ``pi`` must be empty)
    and ``features_extractor_class`` to :class:`GraphExtractor`. ``scorer_hidden`` sets the
    scoring MLP's width.
    """

    def __init__(self, *args: Any, scorer_hidden: int = 64, **kwargs: Any) -> None:
        kwargs.setdefault("features_extractor_class", GraphExtractor)
        net_arch = kwargs.get("net_arch") or {"pi": [], "vf": [64, 64]}
        if not isinstance(net_arch, dict) or net_arch.get("pi"):
            raise ValueError(
                "CandidateActorCriticPolicy needs net_arch=dict(pi=[], vf=[...]): the scorer "
                f"reads the extractor's layout directly; got {net_arch!r}"
            )
        kwargs["net_arch"] = net_arch
        self.scorer_hidden = scorer_hidden
        super().__init__(*args, **kwargs)

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        self.action_net = CandidateScorer(_layout(self.features_extractor), self.scorer_hidden)
        if self.ortho_init:
            self.action_net.apply(partial(self.init_weights, gain=np.sqrt(2)))
            self.action_net.mlp[-1].apply(partial(self.init_weights, gain=0.01))
        self.optimizer = self.optimizer_class(
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["scorer_hidden"] = self.scorer_hidden
        return data


class CandidateQNetwork(QNetwork):
    """DQN Q-network whose Q-values are :class:`CandidateScorer` scores.

    ``net_arch`` holds one entry, the scorer's hidden width.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        hidden = self.net_arch[0] if self.net_arch else 64
        self.q_net = CandidateScorer(_layout(self.features_extractor), hidden)  # type: ignore[assignment]


class CandidateDQNPolicy(DQNMultiInputPolicy):
    """DQN policy over :class:`CandidateQNetwork` (features extractor: :class:`GraphExtractor`)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("features_extractor_class", GraphExtractor)
        kwargs.setdefault("net_arch", [64])
        super().__init__(*args, **kwargs)

    def make_q_net(self) -> CandidateQNetwork:
        """Build a Q-network (online or target), each with its own extractor."""
        net_args = self._update_features_extractor(self.net_args, features_extractor=None)
        return CandidateQNetwork(**net_args).to(self.device)


class MaskedActorCriticPolicy(MultiInputActorCriticPolicy):
    """PPO policy for ``Discrete`` actions that masks with the observation's ``action_mask``.

    Raises:
        ValueError: At construction, if the observation has no ``action_mask`` of the action
            space's size.
    """

    def __init__(self, observation_space: Any, action_space: Any, *args: Any, **kwargs: Any):
        mask = observation_space.spaces.get("action_mask")
        n = getattr(action_space, "n", None)
        if mask is None or n is None or int(np.prod(mask.shape)) != int(n):
            raise ValueError(
                "MaskedActorCriticPolicy needs Discrete actions and an observation key "
                "'action_mask' of the same size; wrap the env in agents.rl.wrappers.FlatActionMask"
            )
        super().__init__(observation_space, action_space, *args, **kwargs)

    def _masked(self, obs: dict[str, Tensor], latent_pi: Tensor) -> Distribution:
        logits = self.action_net(latent_pi)
        valid = obs["action_mask"].reshape(logits.shape) > 0.5
        # a state with no valid action (never in our envs) falls back to the unmasked logits
        valid = valid | ~valid.any(dim=1, keepdim=True)
        return self.action_dist.proba_distribution(
            action_logits=logits.masked_fill(~valid, MASKED_LOGIT)
        )

    def _latents(self, obs: dict[str, Tensor]) -> tuple[Tensor, Tensor]:
        features = self.extract_features(obs)
        if self.share_features_extractor:
            return self.mlp_extractor(features)
        pi_features, vf_features = features
        return (
            self.mlp_extractor.forward_actor(pi_features),
            self.mlp_extractor.forward_critic(vf_features),
        )

    def forward(self, obs: Any, deterministic: bool = False) -> tuple[Tensor, Tensor, Tensor]:
        """Masked action, value and log-probability (as the parent's ``forward``)."""
        latent_pi, latent_vf = self._latents(obs)
        distribution = self._masked(obs, latent_pi)
        actions = distribution.get_actions(deterministic=deterministic)
        log_prob = distribution.log_prob(actions)
        return actions.reshape((-1, *self.action_space.shape)), self.value_net(latent_vf), log_prob

    def evaluate_actions(self, obs: Any, actions: Tensor) -> tuple[Tensor, Tensor, Tensor | None]:
        """Values, log-probabilities and entropy of ``actions`` under the masked policy."""
        latent_pi, latent_vf = self._latents(obs)
        distribution = self._masked(obs, latent_pi)
        return self.value_net(latent_vf), distribution.log_prob(actions), distribution.entropy()

    def get_distribution(self, obs: Any) -> Distribution:
        """The masked action distribution (used by ``predict``)."""
        features = super().extract_features(obs, self.pi_features_extractor)
        return self._masked(obs, self.mlp_extractor.forward_actor(features))
