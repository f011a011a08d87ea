"""Fusion writes the same triples with the same provenance into every backend."""

from __future__ import annotations

import pytest

from kg.store import Entity, Triple
from kg.update import triple_provenance
from kg.update.external import LocalEndpoint
from kg.update.fusion import Aligner, fuse

pytestmark = pytest.mark.skillkg_data


@pytest.fixture(scope="module")
def local(skillkg_root):
    from kg.sparql_server.dataset import build_store

    return LocalEndpoint(build_store(skillkg_root, wordnet=False)[0])


def test_fusion_into_each_store(any_kb, local):
    names = ["salt.o", "soy_sauce.o", "bagged_salt.o", "pot.o"]
    any_kb.add([Entity.from_name(n) for n in names], [Triple("salt.o", "in", "pot.o")])
    plan, result = fuse(any_kb, local, Aligner(method="string", threshold=0.55))
    assert plan.missed == ["bagged_salt.o"]
    stored = set(any_kb.triples())
    assert Triple("salt.o", "hypernym", "mineral.o") in stored
    assert Triple("soy_sauce.o", "ingredient", "soybean.o") in stored
    assert Triple("bagged_salt.o", "hypernym", "mineral.o") in stored  # via salt.o
    assert "mineral.o" in result.created
    record = triple_provenance(any_kb, Triple("bagged_salt.o", "hypernym", "mineral.o"))[0]
    assert record.provenance.extractor == "fusion.alignment.string"
    assert record.provenance.source == "sparql:in-process"
