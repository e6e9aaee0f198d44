"""Versioned prompt templates, shipped as files in ``langmp/policy/prompts``.

Each template is ``NAME.vN.md`` with ``$placeholder`` fields. ``render`` fills every field and
refuses unknown or missing ones, so a prompt can never go out with a hole in it, and the version
of every prompt a run used is recorded next to its transcript.
"""

from __future__ import annotations

import string
from dataclasses import dataclass
from functools import cache
from importlib import resources

from langmp.errors import InvalidInputError, UnknownNameError

PROMPT_PACKAGE = "langmp.policy"
PROMPT_FOLDER = "prompts"
DEFAULT_VERSION = "v1"
GENERATOR_PROMPT_VERSION = "v2"
"""The generator prompts' default version (``prompts/generator*.v2.md``)."""
JUDGE_PROMPT_VERSION = "v2"
"""The judge prompts' default version (``prompts/judge*.v2.md``)."""
GROUNDING_PROMPT_VERSION = "v2"
"""The grounding prompts' default version (``prompts/grounding*.v2.md``)."""


@dataclass(frozen=True)
class PromptTemplate:
    """One template file: its name, version, and text with ``$field`` placeholders."""

    name: str
    version: str
    text: str

    @property
    def fields(self) -> frozenset[str]:
        found = set()
        for match in string.Template.pattern.finditer(self.text):
            field = match.group("named") or match.group("braced")
            if field:
                found.add(field)
        return frozenset(found)

    @property
    def id(self) -> str:
        return f"{self.name}.{self.version}"

    def render(self, **values: object) -> str:
        """Fill every placeholder; extra or missing values are an error."""
        missing = self.fields - values.keys()
        extra = values.keys() - self.fields
        if missing or extra:
            raise InvalidInputError(
                f"prompt {self.id}: missing fields {sorted(missing)}, unknown fields "
                f"{sorted(extra)}; the template has {sorted(self.fields)}"
            )
        return string.Template(self.text).substitute({k: str(v) for k, v in values.items()})


def available_prompts() -> tuple[str, ...]:
    """Every ``NAME.vN`` shipped with the package."""
    folder = resources.files(PROMPT_PACKAGE).joinpath(PROMPT_FOLDER)
    return tuple(
        sorted(
            entry.name.removesuffix(".md")
            for entry in folder.iterdir()
            if entry.name.endswith(".md")
        )
    )


@cache
def load_prompt(name: str, version: str = DEFAULT_VERSION) -> PromptTemplate:
    """Read ``prompts/NAME.VERSION.md`` from the installed package."""
    folder = resources.files(PROMPT_PACKAGE).joinpath(PROMPT_FOLDER)
    resource = folder.joinpath(f"{name}.{version}.md")
    if not resource.is_file():
        raise UnknownNameError(
            f"no prompt template {name}.{version}; available: {', '.join(available_prompts())}"
        )
    return PromptTemplate(name, version, resource.read_text(encoding="utf-8"))
