"""Generate ``data/pykeen_reference.npz``: PyKEEN's rank-based metrics on fixed random scores.

Run with the separate PyKEEN virtual environment (never the project's)::

    python3 -m venv /root/.cache/skillkg-gym/pykeen
    /root/.cache/skillkg-gym/pykeen/bin/pip install pykeen
    /root/.cache/skillkg-gym/pykeen/bin/python tests/benchmarks/make_pykeen_fixture.py

Scores come from dense tables ``tail_table[h, r, t]`` (score of ``(h, r, t)`` as a tail query)
and ``head_table[r, t, h]`` (as a head query), so every query has one consistent score row.
Two cases are written: ``ties`` (integer scores in 0..4, many ties) and ``continuous``.
PyKEEN runs its whole evaluation loop (its own filtering included) through a stub model
whose ``predict`` returns these tables, with ``RankBasedEvaluator(filtered=True)`` and
``filtered=False``; the test compares our evaluator with the stored metrics.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pykeen
import torch
from pykeen.evaluation import RankBasedEvaluator

NUM_ENTITIES = 40
NUM_RELATIONS = 4
OUT = Path(__file__).parent / "data" / "pykeen_reference.npz"

#: PyKEEN metric name -> our metric key.
METRIC_NAMES = {
    "inverse_harmonic_mean_rank": "mrr",
    "hits_at_1": "hits_at_1",
    "hits_at_3": "hits_at_3",
    "hits_at_10": "hits_at_10",
    "arithmetic_mean_rank": "mr",
}
SIDES = ("head", "tail", "both")
RANK_TYPES = ("optimistic", "pessimistic", "realistic")


class TableModel(torch.nn.Module):
    """Stub with the parts of ``pykeen.models.Model`` that the evaluation loop uses."""

    def __init__(self, tail_table: torch.Tensor, head_table: torch.Tensor) -> None:
        super().__init__()
        self.tail_table = tail_table
        self.head_table = head_table
        self.num_entities = NUM_ENTITIES
        self.num_relations = NUM_RELATIONS
        self.device = torch.device("cpu")

    def predict(
        self,
        hrt_batch: torch.Tensor,
        target: str,
        slice_size: int | None = None,
        mode: object = None,
    ) -> torch.Tensor:
        """Scores of all candidates of every query of the batch."""
        h, r, t = hrt_batch.unbind(1)
        if target == "tail":
            return self.tail_table[h, r].clone()
        if target == "head":
            return self.head_table[r, t].clone()
        raise ValueError(target)


def unique_triples(rng: np.random.Generator, n: int) -> np.ndarray:
    """Draw ``n`` distinct triples with few heads per relation, so queries share answers."""
    flat = rng.choice(12 * NUM_RELATIONS * NUM_ENTITIES, size=n, replace=False)
    h = flat // (NUM_RELATIONS * NUM_ENTITIES)  # heads 0..11: many (h, r) queries repeat
    r = (flat // NUM_ENTITIES) % NUM_RELATIONS
    t = flat % NUM_ENTITIES
    return np.stack([h, r, t], 1)


def raw_metrics(model: TableModel, mapped: torch.Tensor) -> object:
    """Unfiltered metrics through PyKEEN's rank and metric code.

    ``RankBasedEvaluator(filtered=False).evaluate`` fails in PyKEEN 1.11.1 ("needs the true
    scores!": its loop passes ``true_scores=None`` when not filtering), so the batches are
    fed to ``process_scores_`` directly, as its loop does, with the true scores.
    """
    evaluator = RankBasedEvaluator(filtered=False)
    for batch in mapped.split(16):
        for target, column in (("head", 0), ("tail", 2)):
            scores = model.predict(batch, target)
            true = scores[torch.arange(batch.shape[0]), batch[:, column]].unsqueeze(-1)
            evaluator.process_scores_(batch, target, scores=scores, true_scores=true)
    return evaluator.finalize()


def main() -> None:
    """Write the fixture."""
    rng = np.random.default_rng(20240128)
    all_triples = unique_triples(rng, 400)
    all_triples[::7, 2] = rng.integers(0, 5, size=len(all_triples[::7]))  # shared tails too
    all_triples = np.unique(all_triples, axis=0)
    rng.shuffle(all_triples)
    test, known = all_triples[:80], all_triples[80:]
    arrays: dict[str, np.ndarray] = {
        "num_entities": np.array(NUM_ENTITIES),
        "num_relations": np.array(NUM_RELATIONS),
        "test_triples": test,
        "filter_triples": known,  # train + valid; the test triples are added by both tools
        "pykeen_version": np.array(pykeen.get_version()),
    }
    shape = (NUM_ENTITIES, NUM_RELATIONS, NUM_ENTITIES)
    cases = {
        "ties": tuple(rng.integers(0, 5, size=shape).astype(np.int8) for _ in "ht"),
        "continuous": tuple(rng.standard_normal(shape).astype(np.float16) for _ in "ht"),
    }  # stored compactly; float16 values are exact in float32
    names: list[str] = []
    values: list[float] = []
    mapped = torch.as_tensor(test, dtype=torch.long)
    extra = torch.as_tensor(known, dtype=torch.long)
    for case, (tails, heads) in cases.items():
        heads = np.ascontiguousarray(heads.transpose(1, 2, 0))  # [h, r, t] -> [r, t, h]
        arrays[f"{case}/tail_table"] = tails
        arrays[f"{case}/head_table"] = heads
        tail_table = torch.as_tensor(tails.astype(np.float32))
        head_table = torch.as_tensor(heads.astype(np.float32))
        model = TableModel(tail_table, head_table)
        results = {
            "filtered": RankBasedEvaluator(filtered=True).evaluate(
                model=model,
                mapped_triples=mapped,
                batch_size=16,
                use_tqdm=False,
                additional_filter_triples=extra,
            ),
            "raw": raw_metrics(model, mapped),
        }
        for setting, result in results.items():
            for side in SIDES:
                for rank_type in RANK_TYPES:
                    for name, key in METRIC_NAMES.items():
                        value = result.get_metric(f"{side}.{rank_type}.{name}")
                        names.append(f"{case}/{setting}/{side}/{rank_type}/{key}")
                        values.append(value)
    arrays["metric_names"] = np.array(names)
    arrays["metric_values"] = np.array(values, dtype=np.float64)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(OUT, **arrays)
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes) with pykeen {pykeen.get_version()}")


if __name__ == "__main__":
    main()
