"""How-to articles: a title and step headlines (each with an optional body), Markdown or JSON.

Markdown::

    ---
    task: Make_Coffee_a        (optional front matter: the knowledge base's task to fill)
    ---
    # How to Make Instant Coffee

    1. Pick up the spoon from the stirring area.
       Any teaspoon will do.                  (indented lines: the step's body)
    2. Scoop a heaped spoonful of granules out of the jar.

Steps may also be headings (``## Step 1: Pick up the spoon``, ``### Pick up the spoon``) with
paragraphs below them as the body. JSON::

    {"title": "How to Make Instant Coffee", "task": "Make_Coffee_a",
     "steps": ["Pick up the spoon.", {"headline": "Scoop ...", "body": "..."}]}

The task name, when not given, comes from the title as SkillKG names tasks
(``How to Brew Green Tea`` -> ``Brew_Green_Tea.t``).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

from kg.errors import DataFormatError

_FRONT_KEYS = ("task",)
_NUMBERED = re.compile(r"^\s*(\d+)[.)]\s+(.*\S)\s*$")
_BULLET = re.compile(r"^\s*[-*+]\s+(.*\S)\s*$")
_HEADING = re.compile(r"^(#{1,6})\s+(.*\S)\s*$")
_STEP_PREFIX = re.compile(r"^(step\s*\d+\s*[:.)-]?\s*)", re.IGNORECASE)


@dataclass(frozen=True)
class HowToStep:
    """One step: its headline (the instruction) and optional body (details)."""

    headline: str
    body: str = ""


@dataclass(frozen=True)
class HowTo:
    """A how-to article.

    Attributes:
        title: The title (``How to Make Instant Coffee``).
        steps: The steps, in order (at least one).
        source: Where it was read from (a path, or ``<text>``).
        task: The task it describes (``Make_Coffee_a.t``): from the front matter or JSON
            ``task`` field, else from the title.
    """

    title: str
    steps: tuple[HowToStep, ...]
    source: str = "<text>"
    task: str = ""

    def __post_init__(self) -> None:
        if not self.title.strip():
            raise DataFormatError(self.source, "the article has no title ('# How to ...')")
        if not self.steps:
            raise DataFormatError(
                self.source,
                "the article has no steps; write them as a numbered list ('1. Pick up the "
                "spoon.') or as headings ('## Step 1: ...')",
            )
        for index, step in enumerate(self.steps, 1):
            if not step.headline.strip():
                raise DataFormatError(self.source, f"step {index} has no text")
        object.__setattr__(self, "task", task_name(self.task or self.title, self.source))


def task_name(text: str, source: str = "<text>") -> str:
    """A task entity name from a title or a name (``How to brew tea`` -> ``Brew_Tea.t``).

    Raises:
        DataFormatError: If nothing of the text can make a name.
    """
    stem = text.strip()
    if stem.endswith(".t"):
        stem = stem[:-2]
    if not re.fullmatch(r"[A-Za-z0-9]+(_[A-Za-z0-9]+)*", stem):
        stem = re.sub(r"^\s*how\s+to\s+", "", stem, flags=re.IGNORECASE)
        words = re.findall(r"[A-Za-z0-9]+", stem)
        stem = "_".join(w[:1].upper() + w[1:] for w in words)
    if not stem:
        raise DataFormatError(source, f"cannot make a task name from {text!r}")
    return f"{stem}.t"


def parse_markdown(text: str, source: str = "<text>") -> HowTo:
    """Read a Markdown how-to (see the module docstring).

    Raises:
        DataFormatError: Naming the line, for a bad front matter, no title or no steps.
    """
    lines = text.splitlines()
    front, start = _front_matter(lines, source)
    title = ""
    steps: list[list[str]] = []  # [headline, body lines...]
    for number, line in enumerate(lines[start:], start + 1):
        heading = _HEADING.match(line)
        numbered = _NUMBERED.match(line) or _BULLET.match(line)
        if heading and len(heading.group(1)) == 1 and not title:
            title = heading.group(2)
        elif heading:
            steps.append([_STEP_PREFIX.sub("", heading.group(2))])
        elif numbered and not line.startswith((" ", "\t")):
            steps.append([_STEP_PREFIX.sub("", numbered.groups()[-1])])
        elif line.strip() and steps:
            steps[-1].append(line.strip())
        elif line.strip() and not title:
            raise DataFormatError(
                source, "text before the title; start with '# How to ...'", line=number
            )
    parsed = tuple(HowToStep(s[0], " ".join(s[1:])) for s in steps)
    return HowTo(title, parsed, source, front.get("task", ""))


def _front_matter(lines: list[str], source: str) -> tuple[dict[str, str], int]:
    if not lines or lines[0].strip() != "---":
        return {}, 0
    values: dict[str, str] = {}
    for number, line in enumerate(lines[1:], 2):
        if line.strip() == "---":
            return values, number
        key, sep, value = line.partition(":")
        key = key.strip()
        if not sep or key not in _FRONT_KEYS:
            raise DataFormatError(
                source,
                f"front matter line {line!r}: expected 'key: value' with key one of "
                f"{', '.join(_FRONT_KEYS)}",
                line=number,
            )
        values[key] = value.strip()
    raise DataFormatError(source, "the front matter opened with '---' is never closed", line=1)


def parse_json(text: str, source: str = "<text>") -> HowTo:
    """Read a JSON how-to (see the module docstring).

    Raises:
        DataFormatError: If it is not JSON or its fields have the wrong types.
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise DataFormatError(source, f"not valid JSON: {error}", line=error.lineno) from None
    if not isinstance(data, dict):
        raise DataFormatError(source, "expected a JSON object with 'title' and 'steps'")
    title, raw = data.get("title", ""), data.get("steps", [])
    if not isinstance(title, str) or not isinstance(raw, list):
        raise DataFormatError(source, "'title' must be a string and 'steps' a list")
    steps = []
    for index, item in enumerate(raw, 1):
        if isinstance(item, str):
            steps.append(HowToStep(item))
        elif isinstance(item, dict) and isinstance(item.get("headline"), str):
            body = item.get("body", "")
            if not isinstance(body, str):
                raise DataFormatError(source, f"step {index}: 'body' must be a string")
            steps.append(HowToStep(item["headline"], body))
        else:
            raise DataFormatError(
                source, f"step {index} must be a string or {{'headline': ..., 'body': ...}}"
            )
    task = data.get("task", "")
    if not isinstance(task, str):
        raise DataFormatError(source, "'task' must be a string")
    return HowTo(title, tuple(steps), source, task)


def read_howto(path: str | Path) -> HowTo:
    """Read a how-to file: JSON when it ends in ``.json``, Markdown otherwise.

    Raises:
        DataFormatError: If the file is malformed (named, with the line where known).
        FileNotFoundError: If it does not exist.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no how-to file at {path}")
    text = path.read_text(encoding="utf-8")
    parse = parse_json if path.suffix.lower() == ".json" else parse_markdown
    return parse(text, str(path))
