"""A small OpenAI-compatible chat server on loopback that replays recorded answers.

No LLM runs on the project's machines, so the LLM extractor is tested against this server: it
answers ``POST /v1/chat/completions`` with the next recorded reply (HTTP status and the
assistant message's content, wrapped in the chat-completion format) and keeps every request
it received. The replies are hand-written in ``data/llm_answers.json``.
"""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

ANSWERS = Path(__file__).parent / "data" / "llm_answers.json"


def recorded(name: str) -> list[tuple[int, Any]]:
    """The replies of one recorded scenario: ``(status, content)`` pairs."""
    scenarios = json.loads(ANSWERS.read_text())
    return [(reply["status"], reply["content"]) for reply in scenarios[name]]


def completion(content: Any, model: str = "recorded") -> dict[str, Any]:
    """A chat-completion body whose message content is ``content`` (JSON text if not str)."""
    text = content if isinstance(content, str) else json.dumps(content)
    return {
        "id": "chatcmpl-recorded",
        "object": "chat.completion",
        "model": model,
        "choices": [
            {"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": text}}
        ],
    }


class _Handler(BaseHTTPRequestHandler):
    server: _Server

    def do_POST(self) -> None:
        length = int(self.headers.get("Content-Length", 0))
        body = json.loads(self.rfile.read(length) or b"{}")
        self.server.requests.append({"path": self.path, "body": body})
        if self.path != "/v1/chat/completions" or not self.server.replies:
            status, payload = 404, {"error": {"message": f"no route or reply for {self.path}"}}
        else:
            status, content = self.server.replies.pop(0)
            payload = completion(content) if status == 200 else {"error": {"message": content}}
        data = json.dumps(payload).encode()
        self.send_response(status)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    def log_message(self, *args: object) -> None:
        """Quiet."""


class _Server(ThreadingHTTPServer):
    replies: list[tuple[int, Any]]
    requests: list[dict[str, Any]]


@contextmanager
def serve(replies: Sequence[tuple[int, Any]]) -> Iterator[_Server]:
    """Serve ``replies`` in order on ``127.0.0.1`` (a free port); yields the server.

    ``server.url`` is the API root to give the extractor (``http://127.0.0.1:PORT/v1``).
    """
    server = _Server(("127.0.0.1", 0), _Handler)
    server.replies = list(replies)
    server.requests = []
    server.url = f"http://127.0.0.1:{server.server_address[1]}/v1"  # type: ignore[attr-defined]
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield server
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)
