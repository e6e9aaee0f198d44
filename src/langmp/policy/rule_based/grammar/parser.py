"""Free text to ``Intent`` clauses: ``parse_instruction`` splits the instruction into clauses,
finds each clause's verb, and reads its object, destination, tool, shape and direction.
Paraphrases are handled by the lexicon's tables and word-level matching, not by a list of known
sentences.
"""

from __future__ import annotations

import functools
import re
from typing import Final

from langmp.errors import PlanningError
from langmp.policy.rule_based.grammar.intent import (
    Intent,
    Ordinal,
    Reference,
    ReferenceQualifier,
    Relative,
    is_table,
)
from langmp.policy.rule_based.grammar.lexicon import (
    DESTINATIONS,
    DIRECTIONS,
    ORDINAL_WORDS,
    SHAPES,
    SOURCE_VERBS,
    STOP_WORDS,
    SUPERLATIVE_WORDS,
    VERB_PHRASES,
    Preposition,
    Superlative,
    Verb,
)
from langmp.policy.subtask import Relation, Shape


class InstructionParseError(PlanningError):
    """The instruction has no verb or object the rule-based planner understands."""


def normalize(text: str) -> str:
    text = text.lower().replace("’", "'")
    text = re.sub(r"[^a-z0-9' ]+", " ", text)
    text = re.sub(
        r"\b(pick|lift|take|get)\s+(the\s+|a\s+|an\s+)?(\w+(?:\s\w+)?)\s+up\b", r"\1 \3", text
    )
    text = re.sub(r"^(?:please |robot |can you |could you |would you |will you )+", "", text)
    # "the bag on the left" / "the fruit in the middle": a qualifier, not a destination
    text = re.sub(
        r"\b(?:on|at|in) the (far )?(left|right)\b(?!(?: side| part| half| end)? of)",
        r"\2most",
        text,
    )
    text = re.sub(r"\b(?:in|at) the (middle|center|centre)\b(?! of)", "middle", text)
    return re.sub(r"\s+", " ", text).strip()


def _find_verb(clause: str) -> tuple[Verb, str] | None:
    """(canonical verb, rest of the clause) for the earliest verb phrase in the clause."""
    best: tuple[int, int, Verb] | None = None
    for verb, phrases in VERB_PHRASES.items():
        for phrase in phrases:
            match = re.search(rf"\b{re.escape(phrase)}\b", clause)
            if match is None:
                continue
            key = (match.start(), -len(phrase), verb)
            if best is None or key < best:
                best = key
    if best is None:
        return None
    start, negative_length, verb = best
    return verb, clause[start - negative_length :].strip()


_CLAUSE_SPLIT = re.compile(r"\b(?:and then|then|after that|afterwards|and finally|finally)\b|,")


def _split_clauses(text: str) -> list[str]:
    parts: list[str] = []
    for piece in _CLAUSE_SPLIT.split(text):
        # "pick up the apple and put it in the bowl": split on "and" before a verb.
        sub = re.split(r"\band\b(?=\s+(?:" + "|".join(_all_verb_words()) + r")\b)", piece)
        parts.extend(s.strip() for s in sub if s.strip())
    return parts


def _all_verb_words() -> list[str]:
    words = {phrase.split()[0] for phrases in VERB_PHRASES.values() for phrase in phrases}
    return sorted(words, key=len, reverse=True)


def _qualifiers(words: list[str]) -> tuple[list[str], list[ReferenceQualifier]]:
    """Pull ordinal and superlative qualifiers out of a word list."""
    keep: list[str] = []
    found: list[ReferenceQualifier] = []
    for word in words:
        if word in ORDINAL_WORDS:
            found.append(Ordinal(ORDINAL_WORDS[word]))
        elif word in SUPERLATIVE_WORDS:
            found.append(SUPERLATIVE_WORDS[word])
        else:
            keep.append(word)
    return keep, found


_RELATIVE = re.compile(
    r"\b(?:which|that|who)?\s*(?:is|are|sits|stands|lies)?\s*"
    r"(?P<rel>(?:(?:to|on|at|in) the )?(?:left|right)(?: side| part| half| end)? of|next to|near|"
    r"nearest to|closest to|close to|"
    r"in front of|behind)\s+(?P<anchor>.+)$"
)


