"""The LLM extractor: any server speaking the OpenAI-compatible chat API.

One request per article (the paper's prompt of figure 3, extended to all steps): the model is
asked for every step's actions as ``{verb, object, relation, target}`` (``cut(apple, with,
knife)``), with the answer constrained by a JSON schema (``response_format`` of type
``json_schema``, which llama.cpp, vLLM, Ollama and hosted servers accept). The answer is
checked here: an answer that is not JSON is asked again (it counts as a try); a step whose
entry is malformed or missing is rejected with its reason; relations are checked against the
schema's complement relations when the actions are grounded (an unknown one rejects the
action).

Settings come from the arguments, else ``SKILLKG_LLM_BASE_URL`` (e.g.
``http://127.0.0.1:8080/v1``), ``SKILLKG_LLM_MODEL`` and ``SKILLKG_LLM_API_KEY``. Failed
requests (no answer, HTTP 429 or 5xx, an answer that is not JSON) are retried ``max_retries``
times with exponential backoff (``backoff_s``, doubling); other HTTP errors fail at once. No
LLM runs on the project's machines: the tests run this extractor against a small server on
loopback that replays hand-written answers in the chat-completion format.
"""

from __future__ import annotations

import json
import os
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Sequence
from typing import Any

from kg.schema import COMPLEMENT_RELATIONS
from kg.update.candidates import UpdateError
from kg.update.extract import StepReading
from kg.update.ground import Mention, Problem
from kg.update.howto import HowTo

BASE_URL_VARIABLE = "SKILLKG_LLM_BASE_URL"
MODEL_VARIABLE = "SKILLKG_LLM_MODEL"
KEY_VARIABLE = "SKILLKG_LLM_API_KEY"
_RETRY_STATUS = frozenset({408, 409, 429, 500, 502, 503, 504})

#: The JSON schema the answer must follow.
ANSWER_SCHEMA: dict[str, Any] = {
    "type": "object",
    "additionalProperties": False,
    "required": ["steps"],
    "properties": {
        "steps": {
            "type": "array",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": ["step", "actions"],
                "properties": {
                    "step": {"type": "integer"},
                    "actions": {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "additionalProperties": False,
                            "required": ["verb", "object", "relation", "target"],
                            "properties": {
                                "verb": {"type": "string"},
                                "object": {"type": ["string", "null"]},
                                "relation": {
                                    "type": ["string", "null"],
                                    "enum": [*COMPLEMENT_RELATIONS, None],
                                },
                                "target": {"type": ["string", "null"]},
                            },
                        },
                    },
                },
            },
        }
    },
}

SYSTEM_PROMPT = (
    "You extract robot manipulation actions from how-to instructions. For every numbered step, "
    "list the actions it asks for, in order: each verb with the noun it acts on and, if the "
    "step says where or with what, one relation and its noun. Format of one action: "
    "cut(apple, with, knife) -> "
    '{"verb": "cut", "object": "apple", "relation": "with", "target": "knife"}. '
    f"Relations: {', '.join(COMPLEMENT_RELATIONS)}. Use null for a missing part. "
    'Answer with JSON only: {"steps": [{"step": 1, "actions": [...]}, ...]}.'
)


class LLMError(UpdateError):
    """The LLM server could not be used (down, refusing, or answering nonsense)."""


