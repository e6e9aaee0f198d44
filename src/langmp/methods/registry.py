"""The methods by name: the built-in ones, then those that packages list under the
``langmp.methods`` entry-point group, so that ``langmp eval --methods NAME`` finds them.

A ``Method`` object travels to the worker process as it is, so it must be picklable (a
module-level class, as every method here is).
"""

from __future__ import annotations

from importlib.metadata import entry_points
from typing import Final

from langmp.errors import InvalidInputError, UnknownNameError
from langmp.methods import lmp, lmp_adapt, openpi, rule_based, trajgen
from langmp.methods.base import Method

ENTRY_POINT_GROUP: Final = "langmp.methods"

_REGISTRY: dict[str, Method] = {}


def register_method(method: Method) -> Method:
    """Add ``method`` so that ``langmp eval --methods`` and ``langmp run --method`` find it.

    Args:
        method: a ``Method`` (picklable: workers receive it as it is).

    Returns:
        ``method``, so that a module can register what it defines in one line.

    Raises:
        InvalidInputError: a method of that name is already registered.
    """
    if method.name in _REGISTRY:
        raise InvalidInputError(f"method {method.name!r} is already registered")
    _REGISTRY[method.name] = method
    return method


def _load_entry_points() -> None:
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        if entry.name not in _REGISTRY:
            loaded = entry.load()
            method = loaded() if callable(loaded) and not isinstance(loaded, Method) else loaded
            if not isinstance(method, Method):
                raise InvalidInputError(
                    f"entry point {entry.name!r} of {ENTRY_POINT_GROUP!r} gives "
                    f"{type(method).__name__}, not a langmp.methods.Method"
                )
            register_method(method)


def methods() -> tuple[Method, ...]:
    """Every registered method, built-in ones first."""
    _load_entry_points()
    return tuple(_REGISTRY.values())


def get_method(name: str) -> Method:
    key = name.strip().lower()
    if key not in _REGISTRY:
        _load_entry_points()
    try:
        return _REGISTRY[key]
    except KeyError:
        raise UnknownNameError(
            f"unknown method {name!r}; methods: {', '.join(_REGISTRY)}"
        ) from None


def parse_methods(text: str) -> tuple[Method, ...]:
    """``--methods``: names joined by commas, each once."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise InvalidInputError(
            f"--methods is empty; pass names joined by ',' from: {', '.join(_REGISTRY)}"
        )
    return tuple(dict.fromkeys(get_method(n) for n in names))


for _method in (
    *lmp.METHODS,
    *lmp_adapt.METHODS,
    rule_based.METHODS[0],
    rule_based.METHODS[1],
    *lmp.QUATERNION_METHODS,
    trajgen.METHOD,
    openpi.METHOD,
):
    register_method(_method)
