"""The rule-based planner as a method: it decomposes and generates without a model, and takes no
judge; ``rule-based-quat`` fixes the quaternion orientation."""

from __future__ import annotations

from dataclasses import dataclass

from langmp.config.options import MethodOptions
from langmp.config.spec import JudgeSpec, PolicySource, PolicySpec
from langmp.dmp import Orientation
from langmp.methods.base import Method


@dataclass(frozen=True)
class RuleBasedMethod(Method):
    def make_spec(self, options: MethodOptions) -> PolicySpec:
        return PolicySpec(
            PolicySource(),
            PolicySource(),
            JudgeSpec("none"),
            options.detector,
            orientation=self.orientation or options.orientation,
        )


METHODS: tuple[RuleBasedMethod, ...] = (
    RuleBasedMethod(
        "rule-based",
        "rule-based",
        "the rule-based planner (no model, no judge)",
        uses_model=False,
        uses_judge=False,
    ),
    RuleBasedMethod(
        "rule-based-quat",
        "rule-based quat",
        "the rule-based planner, quaternion orientation (--orientation quaternion)",
        uses_model=False,
        uses_judge=False,
        orientation=Orientation.QUATERNION,
    ),
)
