"""What an update proposes: candidate triples and entities, each with its provenance.

Every source (a how-to text, an external knowledge base, an alignment) turns what it found into
:class:`Candidate` triples and, where it knows more about an entity than its name (a description,
properties), :class:`EntityCandidate` entities. Each carries a :class:`Provenance`: where it came
from (the file or endpoint), where inside it (the step, the resource), which extractor proposed
it and the evidence (the text of the step, the external triple).

Validation (:mod:`kg.update.validate`) turns each rejected candidate into a :class:`Rejection`
with a machine-readable ``code`` and a human-readable ``reason``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from kg.errors import KGError
from kg.store.base import Entity, Triple


@dataclass(frozen=True)
class Provenance:
    """Where a candidate comes from.

    Attributes:
        source: The document or service, e.g. ``howto:recipes/make_coffee.md`` or
            ``sparql:http://127.0.0.1:7878/query``.
        extractor: What proposed it, e.g. ``rules``, ``llm:qwen2.5-7b``, ``fusion.string``.
        locator: Where inside the source, e.g. ``step 3`` or ``dbr:Salt``; empty for the
            whole source.
        evidence: The text or external statement it was read from (kept short by the caller).

    Example:
        >>> Provenance("howto:tea.md", "rules", "step 1", "Place 1 tea bag in your teacup.")
        ... # doctest: +ELLIPSIS
        Provenance(source='howto:tea.md', extractor='rules', locator='step 1', ...)
    """

    source: str
    extractor: str
    locator: str = ""
    evidence: str = ""

    def __post_init__(self) -> None:
        for name in ("source", "extractor"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value.strip():
                raise UpdateError(f"provenance {name} must be a non-empty string, got {value!r}")

    def as_dict(self) -> dict[str, str]:
        """A JSON-serialisable form."""
        return {
            "source": self.source,
            "extractor": self.extractor,
            "locator": self.locator,
            "evidence": self.evidence,
        }


@dataclass(frozen=True)
class Candidate:
    """A triple an update proposes to write.

    Attributes:
        triple: The triple.
        provenance: Where it comes from.
        confidence: The source's confidence in ``[0, 1]``, if it gives one (alignment scores).
    """

    triple: Triple
    provenance: Provenance
    confidence: float | None = None

    def as_dict(self) -> dict[str, Any]:
        """A JSON-serialisable form."""
        head, relation, tail = self.triple.head, self.triple.relation, self.triple.tail
        out: dict[str, Any] = {"triple": [head, relation, tail], **self.provenance.as_dict()}
        if self.confidence is not None:
            out["confidence"] = self.confidence
        return out


@dataclass(frozen=True)
class EntityCandidate:
    """An entity an update proposes to create or to enrich (description, properties).

    Entities that candidate triples name but no :class:`EntityCandidate` describes are created
    from their names (:meth:`kg.store.base.Entity.from_name`) when validation allows it.
    """

    entity: Entity
    provenance: Provenance

    def as_dict(self) -> dict[str, Any]:
        """A JSON-serialisable form."""
        e = self.entity
        return {
            "entity": e.name,
            "layer": e.layer.value,
            "knowledge_type": e.ktype.value,
            **self.provenance.as_dict(),
        }


@dataclass(frozen=True)
class Rejection:
    """A candidate that validation (or an extractor) refused, and why.

    Attributes:
        code: A short machine-readable code, e.g. ``unknown_relation``, ``layer_mismatch``,
            ``type_conflict``, ``new_entity_not_allowed``, ``not_understood``.
        reason: What is wrong and how to fix it.
        provenance: Where the refused candidate came from.
        candidate: The refused triple or entity (``None`` for a source step that yielded
            nothing usable).
    """

    code: str
    reason: str
    provenance: Provenance
    candidate: Candidate | EntityCandidate | None = None

    def as_dict(self) -> dict[str, Any]:
        """A JSON-serialisable form."""
        out: dict[str, Any] = {"code": self.code, "reason": self.reason}
        out |= self.provenance.as_dict()
        if isinstance(self.candidate, Candidate):
            t = self.candidate.triple
            out["triple"] = [t.head, t.relation, t.tail]
        elif isinstance(self.candidate, EntityCandidate):
            out["entity"] = self.candidate.entity.name
        return out

    def describe(self) -> str:
        """One line: where, what and why."""
        where = " ".join(p for p in (self.provenance.source, self.provenance.locator) if p)
        what = ""
        if isinstance(self.candidate, Candidate):
            t = self.candidate.triple
            what = f" ({t.head}, {t.relation}, {t.tail})"
        elif isinstance(self.candidate, EntityCandidate):
            what = f" {self.candidate.entity.name}"
        return f"{where}{what}: [{self.code}] {self.reason}"


class UpdateError(KGError):
    """An update that cannot be carried out; nothing was written."""


class UpdateRejectedError(UpdateError):
    """An update refused because some candidates were rejected; nothing was written.

    Attributes:
        rejections: Every rejected candidate with its reason.
        hint: How to go on (e.g. which option writes the accepted part).
    """

    def __init__(self, rejections: Sequence[Rejection], hint: str = "") -> None:
        self.rejections = tuple(rejections)
        self.hint = hint
        shown = [r.describe() for r in self.rejections[:10]]
        more = len(self.rejections) - len(shown)
        lines = [f"{len(self.rejections)} candidate(s) rejected, nothing written:", *shown]
        if more > 0:
            lines.append(f"... and {more} more")
        if hint:
            lines.append(hint)
        super().__init__("\n  ".join(lines))


def group_by_provenance(
    candidates: Sequence[Candidate],
) -> Mapping[Provenance, list[Candidate]]:
    """Candidates grouped by provenance, in first-seen order."""
    groups: dict[Provenance, list[Candidate]] = {}
    for candidate in candidates:
        groups.setdefault(candidate.provenance, []).append(candidate)
    return groups
