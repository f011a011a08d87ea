"""Shared fixtures of the agent tests: a small toy graph and quick training configs."""

from __future__ import annotations

import pytest
import torch


def toy_triples(num_entities: int = 30, num_relations: int = 3, per_relation: int = 20,
                seed: int = 0) -> torch.Tensor:  # fmt: skip
    """Random distinct ``(h, r, t)`` id triples without self loops."""
    gen = torch.Generator().manual_seed(seed)
    rows = set()
    while len(rows) < num_relations * per_relation:
        h, t = torch.randint(num_entities, (2,), generator=gen).tolist()
        r = len(rows) // per_relation
        if h != t:
            rows.add((h, r, t))
    return torch.tensor(sorted(rows), dtype=torch.long)


@pytest.fixture
def toy() -> torch.Tensor:
    """60 triples over 30 entities and 3 relations."""
    return toy_triples()
