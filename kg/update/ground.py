"""Grounding: what an extractor read (verbs, noun phrases, prepositions) -> the KB's actions.

An extractor gives, per step, :class:`Mention` s: a verb, the phrase it acts on and its
complements (prepositions with phrases, or schema relations with phrases from an LLM). The
:class:`Grounder` turns them into :class:`Frame` s in the knowledge base's terms, reading only
the knowledge base:

* **verb -> action concept**: the verb itself if the knowledge base has that concept, else the
  lexicon's verb table, else WordNet synonyms and hypernyms (``dunk`` -> ``dip``);
* **phrases -> entities** (:class:`~kg.update.entities.EntityIndex`); pronouns (``it``) are the
  last object named;
* **roles from the action's knowledge**: the action concept's ``complements`` property says
  which relations it takes, its ``pre``/``pre_<relation>`` literals what its object and
  complement must be (``holding(?object)``, ``affords(?complement, receptacle)``,
  ``at(?object, ?complement)``). Among the entities the text names, the one held, where the
  object lies, where it came from (``put it back``) and the single entity with the required
  affordance, the first that satisfies the literals fills each role (``pour the hot water
  into the cup`` while holding the kettle: ``pour(kettle, into cup)``). A complement the text
  leaves out is taken from the knowledge base's own templates (the commonest target of the
  same action and relation for the same object, then for any object);
* **discourse**: a small state follows the steps through the actions' ``post`` literals
  (held object, where things are, what containers hold), or by the concept's name
  (``take``/``place``-like) where the knowledge base gives no postconditions.

A knowledge base without these properties (SkillKG) gets plain extraction: the text's object
and the relation its preposition names.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from kg.schema import COMPLEMENT_RELATIONS, KnowledgeType, Layer, parse_name
from kg.store.base import KnowledgeBase
from kg.update.discourse import TAKE_LIKE, State, advance
from kg.update.discourse import literals as parse_literals
from kg.update.entities import EntityIndex, Match, new_name
from kg.update.lexicon import Lexicon, default_lexicon


@dataclass(frozen=True)
class Mention:
    """One action as an extractor read it (before grounding).

    Attributes:
        step: The 1-based step it comes from.
        verb: The verb lemma (``pick up``, ``tip``) or, from an LLM, the action word.
        object: The phrase it acts on (``tea bag``, ``it``), if any.
        complements: ``(preposition or relation, phrase)`` pairs.
        text: The words it was read from (evidence).
        back: The text says the object goes back where it came from.
        relations: ``complements`` name schema relations (an LLM's answer), not prepositions.
    """

    step: int
    verb: str
    object: str | None
    complements: tuple[tuple[str, str], ...] = ()
    text: str = ""
    back: bool = False
    relations: bool = False


@dataclass(frozen=True)
class Frame:
    """One grounded action: concept, subject, object and complements as entity names."""

    step: int
    concept: str
    subject: str | None
    object: str | None
    complements: tuple[tuple[str, str], ...]
    text: str = ""

    def describe(self) -> str:
        """``pour(ur5.i, kettle.o, into cup.o)``, as :class:`~kg.store.ActionStep` prints."""
        parts = [p for p in (self.subject, self.object) if p]
        parts += [f"{relation} {entity}" for relation, entity in self.complements]
        return f"{parse_name(self.concept).stem}({', '.join(parts)})"


@dataclass(frozen=True)
class Problem:
    """Why a mention could not be grounded: a code and a reason."""

    code: str
    reason: str


class Grounder:
    """Grounds mentions in one knowledge base (read once, at construction).

    Args:
        kb: The knowledge base.
        lexicon: Word lists, lemmas and WordNet.
        subject: The performer of every action; the knowledge base's commonest ``subject`` of
            template actions when ``None`` (``ur5.i`` in the make-drink knowledge).
        new_actions: Verbs naming no action concept become new concepts (``whisk.a``);
            otherwise such a clause is skipped with its reason.
    """

    def __init__(
        self,
        kb: KnowledgeBase,
        lexicon: Lexicon | None = None,
        subject: str | None = None,
        new_actions: bool = False,
    ) -> None:
        self.lex = lexicon or default_lexicon()
        self.index = EntityIndex(kb, self.lex)
        self.new_actions = new_actions
        self.concepts: dict[str, dict] = {}
        template_actions = set()
        for entity in kb.entities(layer=Layer.ACTION):
            parsed = parse_name(entity.name)
            if entity.ktype is KnowledgeType.ONTOLOGY and parsed.identifier is None:
                self.concepts[parsed.stem] = dict(entity.properties)
            elif entity.ktype is KnowledgeType.TEMPLATE:
                template_actions.add(entity.name)
        self.affords: dict[str, set[str]] = {}
        self.packaging: dict[str, str] = {}
        self.on: dict[str, str] = {}
        self.holds: dict[str, set[str]] = {}
        subjects: Counter[str] = Counter()
        edges: dict[str, list[tuple[str, str]]] = {}
        for t in kb.triples():
            if t.relation == "affords":
                self.affords.setdefault(t.head, set()).add(parse_name(t.tail).stem)
            elif t.relation == "packaging":
                self.packaging[t.head] = t.tail
            elif t.relation == "on" and t.head in self.index.names:
                self.on.setdefault(t.head, t.tail)
            elif t.relation == "with" and t.head in self.index.names:
                self.holds.setdefault(t.head, set()).add(t.tail)
            if t.head in template_actions:
                edges.setdefault(t.head, []).append((t.relation, t.tail))
                if t.relation == "subject":
                    subjects[t.tail] += 1
        self.subject = subject or (subjects.most_common(1)[0][0] if subjects else None)
        self.usage: Counter[tuple[str, str, str | None, str]] = Counter()
        for out in edges.values():
            concept = next((parse_name(x).stem for r, x in out if r == "instanceof"), None)
            obj = next((x for r, x in out if r == "object"), None)
            for relation, target in out:
                if concept and relation in COMPLEMENT_RELATIONS:
                    self.usage[(concept, relation, obj, target)] += 1

    # ------------------------------------------------------------- concepts
    def concept(self, verb: str) -> str | None:
        """The action concept stem a verb names in this knowledge base, or ``None``."""
        base = verb.split()[0]
        tried: list[str] = [verb.replace(" ", "_")]
        tried += list(self.lex.verbs.get(verb, ()))
        tried += [base, *self.lex.verbs.get(base, ())]
        for phrasal, stems in self.lex.verbs.items():  # "fish the bag out": fish out
            if phrasal.split()[0] == base and " " in phrasal:
                tried += stems
        for stem in tried:
            if stem in self.concepts:
                return stem
        wordnet = self.lex.wordnet
        if wordnet is not None:
            for alternative in wordnet.synonyms(base, "v", senses=2):
                stem = alternative.replace(" ", "_")
                if stem in self.concepts:
                    return stem
            for alternative in sorted(wordnet.hypernym_lemmas(base, "v", 2, 2)):
                stem = alternative.replace(" ", "_")
                if stem in self.concepts:
                    return stem
        return None

    # ---------------------------------------------------------------- steps
    def initial_state(self) -> State:
        """The discourse state before the first step (locations and contents from the KB)."""
        return State(location=dict(self.on), contents={k: set(v) for k, v in self.holds.items()})

    def ground(
        self, mention: Mention, state: State, focus: Sequence[str] = ()
    ) -> list[Frame] | Problem:
        """Ground one mention and advance the discourse state (unchanged on a problem).

        Returns the mention's frame, after an implied pick when the action needs its object
        in hand and the hand is empty (``drop a tea bag into the cup``: pick it first).
        """
        stem = self.concept(mention.verb)
        if stem is None:
            if not self.new_actions:
                known = ", ".join(sorted(self.concepts)[:12])
                return Problem(
                    "unknown_action",
                    f"the verb {mention.verb!r} names no action of the knowledge base "
                    f"(it has {known}{', ...' if len(self.concepts) > 12 else ''})",
                )
            stem = mention.verb.replace(" ", "_")
        props = self.concepts.get(stem, {})
        obj = self._entity(mention.object, state, focus) if mention.object else None
        texts: list[tuple[tuple[str, ...], str]] = []
        for word, phrase in mention.complements:
            if mention.relations and word not in COMPLEMENT_RELATIONS:
                return Problem(
                    "unknown_relation",
                    f"relation {word!r} is not one of {', '.join(COMPLEMENT_RELATIONS)}",
                )
            relations = tuple(
                r for r in self.lex.prepositions.get(word, (word,)) if r in COMPLEMENT_RELATIONS
            )
            if not relations:
                continue  # "for five minutes", "at once": no relation of the schema
            target = self._entity(phrase, state, focus)
            if target:
                texts.append((relations, target))
        frames = []
        implied = self._implied_pick(stem, props, obj, state, mention)
        if isinstance(implied, Frame):
            frames.append(implied)
        chosen = self._roles(stem, props, obj, texts, mention.back, state)
        if isinstance(chosen, Problem):
            return chosen
        obj, complements = chosen
        advance(stem, props, obj, complements, state)
        frames.append(
            Frame(mention.step, f"{stem}.a", self.subject, obj, tuple(complements), mention.text)
        )
        return frames

    def _implied_pick(self, stem, props, obj, state: State, mention: Mention):
        """A pick of ``obj`` when the action needs it held and nothing is held, else ``None``."""
        pre = parse_literals(props.get("pre"))
        needs_hand = any(lit[1] == "holding" and lit[2] == "?object" for lit in pre)
        picks = [c for c in sorted(TAKE_LIKE) if c in self.concepts and c != stem]
        if not (needs_hand and obj and state.held is None and picks and stem not in TAKE_LIKE):
            return None
        if obj not in self.index.names or not self._fits(
            [lit for lit in pre if lit[1] != "holding"], "?object", obj, state, {}
        ):
            return None
        pick = "pick" if "pick" in picks else picks[0]
        pick_props = self.concepts[pick]
        chosen = self._roles(pick, pick_props, obj, [], False, state)
        if isinstance(chosen, Problem):
            return None
        obj, complements = chosen
        advance(pick, pick_props, obj, complements, state)
        text = f"(implied: {stem} needs {obj} in hand) {mention.text}"
        return Frame(mention.step, f"{pick}.a", self.subject, obj, tuple(complements), text)

    def _entity(self, phrase: str, state: State, focus: Sequence[str]) -> str | None:
        words = phrase.lower().split()
        if words and words[-1] in self.lex.pronouns and len(words) == 1:
            return state.last or state.held
        found: Match | None = self.index.resolve(phrase, focus)
        return found.entity if found else new_name(self.index, phrase)

    # ---------------------------------------------------------------- roles
    def _holds(self, literal, role: str, value: str, state: State, bindings: dict) -> bool:
        negated, name, a, b = literal
        if role not in (a, b):
            return True
        if name == "holding" and a == role:
            return (state.held == value) != negated
        if name == "affords" and a == role and b:
            affords = self.affords.get(value, set())
            affords = affords | self.affords.get(self.packaging.get(value, ""), set())
            return (b in affords) != negated
        if name == "contains" and a == role and b not in (None, "*"):
            return (value != b) != negated  # nothing contains itself: "dip in the water"
        if name == "at" and b == role and a == "?object" and "?object" in bindings:
            where = state.location.get(bindings["?object"])
            return where is None or (where == value) != negated
        return True

    def _fits(self, literals, role: str, value: str, state: State, bindings: dict) -> bool:
        return all(self._holds(lit, role, value, state, bindings) for lit in literals)

    def _roles(self, stem, props, obj, texts, back, state):
        pre = parse_literals(props.get("pre"))
        allowed = props.get("complements")
        if not isinstance(allowed, list) or not allowed:  # the KB does not say: plain reading
            complements = [(rels[0], target) for rels, target in texts]
            return obj, complements
        # The held object replaces a known entity that cannot be the object ("pour the water"
        # while holding the kettle); a name the knowledge base lacks stays, for validation.
        candidates = [x for x in (obj, state.held) if x]
        if obj and obj not in self.index.names:
            candidates = [obj]
        chosen_obj = next(
            (c for c in candidates if self._fits(pre, "?object", c, state, {})), obj or None
        )
        if chosen_obj is None:
            return Problem("no_object", f"{stem}: the text names nothing it could act on")
        bindings = {"?object": chosen_obj}
        displaced = [obj] if obj and obj != chosen_obj else []
        for relations, target in texts:  # what the text says, in its order
            if target not in self.index.names:  # a name the KB lacks stays, for validation
                usable = [r for r in relations if r in allowed] or list(relations)
                return chosen_obj, [(usable[0], target)]
            for relation in [r for r in relations if r in allowed]:
                if self._complement_fits(props, pre, relation, target, state, bindings):
                    return chosen_obj, [(relation, target)]
                container = self._container(target, chosen_obj, state)
                if container and self._complement_fits(
                    props, pre, relation, container, state, bindings
                ):
                    return chosen_obj, [(relation, container)]
        implicit = []
        if back and chosen_obj in state.origin:
            implicit.append(state.origin[chosen_obj])
        implicit += displaced + [t for _, t in texts]
        if state.held and state.held != chosen_obj:
            implicit.append(state.held)
        if chosen_obj in state.location:
            implicit.append(state.location[chosen_obj])
        if chosen_obj in state.origin:
            implicit.append(state.origin[chosen_obj])
        implicit += self._used(stem, chosen_obj)
        for target in implicit:
            for relation in allowed:
                if self._complement_fits(
                    props, pre, relation, target, state, bindings
                ) and self._may_be_at(pre, chosen_obj, target, state):
                    return chosen_obj, [(relation, target)]
        for relation in allowed:
            unique = self._unique(props, pre, relation, state, bindings)
            if unique:
                return chosen_obj, [(relation, unique)]
        said = ", ".join(f"{rels[0]} {t}" for rels, t in texts) or "nothing"
        return Problem(
            "no_complement",
            f"{stem} needs a complement ({' or '.join(allowed)}); the text gives {said} and "
            "none fits the action's preconditions: say where, e.g. 'from the production area'",
        )

    def _complement_fits(self, props, pre, relation, target, state, bindings) -> bool:
        literals = pre + parse_literals(props.get(f"pre_{relation}"))
        return target != bindings["?object"] and self._fits(
            literals, "?complement", target, state, bindings
        )

    def _may_be_at(self, pre, obj: str, target: str, state: State) -> bool:
        """An implicit ``at(?object, ?complement)`` in a receptacle needs the object put there."""
        if not any(lit[1] == "at" and lit[3] == "?complement" for lit in pre):
            return True
        if state.location.get(obj) == target:
            return True
        is_receptacle = "receptacle" in self.affords.get(target, set())
        return not is_receptacle or obj in state.contents.get(target, set())

    def _container(self, substance: str, obj: str, state: State) -> str | None:
        """The container meant by its content (``dip it in the water`` -> the cup).

        The receptacle the object came from or lies in first, then the last receptacle the
        substance went into, then anything holding it.
        """
        for place in (state.origin.get(obj), state.location.get(obj)):
            if place and "receptacle" in self.affords.get(place, set()):
                return place
        holders = [c for c, held in state.contents.items() if substance in held and c != substance]
        receptacles = [c for c in holders if "receptacle" in self.affords.get(c, set())]
        return (receptacles or holders or [None])[-1]

    def _used(self, stem: str, obj: str) -> list[str]:
        """Targets of this action in stored templates: same object, similar ones, any."""
        kinds = self.index.kinds(obj)
        same: Counter[str] = Counter()
        similar: Counter[str] = Counter()
        other: Counter[str] = Counter()
        for (concept, _relation, o, target), n in sorted(self.usage.items()):
            if concept != stem:
                continue
            if o == obj:
                same[target] += n
            elif o and kinds & self.index.kinds(o):
                similar[target] += n
            other[target] += n
        ranked = [t for counter in (same, similar, other) for t, _ in counter.most_common()]
        return list(dict.fromkeys(ranked))

    def _unique(self, props, pre, relation, state, bindings) -> str | None:
        literals = pre + parse_literals(props.get(f"pre_{relation}"))
        needs = [lit for lit in literals if lit[1] == "affords" and lit[2] == "?complement"]
        if not needs:
            return None
        fits = [
            name
            for name in self.index.names
            if self._complement_fits(props, pre, relation, name, state, bindings)
            and self.affords.get(name)
        ]
        return fits[0] if len(fits) == 1 else None
