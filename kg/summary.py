"""Statistics of the knowledge sources, as ``skillkg kb stats`` and the leaderboard show them.

Both summaries end with the counts of the knowledge base built from the source.
"""

from __future__ import annotations

from pathlib import Path

from kg.store import KnowledgeBase


def kb_counts(kb: KnowledgeBase) -> dict[str, object]:
    """Counts of a store per layer, knowledge type and relation."""
    stats = kb.stats()
    return {
        "kb_entities": stats.entities,
        "kb_triples": stats.triples,
        "by_layer": dict(stats.by_layer),
        "by_knowledge_type": dict(stats.by_ktype),
        "by_relation": dict(stats.by_relation),
    }


def skillkg_summary(data: Path | None = None, variant: str = "meta") -> dict[str, object]:
    """Statistics of the published SkillKG data.

    Args:
        data: A layout directory or dataset root (default: ``$SKILLKG_DATA``).
        variant: The layout to read from a dataset root (``split`` or ``meta``).

    Returns:
        ``dataset``, ``layout``, ``path``, ``entities``, ``relations``, ``triples``,
        ``unique_triples`` (and for the split ``splits`` and ``test_in_train``), followed by the
        counts of the knowledge base built from it.
    """
    from kg.datasets import load_skillkg

    loaded = load_skillkg(data, variant=variant)
    summary: dict[str, object] = {"dataset": "skillkg", "layout": loaded.layout}
    summary["path"] = str(loaded.path)
    summary |= loaded.stats()
    summary |= kb_counts(loaded.to_knowledge_base())
    return summary


def make_drink_kb(
    catalogue: Path | None = None, fuse_with: Path | None = None, fuse: bool = False
) -> KnowledgeBase:
    """Build the make-drink knowledge base, optionally fused into SkillKG-meta.

    Args:
        catalogue: A make-drink TOML file (default: the packaged catalogue).
        fuse_with: SkillKG data (directory or root; default ``$SKILLKG_DATA``) to fuse with.
        fuse: Whether to fuse with SkillKG-meta.
    """
    from kg.makedrink import build_make_drink_kb, load_catalogue

    loaded = load_catalogue(catalogue)
    if not fuse:
        return build_make_drink_kb(loaded)
    from kg.datasets import load_skillkg

    base = load_skillkg(fuse_with, variant="meta").to_knowledge_base()
    return build_make_drink_kb(loaded, fuse_skillkg=base)


def make_drink_summary(
    catalogue: Path | None = None, fuse_with: Path | None = None, fuse: bool = False
) -> dict[str, object]:
    """Statistics of our make-drink knowledge.

    Args:
        catalogue: A make-drink TOML file (default: the packaged catalogue).
        fuse_with: SkillKG data to fuse with (see :func:`make_drink_kb`).
        fuse: Whether the knowledge-base counts are of the knowledge fused into SkillKG-meta.

    Returns:
        ``beverages``, ``categories``, ``templates``, ``priors``, ``tests``,
        ``oracle_sequence_accuracy`` and ``category_baseline_accuracy``, followed by the counts
        of the knowledge base built from it.
    """
    from kg.makedrink import load_catalogue, oracle_bound

    loaded = load_catalogue(catalogue)
    oracle = oracle_bound(loaded)
    summary: dict[str, object] = {"dataset": "make-drink", "path": str(loaded.path)}
    summary |= loaded.summary()
    summary["oracle_sequence_accuracy"] = oracle.bound
    summary["category_baseline_accuracy"] = oracle.category_baseline
    summary["fused_with_skillkg"] = fuse
    summary |= kb_counts(make_drink_kb(catalogue, fuse_with, fuse))
    return summary