_RELATIVE_WORDS: Final = (
    ("left", Relation.LEFT_OF),
    ("right", Relation.RIGHT_OF),
    ("front", Relation.FRONT_OF),
    ("behind", Relation.BEHIND),
)
_TABLE_PARTS: Final[dict[Relation, Superlative]] = {
    Relation.LEFT_OF: Superlative.LEFTMOST,
    Relation.RIGHT_OF: Superlative.RIGHTMOST,
    Relation.FRONT_OF: Superlative.NEAREST,
    Relation.BEHIND: Superlative.FARTHEST,
    Relation.NEAR: Superlative.MIDDLE,
}
"""The part of the table a relation to the table names, as the object's qualifier."""


def parse_reference(text: str) -> Reference:
    """Words and qualifiers of one noun phrase ("the can which is to the right of the bowl")."""
    text = text.strip()
    qualifiers: list[ReferenceQualifier] = []
    table: tuple[str, ...] = ()
    relative = _RELATIVE.search(text)
    if relative is not None and relative.start() > 0:
        relation = relative.group("rel")
        kind = next(
            (r for word, r in _RELATIVE_WORDS if re.search(rf"\b{word}\b", relation)),
            Relation.NEAR,
        )
        anchor = parse_reference(relative.group("anchor"))
        if is_table(anchor):  # "on the left of the table": a part of it, not beside it
            qualifiers.append(_TABLE_PARTS[kind])
            table = anchor.words
        else:
            qualifiers.append(Relative(kind, anchor))
        text = text[: relative.start()].strip()
    words = [w for w in text.split() if w]
    pronoun = (
        any(w in ("it", "them", "that", "this") for w in words)
        and len([w for w in words if w not in STOP_WORDS]) == 0
    )
    words, ordinal = _qualifiers(words)
    qualifiers = ordinal + qualifiers
    content = tuple(w.rstrip("'s") if w.endswith("'s") else w for w in words if w not in STOP_WORDS)
    # "the left of the table" names that part of the table
    return Reference(content or table, tuple(qualifiers), pronoun)


def _split_destination(rest: str) -> tuple[str, Preposition | None, str | None]:
    """(object text, preposition, destination text), split at the first destination phrase."""
    best: tuple[int, int, str, Preposition] | None = None
    for phrase, relation in DESTINATIONS:
        for match in re.finditer(rf"\b{re.escape(phrase)}\b", rest):
            start = match.start()
            before = rest[:start]
            # a relative clause qualifies the object instead: "the can which is to the right of"
            if re.search(r"\b(which|that|who)\s+(is|are)?\s*$", before) or re.search(
                r"\b(is|are)\s*$", before
            ):
                continue
            if start == 0:
                continue
            key = (start, -len(phrase), phrase, relation)
            if best is None or key < best:
                best = key
            break
    if best is None:
        return rest, None, None
    start, negative_length, _, relation = best
    return rest[:start].strip(), relation, rest[start - negative_length :].strip()


_CLOSED_GRIPPER: Final = re.compile(
    r"\b(?:with|using)\s+(?:the\s+|a\s+|its\s+)?(?:gripper|fingers|hand|grippers)\s+"
    r"(?:closed|shut)\b|\b(?:with|using)\s+(?:the\s+|a\s+)?(?:closed|shut)\s+"
    r"(?:gripper|fingers|hand)\b"
)
"""A manner phrase: "with the gripper closed", "using closed fingers"."""


def _strip_manner(text: str) -> tuple[str, bool]:
    match = _CLOSED_GRIPPER.search(text)
    if match is None:
        return text, False
    return f"{text[: match.start()]} {text[match.end() :]}".strip(), True


def _strip_tool(text: str) -> tuple[str, str | None]:
    match = re.search(r"\b(?:with|using)\s+(?P<tool>.+)$", text)
    if match is None:
        return text, None
    return text[: match.start()].strip(), match.group("tool").strip()


