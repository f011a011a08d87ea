"""The LLM extractor against a loopback server replaying recorded answers (no LLM runs here)."""

from __future__ import annotations

import socket

import pytest

from kg.makedrink import build_make_drink_kb, ground_truth, load_catalogue
from kg.store.base import signatures
from kg.update import UpdateRejectedError
from kg.update.howto import parse_markdown
from kg.update.llm import ANSWER_SCHEMA, ChatClient, LLMError, LLMExtractor
from kg.update.template import extract_template, update_from_howto
from tests.kg.update.llm_server import recorded, serve

COLA = parse_markdown(
    "# How to Pour Cola\n1. Pick up the can of cola.\n2. Tip it into the cup.\n"
    "3. Put the can back.",
    "cola.md",
)


def _extractor(server, sleeps=None) -> LLMExtractor:
    client = ChatClient(
        server.url,
        "recorded-model",
        "secret",
        timeout_s=5,
        max_retries=3,
        backoff_s=0.25,
        sleep=(sleeps.append if sleeps is not None else lambda s: None),
    )
    return LLMExtractor(client=client)


def _snapshot(kb):
    return [e.name for e in kb.entities()], kb.triples()


def test_recorded_answer_gives_the_catalogue_sequence():
    kb = build_make_drink_kb()
    with serve(recorded("pour_cola")) as server:
        extraction = extract_template(kb, COLA, _extractor(server))
    truth = ground_truth(load_catalogue(), "Pour_Soda_a")
    assert signatures(extraction.steps()) == signatures(truth)
    assert extraction.candidates[0].provenance.extractor == "llm:recorded-model"
    request = server.requests[0]["body"]
    assert request["model"] == "recorded-model"
    assert request["response_format"]["type"] == "json_schema"
    assert request["response_format"]["json_schema"]["schema"] == ANSWER_SCHEMA
    assert "2. Tip it into the cup." in request["messages"][1]["content"]


def test_server_errors_are_retried_with_backoff():
    sleeps: list[float] = []
    kb = build_make_drink_kb()
    with serve(recorded("server_error_then_answer")) as server:
        extraction = extract_template(kb, COLA, _extractor(server, sleeps))
    assert len(server.requests) == 3
    assert sleeps == [0.25, 0.5]
    assert len(extraction.frames) == 3


def test_a_malformed_answer_is_asked_again():
    kb = build_make_drink_kb()
    with serve(recorded("malformed_then_answer")) as server:
        extraction = extract_template(kb, COLA, _extractor(server))
    assert len(server.requests) == 2 and len(extraction.frames) == 3


def test_never_valid_json_is_a_clear_error_and_nothing_is_written():
    kb = build_make_drink_kb()
    before = _snapshot(kb)
    with serve(recorded("malformed")) as server, pytest.raises(LLMError, match="4 tries"):
        update_from_howto(kb, COLA, _extractor(server))
    assert _snapshot(kb) == before


def test_an_unknown_relation_rejects_its_step():
    kb = build_make_drink_kb()
    before = _snapshot(kb)
    with serve(recorded("unknown_relation")) as server:
        extraction = extract_template(kb, COLA, _extractor(server))
        assert [(r.code, r.provenance.locator) for r in extraction.rejections] == [
            ("unknown_relation", "step 2")
        ]
        assert "'inside'" in extraction.rejections[0].reason
    with serve(recorded("unknown_relation")) as server, pytest.raises(UpdateRejectedError):
        update_from_howto(kb, COLA, _extractor(server))
    assert _snapshot(kb) == before


@pytest.mark.parametrize(
    ("scenario", "code"), [("missing_step", "not_understood"), ("bad_action", "malformed_answer")]
)
def test_a_missing_or_malformed_step_is_rejected(scenario, code):
    kb = build_make_drink_kb()
    with serve(recorded(scenario)) as server:
        extraction = extract_template(kb, COLA, _extractor(server))
    assert [(r.code, r.provenance.locator) for r in extraction.rejections] == [(code, "step 2")]
    assert len(extraction.frames) == 2


def test_a_refusing_server_fails_at_once():
    kb = build_make_drink_kb()
    with serve(recorded("refused")) as server, pytest.raises(LLMError, match="HTTP 401"):
        extract_template(kb, COLA, _extractor(server))
    assert len(server.requests) == 1


def test_an_endpoint_that_is_down_is_a_clear_error():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]  # closed again below: nothing listens there
    client = ChatClient(f"http://127.0.0.1:{port}/v1", "m", max_retries=1, sleep=lambda s: None)
    with pytest.raises(LLMError, match="no answer"):
        extract_template(build_make_drink_kb(), COLA, LLMExtractor(client=client))


def test_settings_come_from_the_environment(monkeypatch):
    monkeypatch.delenv("SKILLKG_LLM_BASE_URL", raising=False)
    monkeypatch.delenv("SKILLKG_LLM_MODEL", raising=False)
    with pytest.raises(LLMError, match="SKILLKG_LLM_BASE_URL"):
        LLMExtractor()
    monkeypatch.setenv("SKILLKG_LLM_BASE_URL", "http://127.0.0.1:9/v1")
    monkeypatch.setenv("SKILLKG_LLM_MODEL", "some-model")
    monkeypatch.setenv("SKILLKG_LLM_API_KEY", "k")
    extractor = LLMExtractor()
    assert extractor.client.url == "http://127.0.0.1:9/v1/chat/completions"
    assert extractor.client.api_key == "k" and extractor.name == "llm:some-model"
    with pytest.raises(LLMError, match="http"):
        ChatClient("127.0.0.1:9", "m")
