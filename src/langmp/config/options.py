"""What the command line gives every method of ``langmp eval`` (and ``langmp run --method``),
parsed once: typed model, judge, detector and LMP-Adapt settings, never the flags' strings."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

from langmp.agent.adapt.settings import default_model_latency, parse_model_latency
from langmp.agent.prompt_set import DEFAULT_PROMPT_SET, PromptSet
from langmp.config.spec import (
    RULE_BASED,
    DetectorSpec,
    JudgeSpec,
    PolicySource,
    parse_detector,
    parse_judge,
    parse_policy,
)
from langmp.dmp import Orientation

ModelLatency = float | Literal["real", "default"]
"""LMP-Adapt's model latency: seconds of simulated time, ``"real"`` (the wall clock) or
``"default"`` (``langmp.agent.adapt.settings.default_model_latency`` of the generator)."""


def parse_latency(text: str | None) -> ModelLatency:
    """``--model-latency`` (None: not given)."""
    if text is None:
        return "default"
    seconds = parse_model_latency(text)
    return "real" if seconds is None else seconds


def latency_s(latency: ModelLatency, generator_model: str | None) -> float | None:
    """Seconds of simulated latency, None for real time."""
    if latency == "default":
        return default_model_latency(generator_model)
    return None if latency == "real" else float(latency)


def per_episode_model(model: str | None, folder: str) -> str | None:
    """``manual:DIR`` answers each episode's requests in its own ``DIR/<episode>`` so that
    parallel episodes never share a request folder; any other model string is kept."""
    if model is None or not model.startswith("manual:") or model == "manual:-":
        return model
    return f"{model}/{folder}"


@dataclass(frozen=True)
class MethodOptions:
    """``model``: a model string, "rule-based" (the rule-based planner), or None; ``judge``
    and ``detector``: parsed ``--judge`` and ``--detector``; ``policy_server``:
    ``--policy-server HOST:PORT``; ``time_limit_s``: robot seconds of an episode of a method
    that drives the robot itself; ``model_latency``: LMP-Adapt's; ``orientation``: for the DMP
    methods that do not fix their own; ``prompts``: the prompt set every method's model
    policies are sent (``--prompts``)."""

    model: str | None = None
    judge: JudgeSpec = field(default_factory=lambda: JudgeSpec("none"))
    detector: DetectorSpec = field(default_factory=DetectorSpec)
    policy_server: str | None = None
    time_limit_s: float = 60.0
    model_latency: ModelLatency = "default"
    orientation: Orientation = Orientation.EULER
    prompts: PromptSet = DEFAULT_PROMPT_SET

    @classmethod
    def parse(
        cls,
        model: str | None = None,
        judge: str = "none",
        detector: str = "sim",
        policy_server: str | None = None,
        time_limit_s: float = 60.0,
        model_latency: str | None = None,
        orientation: str = Orientation.EULER,
        prompts: str | int = DEFAULT_PROMPT_SET,
    ) -> MethodOptions:
        """The options from the command line's strings (``--model``, ``--judge``, ...)."""
        return cls(
            None if model is None else parse_policy(model, "--model").model or RULE_BASED,
            parse_judge(judge),
            parse_detector(detector),
            policy_server,
            time_limit_s,
            parse_latency(model_latency),
            Orientation.parse(orientation),
            PromptSet.parse(prompts),
        )

    def source(self) -> PolicySource:
        """``model`` as a policy role: the rule-based planner for None or "rule-based"."""
        return PolicySource(None if self.model in (None, RULE_BASED) else self.model)

    def for_episode(self, folder: str) -> MethodOptions:
        """These options for the episode in ``folder``: a ``manual:`` model or judge answers in
        that episode's own request folder."""
        judge = self.judge
        if judge.model is not None:
            judge = replace(judge, model=per_episode_model(judge.model, folder))
        return replace(self, model=per_episode_model(self.model, folder), judge=judge)