def _strip_source(text: str) -> str:
    """The object without where it is taken from ("from the dispenser", "out of the box"):
    perception shows where it is, and the source's words would name the wrong object."""
    match = re.search(r"\b(?:out of|from)\s+\S", text)
    return text if match is None or match.start() == 0 else text[: match.start()].strip()


def parse_clause(clause: str) -> Intent:
    found = _find_verb(clause)
    if found is None:
        raise InstructionParseError(
            f"no action I know in {clause!r}; known verbs: " + ", ".join(sorted(VERB_PHRASES))
        )
    verb, rest = found
    rest, closed_gripper = _strip_manner(rest)
    rest, tool_text = _strip_tool(rest)
    if verb in SOURCE_VERBS:
        rest = _strip_source(rest)
    tool = parse_reference(tool_text) if tool_text else None
    shape = next((s for s in SHAPES if re.search(rf"\b{s}s?\b", rest)), None)
    direction = None
    direction_word = re.search(
        r"\b(?:to the |towards the |toward the )?(left|right|forward|forwards|away|back|backward|"
        r"backwards)\s*$",
        rest,
    )
    if verb in (Verb.PUSH, Verb.SLIDE, Verb.MOVE) and direction_word is not None:
        direction = DIRECTIONS[direction_word.group(1)]
        rest = rest[: direction_word.start()].strip()
    if verb is Verb.DRAW:
        if shape is not None:
            rest = re.sub(rf"\b(?:a |an )?{shape}s?\b", " ", rest).strip()
        obj_text, relation, dest_text = _split_destination(" " + rest if rest else "")
        destination = parse_reference(dest_text) if dest_text else None
        return Intent(
            Verb.DRAW,
            None,
            destination,
            relation,
            tool,
            Shape((shape or "circle").upper()),
            None,
            closed_gripper,
        )
    obj_text, relation, dest_text = _split_destination(rest)
    obj = parse_reference(obj_text) if obj_text else None
    destination = parse_reference(dest_text) if dest_text else None
    if destination is not None and not destination.words and not destination.pronoun:
        # "pick the can to the left": the qualifiers belong to the object
        if obj is not None:
            obj = Reference(obj.words, obj.qualifiers + destination.qualifiers, obj.pronoun)
        destination, relation = None, None
    if verb is Verb.PICK and obj is not None and is_table(destination):
        # "pick the can in the center of the table": where it is, not where it goes
        assert destination is not None
        middle = (Superlative.MIDDLE,) if relation is Preposition.CENTER else ()
        obj = Reference(obj.words, obj.qualifiers + middle + destination.qualifiers, obj.pronoun)
        destination, relation = None, None
    placing = (
        Preposition.ON,
        Preposition.CENTER,
        Preposition.IN,
        Preposition.TO,
        Preposition.NEAR,
    )
    if verb is Verb.PICK and destination is not None and relation in placing:
        verb = Verb.PLACE
    if verb is Verb.PRESS and obj is None:
        raise InstructionParseError(f"what should I press in {clause!r}?")
    return Intent(verb, obj, destination, relation, tool, None, direction, closed_gripper)


@functools.lru_cache(maxsize=256)
def parse_instruction(text: str) -> tuple[Intent, ...]:
    """Every clause of ``text`` as an ``Intent``; raises ``InstructionParseError`` if none.

    Cached: the command line checks the instruction before the run and the decomposer reads it
    at every step, and the result (frozen data) is parsed once."""
    normalized = normalize(text)
    if not normalized:
        if text.strip():
            raise InstructionParseError(
                f"the rule-based planner reads English instructions only, and {text!r} has no "
                "English words; write it in English (for example 'put the banana on the "
                "plate') or use a model with --decomposer MODEL"
            )
        raise InstructionParseError(
            "the instruction is empty; say what the robot should do, for example "
            "'put the banana on the plate'"
        )
    intents = []
    errors = []
    for clause in _split_clauses(normalized):
        try:
            intents.append(parse_clause(clause))
        except InstructionParseError as error:
            errors.append(str(error))
    if not intents:
        raise InstructionParseError(
            f"cannot understand {text!r}: {'; '.join(errors)}. Try for example "
            "'put the banana on the plate' or 'wipe the plate with the sponge'"
        )
    return tuple(intents)
