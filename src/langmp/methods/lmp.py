"""LMP, the paper's method, with its ablations (J/F: judge-free, D/F: decomposer-free) and the
variants measured against it: a generator that may roll its DMPs out first (``*-rollout``), the
extended goal form (``lmp-anchors*``) and the quaternion orientation (``lmp-quat*``)."""

from __future__ import annotations

from dataclasses import dataclass

from langmp.config.options import MethodOptions
from langmp.config.spec import JudgeSpec, PolicySpec, with_tools
from langmp.dmp import Orientation
from langmp.methods.base import Method
from langmp.policy.goal import GoalForm
from langmp.policy.rollout_tool import GeneratorTool
from langmp.policy.vlm_generator import DEFAULT_MAX_TOOL_CALLS


def lmp_policies(
    options: MethodOptions,
    *,
    decomposer: bool,
    judge: bool,
    tools: tuple[GeneratorTool, ...] = (),
    goal_form: GoalForm = GoalForm.PAPER,
    orientation: Orientation | None = None,
) -> PolicySpec:
    """The model (the rule-based planner without one) decomposes, unless D/F, and generates,
    offered ``tools``; the judge refines unless J/F. ``orientation`` None follows the options."""
    source = options.source()
    return PolicySpec(
        source if decomposer else None,
        with_tools(source, tools, DEFAULT_MAX_TOOL_CALLS),
        options.judge if judge else JudgeSpec("none"),
        options.detector,
        goal_form,
        orientation=orientation or options.orientation,
    )


@dataclass(frozen=True)
class LMPMethod(Method):
    """LMP with its switches: ``decomposer`` False is D/F, ``uses_judge`` False is J/F."""

    decomposer: bool = True
    tools: tuple[GeneratorTool, ...] = ()
    goal_form: GoalForm = GoalForm.PAPER

    def make_spec(self, options: MethodOptions) -> PolicySpec:
        return lmp_policies(
            options,
            decomposer=self.decomposer,
            judge=self.uses_judge,
            tools=self.tools,
            goal_form=self.goal_form,
            orientation=self.orientation,
        )


def _lmp(
    name: str,
    column: str,
    description: str,
    *,
    judge: bool,
    decomposer: bool = True,
    tools: tuple[GeneratorTool, ...] = (),
    goal_form: GoalForm = GoalForm.PAPER,
    orientation: Orientation | None = None,
) -> LMPMethod:
    return LMPMethod(
        name,
        column,
        description,
        uses_model=True,
        uses_judge=judge,
        decomposer=decomposer,
        tools=tools,
        goal_form=goal_form,
        orientation=orientation,
    )


_ROLLOUT = (GeneratorTool.ROLLOUT,)
_QUAT = Orientation.QUATERNION
METHODS: tuple[LMPMethod, ...] = (
    _lmp("lmp", "LMP", "the model decomposes and generates; the judge refines", judge=True),
    _lmp("lmp-jf", "LMP J/F", "LMP without the judge", judge=False),
    _lmp("lmp-df", "LMP D/F", "the model generates the whole task; the judge refines",
         judge=True, decomposer=False),
    _lmp("lmp-jf-df", "LMP J/F D/F", "LMP without the judge and the decomposer", judge=False,
         decomposer=False),
    # beyond the paper, measured against lmp and lmp-jf
    _lmp("lmp-rollout", "LMP+rollout",
         "LMP whose generator may roll its DMPs out first (--generator-tools rollout)",
         judge=True, tools=_ROLLOUT),
    _lmp("lmp-jf-rollout", "LMP J/F+rollout",
         "LMP J/F whose generator may roll out first (--generator-tools rollout)", judge=False,
         tools=_ROLLOUT),
    _lmp("lmp-anchors", "LMP anchors", "LMP with the extended goal form (anchors, dx, dy)",
         judge=True, goal_form=GoalForm.EXTENDED),
    _lmp("lmp-anchors-jf", "LMP anchors J/F", "LMP anchors without the judge", judge=False,
         goal_form=GoalForm.EXTENDED),
)  # fmt: skip
QUATERNION_METHODS: tuple[LMPMethod, ...] = (
    _lmp("lmp-quat", "LMP quat", "LMP with the quaternion orientation (--orientation quaternion)",
         judge=True, orientation=_QUAT),
    _lmp("lmp-jf-quat", "LMP J/F quat", "LMP J/F with the quaternion orientation", judge=False,
         orientation=_QUAT),
)  # fmt: skip
"""The paper's "Other Action Representations": fixed to the quaternion orientation, so that one
table shows them beside their Euler (yaw) originals."""
