"""Every error langmp raises on purpose, in one place.

Each message names the bad value and says what would be valid, so a user (or a language model
reading the message as feedback) can act on it without reading the source.
"""

from __future__ import annotations


class LangmpError(Exception):
    """Base of every error raised on purpose by langmp."""


class InvalidInputError(LangmpError, ValueError):
    """An argument has the wrong shape, a non-finite value, or a value outside its domain."""


class WeightBoundsError(InvalidInputError):
    """DMP weights or goal offsets lie outside the bounds the DMP guarantees convergence for."""


class SafetyViolationError(LangmpError):
    """A trajectory leaves the safety envelope (workspace, table clearance, speed, acceleration)."""


class UnknownObjectError(LangmpError, KeyError):
    """A name does not match any object in the scene."""

    def __str__(self) -> str:  # KeyError would otherwise quote the whole message
        return str(self.args[0]) if self.args else ""


class UnknownNameError(LangmpError, KeyError):
    """A registry lookup (scene, provider, task, camera) found nothing under that name."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class RendererClosedError(LangmpError):
    """A frame was asked of a renderer (or robot) whose GL contexts were released."""


class ModelError(LangmpError):
    """A model call failed in a way the caller should see."""


class MissingAPIKeyError(ModelError):
    """A provider needs a key that is not in the environment."""


class MissingExtraError(ModelError, ImportError):
    """An optional dependency is not installed; the message names the extra to install."""


class MissingWeightsError(ModelError, FileNotFoundError):
    """Model weights are not in the given folder or the local cache; nothing is downloaded."""


class ProviderTimeoutError(ModelError, TimeoutError):
    """A provider did not answer within the allowed time."""


class ProviderError(ModelError):
    """A provider answered with an error that retries did not fix."""


class ReplyValidationError(ModelError):
    """A model reply stayed invalid after the allowed corrective retries."""


class ReplayMismatchError(ModelError):
    """A replayed run sent a request that is not in the recorded transcript."""


class PlanningError(LangmpError):
    """The policy could not turn the instruction into a subtask or DMP parameters."""


class RunBoundError(PlanningError):
    """A run reached one of Algorithm 1's bounds (``AgentConfig``: subtasks, attempts, model
    requests, exhaustions of one subtask) and stopped as a failure; ``bound`` names the option."""

    def __init__(self, bound: str, message: str) -> None:
        super().__init__(message)
        self.bound = bound


class ExecutionError(LangmpError):
    """The robot could not execute a trajectory."""


class SandboxError(LangmpError):
    """The sandbox that runs generated code could not start, or broke its protocol."""


class PolicyServerError(LangmpError, ConnectionError):
    """An action server (openpi's websocket policy server) is down, slow, or answered with
    something that is not an action chunk."""
