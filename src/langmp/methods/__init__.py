"""Methods: what runs an episode. One file per method behind ``Method`` (``base``), found by
name through ``registry`` (built-in, or a package's ``langmp.methods`` entry point)."""

from langmp.methods.base import Method, TaskOutcome, TaskRequest
from langmp.methods.registry import get_method, methods, parse_methods, register_method

__all__ = [
    "Method",
    "TaskOutcome",
    "TaskRequest",
    "get_method",
    "methods",
    "parse_methods",
    "register_method",
]