class ChatClient:
    """A minimal client of ``POST {base_url}/chat/completions`` (stdlib only).

    Args:
        base_url: The API root, e.g. ``http://127.0.0.1:8080/v1``.
        model: The model name the server expects.
        api_key: Sent as ``Authorization: Bearer``; none when empty.
        timeout_s: Timeout of one request, s.
        max_retries: Further tries after a failed one.
        backoff_s: Wait before the first retry, s (doubled after each).
        sleep: The wait function (tests pass a recorder).
    """

    def __init__(
        self,
        base_url: str,
        model: str,
        api_key: str = "",
        timeout_s: float = 60.0,
        max_retries: int = 3,
        backoff_s: float = 0.5,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        if not base_url.startswith(("http://", "https://")):
            raise LLMError(f"LLM base URL {base_url!r} must start with http:// or https://")
        self.url = base_url.rstrip("/") + "/chat/completions"
        self.model, self.api_key = model, api_key
        self.timeout_s, self.max_retries, self.backoff_s = timeout_s, max_retries, backoff_s
        self.sleep = sleep

    def _post(self, payload: dict[str, Any]) -> tuple[int | None, str]:
        headers = {"Content-Type": "application/json"}
        if self.api_key:
            headers["Authorization"] = f"Bearer {self.api_key}"
        request = urllib.request.Request(
            self.url, json.dumps(payload).encode(), headers, method="POST"
        )
        try:
            with urllib.request.urlopen(request, timeout=self.timeout_s) as response:
                return response.status, response.read().decode("utf-8", "replace")
        except urllib.error.HTTPError as error:
            return error.code, error.read().decode("utf-8", "replace")
        except (urllib.error.URLError, OSError, TimeoutError) as error:
            return None, str(getattr(error, "reason", error))

    def complete_json(self, messages: Sequence[dict[str, str]], schema: dict[str, Any]) -> Any:
        """Send the chat and return the answer's content parsed as JSON.

        Raises:
            LLMError: After the last try, naming the last failure.
        """
        payload = {
            "model": self.model,
            "messages": list(messages),
            "temperature": 0,
            "response_format": {
                "type": "json_schema",
                "json_schema": {"name": "howto_actions", "strict": True, "schema": schema},
            },
        }
        failure = ""
        for attempt in range(self.max_retries + 1):
            if attempt:
                self.sleep(self.backoff_s * 2 ** (attempt - 1))
            status, body = self._post(payload)
            if status is None:
                failure = f"no answer from {self.url} ({body})"
                continue
            if status in _RETRY_STATUS:
                failure = f"{self.url} answered HTTP {status}: {body[:200]}"
                continue
            if status != 200:
                raise LLMError(f"{self.url} answered HTTP {status}: {body[:300]}")
            try:
                content = json.loads(body)["choices"][0]["message"]["content"]
                return json.loads(content)
            except (ValueError, KeyError, IndexError, TypeError) as error:
                failure = f"the answer is not the JSON asked for ({error}): {body[:200]!r}"
        tries = self.max_retries + 1
        raise LLMError(f"the LLM gave no usable answer in {tries} tries: {failure}")


class LLMExtractor:
    """Extract actions with an LLM (see the module docstring for settings and checks).

    Args:
        base_url: API root (default ``$SKILLKG_LLM_BASE_URL``).
        model: Model name (default ``$SKILLKG_LLM_MODEL``).
        api_key: API key (default ``$SKILLKG_LLM_API_KEY``, may be empty).
        timeout_s: Timeout of one request, s.
        max_retries: Further tries after a failed request.
        backoff_s: First retry wait, s.
        client: A ready :class:`ChatClient` (the other settings are then ignored).

    Raises:
        LLMError: If no base URL or model is given or set.
    """

    def __init__(
        self,
        base_url: str | None = None,
        model: str | None = None,
        api_key: str | None = None,
        timeout_s: float = 60.0,
        max_retries: int = 3,
        backoff_s: float = 0.5,
        client: ChatClient | None = None,
    ) -> None:
        if client is None:
            base_url = base_url or os.environ.get(BASE_URL_VARIABLE, "")
            model = model or os.environ.get(MODEL_VARIABLE, "")
            if not base_url or not model:
                raise LLMError(
                    "the llm extractor needs a server: pass base_url and model (CLI: --llm-url, "
                    f"--llm-model) or set {BASE_URL_VARIABLE} and {MODEL_VARIABLE}"
                )
            key = api_key if api_key is not None else os.environ.get(KEY_VARIABLE, "")
            client = ChatClient(base_url, model, key, timeout_s, max_retries, backoff_s)
        self.client = client
        self.name = f"llm:{client.model}"

    @staticmethod
    def messages(howto: HowTo) -> list[dict[str, str]]:
        """The chat sent for an article."""
        lines = [f"Title: {howto.title}"]
        for number, step in enumerate(howto.steps, 1):
            lines.append(f"{number}. {step.headline}" + (f" ({step.body})" if step.body else ""))
        return [
            {"role": "system", "content": SYSTEM_PROMPT},
            {"role": "user", "content": "\n".join(lines)},
        ]

    def read(self, howto: HowTo) -> list[StepReading]:
        """Ask the model once for the whole article and check its answer step by step.

        Raises:
            LLMError: If the server is down or never answers with JSON.
        """
        answer = self.client.complete_json(self.messages(howto), ANSWER_SCHEMA)
        entries = answer.get("steps") if isinstance(answer, dict) else None
        if not isinstance(entries, list):
            raise LLMError(f"the LLM's answer has no 'steps' list: {str(answer)[:200]!r}")
        by_step: dict[int, Any] = {}
        for entry in entries:
            if isinstance(entry, dict) and isinstance(entry.get("step"), int):
                by_step.setdefault(entry["step"], entry)
        readings = []
        for number, step in enumerate(howto.steps, 1):
            readings.append(_reading(number, step.headline, by_step.get(number)))
        return readings


def _reading(number: int, text: str, entry: Any) -> StepReading:
    if entry is None:
        problem = Problem("not_understood", f"the LLM gave no actions for step {number}")
        return StepReading(number, text, problem=problem)
    actions = entry.get("actions")
    if not isinstance(actions, list) or not actions:
        problem = Problem("not_understood", f"the LLM found no action in step {number}")
        return StepReading(number, text, problem=problem)
    mentions = []
    for index, action in enumerate(actions, 1):
        problem = _malformed(action)
        if problem:
            reason = f"action {index} of the LLM's answer: {problem}"
            return StepReading(number, text, problem=Problem("malformed_answer", reason))
        relation, target = action.get("relation"), action.get("target")
        complements = ((relation, target),) if relation and target else ()
        mentions.append(
            Mention(
                number,
                action["verb"].strip().lower(),
                action.get("object") or None,
                complements,
                text,
                relations=True,
            )
        )
    return StepReading(number, text, tuple(mentions))


def _malformed(action: Any) -> str:
    if not isinstance(action, dict):
        return f"expected an object, got {type(action).__name__}"
    if not isinstance(action.get("verb"), str) or not action["verb"].strip():
        return "'verb' must be a non-empty string"
    for key in ("object", "relation", "target"):
        if action.get(key) is not None and not isinstance(action[key], str):
            return f"{key!r} must be a string or null"
    return ""
