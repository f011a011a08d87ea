"""Knowledge update (paper, section 4): sources -> candidates -> validation -> one write.

Every source of new knowledge (a how-to text, an external knowledge base, an alignment) goes
the same way through this package's core:

1. **Candidates with provenance.** The source proposes :class:`Candidate` triples (and, for
   descriptions or properties, :class:`EntityCandidate` entities), each with a
   :class:`Provenance`: the ``source`` (``howto:FILE``, ``sparql:URL``), the ``extractor``
   (``rules``, ``llm:MODEL``, ``fusion.string``, ...), the ``locator`` inside the source
   (``step 3``, ``dbr:Salt``) and the ``evidence`` (the text read).
2. **Validation** (:func:`validate`): relations, name suffixes and the layers each relation
   links (:data:`SIGNATURES`) are checked against :mod:`kg.schema`, and names against the
   store (an entity stored with another layer or knowledge type is a conflict; ``create``
   limits which layers may get new entities). Each refused candidate becomes a
   :class:`Rejection` with a ``code`` and a ``reason``.
3. **One all-or-nothing write** (:func:`write`, or :func:`update` for both steps): one
   :meth:`~kg.store.base.KnowledgeBase.add` call, so a refused write leaves the store as it
   was. Any rejection refuses the whole update (:class:`UpdateRejectedError`) unless
   ``partial=True``. The source of what was written is kept as the ``provenance`` list property
   of the entities it wrote (one JSON text per update and source location, the triples each
   entity heads included), which the embedded store, Neo4j and RDF all keep;
   :func:`provenance_of` and :func:`triple_provenance` read it back.

Example:
    >>> from kg.store import Entity, MemoryStore, Triple
    >>> kb = MemoryStore()
    >>> kb.add([Entity.from_name("salt.o")])
    >>> source = Provenance("sparql:http://127.0.0.1:7878/query", "fusion.string", "dbr:Salt")
    >>> result = update(kb, [Candidate(Triple("salt.o", "hypernym", "mineral.o"), source)])
    >>> result.created, len(result.triples)
    (('mineral.o',), 1)
    >>> triple_provenance(kb, Triple("salt.o", "hypernym", "mineral.o"))[0].provenance.locator
    'dbr:Salt'
    >>> bad = Candidate(Triple("salt.o", "tastes", "mineral.o"), source)
    >>> validate(kb, [bad]).rejected[0].code
    'unknown_relation'

Text to template (paper, section 4.2): :func:`kg.update.howto.read_howto` reads a Markdown or
JSON how-to; an extractor (:mod:`kg.update.extract`: ``rules``, offline and deterministic, or
:mod:`kg.update.llm`: any OpenAI-compatible chat server) reads each step's actions;
:mod:`kg.update.ground` grounds them in the knowledge base; and
:func:`kg.update.template.update_from_howto` builds the template in SkillKG's form and writes
it through this core. ``skillkg kb update --howto FILE`` is :mod:`kg.update.cli`.
"""

from kg.update.candidates import (
    Candidate,
    EntityCandidate,
    Provenance,
    Rejection,
    UpdateError,
    UpdateRejectedError,
)
from kg.update.validate import SIGNATURES, Validation, signature_problem, validate
from kg.update.write import (
    PROVENANCE_KEY,
    ProvenanceRecord,
    UpdateResult,
    provenance_of,
    triple_provenance,
    update,
    write,
)

__all__ = [
    "PROVENANCE_KEY",
    "SIGNATURES",
    "Candidate",
    "EntityCandidate",
    "Provenance",
    "ProvenanceRecord",
    "Rejection",
    "UpdateError",
    "UpdateRejectedError",
    "UpdateResult",
    "Validation",
    "provenance_of",
    "signature_problem",
    "triple_provenance",
    "update",
    "validate",
    "write",
]
