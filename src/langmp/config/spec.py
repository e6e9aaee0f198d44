"""The command line's inputs, parsed and validated once into typed specs before anything runs.

``--decomposer`` / ``--generator``: "rule-based" (the rule-based planner) or a model string
(``langmp.models`` syntax, checked here); ``--generator-tools rollout`` offers a model generator
the rollout tool, ``--max-tool-calls`` times per subtask. ``--judge``: "none" (also "off":
judge-free, J/F), "human", "human:DIR" (the manual provider), "vlm:MODEL" or "sim" (the
simulator judge, scripted, on a robot with ground truth). ``--detector``: "sim" (labels and masks
from the simulator's segmentation render) or "vlm:MODEL" (``VLMLabelerDetector``).
``--goal-form``: "paper" (default) or "extended" (``langmp.policy.goal.GoalForm``).
``--orientation``: "euler" (default, the paper's yaw) or "quaternion" (``langmp.dmp.Orientation``).
``--image-overlay`` and ``--image-width``: how the generator sees the image (``ImageView``).
``--prompts``: the prompt set the model policies are sent (``langmp.agent.prompt_set``).
Everything below this module receives these objects, never the strings.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Final, Literal

from langmp.agent.config import ablation_name
from langmp.agent.prompt_set import DEFAULT_PROMPT_SET, PromptSet
from langmp.dmp import Orientation
from langmp.errors import InvalidInputError
from langmp.models.registry import parse_model_string
from langmp.policy.goal import GoalForm
from langmp.policy.image_view import ImageView
from langmp.policy.rollout_tool import GeneratorTool, parse_generator_tools
from langmp.policy.sim_judge import SIM_JUDGE_NAME
from langmp.policy.vlm_generator import DEFAULT_MAX_TOOL_CALLS

RULE_BASED: Final = "rule-based"
"""What the command line calls the rule-based planner; summary.json calls it by its full name."""
RULE_BASED_NAME: Final = "rule-based planner"
_RULE_NAMES: Final = frozenset({RULE_BASED, RULE_BASED_NAME})

MAX_TOOL_CALLS: Final = 32
"""More rollouts per subtask than this cost more than they tell."""

JudgeKind = Literal["none", "human", "manual", "vlm", "sim"]
_NO_JUDGE: Final = frozenset({"none", "off", ""})


@dataclass(frozen=True)
class PolicySource:
    """Who plays a policy role: the rule-based planner (``model`` None) or a model string.

    ``tools`` are what the model may call before it answers, at most ``max_tool_calls`` times
    per request (only the generator is offered any: ``--generator-tools``).
    """

    model: str | None = None
    tools: tuple[GeneratorTool, ...] = ()
    max_tool_calls: int = DEFAULT_MAX_TOOL_CALLS

    @property
    def rule_based(self) -> bool:
        return self.model is None

    def describe(self) -> str:
        name = RULE_BASED_NAME if self.model is None else self.model
        if not self.tools:
            return name
        listed = ", ".join(t.value for t in self.tools)
        return f"{name} with tools {listed} (at most {self.max_tool_calls} calls per subtask)"


def with_tools(
    source: PolicySource, tools: tuple[GeneratorTool, ...], max_tool_calls: int
) -> PolicySource:
    """The generator ``source`` offered ``tools``; refused for the rule-based planner, which
    calls none."""
    if not 1 <= max_tool_calls <= MAX_TOOL_CALLS:
        raise InvalidInputError(
            f"--max-tool-calls must be an integer in 1..{MAX_TOOL_CALLS}, got {max_tool_calls}"
        )
    if tools and source.rule_based:
        raise InvalidInputError(
            "--generator-tools needs a model generator (--generator PROVIDER:MODEL); the "
            f"{RULE_BASED_NAME} calls no tools"
        )
    return replace(source, tools=tools, max_tool_calls=max_tool_calls)


def parse_policy(text: str, flag: str) -> PolicySource:
    """A --decomposer/--generator string: the rule-based planner, or a valid model string."""
    stripped = text.strip()
    if stripped.lower() in _RULE_NAMES:
        return PolicySource()
    try:
        parse_model_string(stripped)
    except InvalidInputError as error:
        raise InvalidInputError(f"{flag}: {error}; or {RULE_BASED!r} for the planner") from None
    return PolicySource(stripped)


@dataclass(frozen=True)
class JudgeSpec:
    """A parsed --judge: its kind and, for "manual" and "vlm", the model string to load."""

    kind: JudgeKind
    model: str | None = None

    @property
    def enabled(self) -> bool:
        return self.kind != "none"

    def flag(self) -> str:
        """The ``--judge`` text that parses back to this judge."""
        if self.kind == "manual":
            return "human:" + (self.model or "").removeprefix("manual:")
        if self.kind == "vlm":
            return f"vlm:{self.model}"
        return self.kind

    def describe(self) -> str:
        if self.kind == "none":
            return "none (J/F)"
        if self.kind == "sim":
            return SIM_JUDGE_NAME
        return self.kind if self.model is None else f"{self.kind}:{self.model}"


def parse_judge(text: str) -> JudgeSpec:
    """Parse a --judge string (case-insensitive kind; the model part is kept as written)."""
    stripped = text.strip()
    lowered = stripped.lower()
    if lowered in _NO_JUDGE:
        return JudgeSpec("none")
    if lowered == "human":
        return JudgeSpec("human")
    if lowered == "sim":
        return JudgeSpec("sim")
    kind, _, rest = stripped.partition(":")
    if kind.lower() in ("human", "vlm") and rest.strip():
        if kind.lower() == "human":
            return JudgeSpec("manual", "manual:" + rest.strip())
        model = parse_policy(rest, "--judge vlm:MODEL").model
        return JudgeSpec("vlm", model)
    raise InvalidInputError(
        f"--judge {text!r} is not valid; use none (or off), human, human:DIR (manual provider), "
        "vlm:MODEL (for example vlm:openai:gpt-5.2) or sim (the simulator judge, scripted)"
    )


@dataclass(frozen=True)
class DetectorSpec:
    """A parsed --detector: "sim", or "vlm" with the model string of the labeler."""

    kind: Literal["sim", "vlm"] = "sim"
    model: str | None = None

    def describe(self) -> str:
        return "sim" if self.model is None else f"vlm:{self.model}"


def parse_detector(text: str) -> DetectorSpec:
    """Parse a --detector string: "sim" or "vlm:MODEL"."""
    stripped = text.strip()
    if stripped.lower() == "sim":
        return DetectorSpec()
    kind, _, rest = stripped.partition(":")
    if kind.lower() == "vlm" and rest.strip():
        return DetectorSpec("vlm", parse_policy(rest, "--detector vlm:MODEL").model)
    raise InvalidInputError(
        f"--detector {text!r} is not valid; use sim (the simulator's segmentation render) or "
        "vlm:MODEL (a VLM names and points at the objects, for example "
        "vlm:gemini:gemini-robotics-er-1.5-preview)"
    )


def parse_goal_form(text: str) -> GoalForm:
    """Parse a --goal-form string: "paper" or "extended"."""
    try:
        return GoalForm(text.strip().lower())
    except ValueError:
        raise InvalidInputError(
            f"--goal-form {text!r} is not valid; use "
            + " or ".join(form.value for form in GoalForm)
            + " (paper: the goal is the target object's center plus dz, dyaw; extended: also "
            "dx, dy and anchors such as the table's center or a point between two objects)"
        ) from None


@dataclass(frozen=True)
class PolicySpec:
    """Every policy role of a run. ``decomposer`` None is the D/F ablation; a judge of kind
    "none" is J/F. ``goal_form`` is what a model generator
    may say about its goal (the rule-based planner anchors to objects, the paper's form)."""

    decomposer: PolicySource | None = PolicySource()
    generator: PolicySource = PolicySource()
    judge: JudgeSpec = JudgeSpec("none")
    detector: DetectorSpec = DetectorSpec()
    goal_form: GoalForm = GoalForm.PAPER
    image_view: ImageView = field(default_factory=ImageView)
    orientation: Orientation = Orientation.EULER
    """How every DMP sets the tool's orientation: yaw (the paper's) or the full quaternion."""
    prompts: PromptSet = DEFAULT_PROMPT_SET
    """Which prompt templates the model decomposer, generator and judge and s_G are rendered
    from (``--prompts``): a recording replays only with its own set."""

    def __post_init__(self) -> None:
        if self.generator.tools and self.orientation is not Orientation.EULER:
            raise InvalidInputError(
                "--generator-tools rollout rolls out yaw DMPs; use it with --orientation euler"
            )
        if self.goal_form is not GoalForm.PAPER and self.generator.rule_based:
            raise InvalidInputError(
                f"--goal-form {self.goal_form} is for a model generator; the rule-based planner "
                "uses the paper's form (--goal-form paper)"
            )
        if not self.image_view.plain and self.generator.rule_based:
            raise InvalidInputError(
                "--image-overlay and --image-width change the image a model generator is sent; "
                "the rule-based planner reads no image"
            )

    @classmethod
    def parse(
        cls,
        decomposer: str = RULE_BASED,
        generator: str = RULE_BASED,
        judge: str = "none",
        detector: str = "sim",
        *,
        decomposer_free: bool = False,
        generator_tools: str = "none",
        max_tool_calls: int | None = None,
        goal_form: str = GoalForm.PAPER,
        image_view: ImageView | None = None,
        orientation: str = Orientation.EULER,
        prompts: str | int = DEFAULT_PROMPT_SET,
    ) -> PolicySpec:
        """``generator_tools``: ``--generator-tools`` (none, or rollout); ``max_tool_calls``
        None is ``DEFAULT_MAX_TOOL_CALLS``; ``prompts``: ``--prompts``."""
        source = parse_policy(decomposer, "--decomposer")
        tools = parse_generator_tools(generator_tools)
        if tools and decomposer_free:
            raise InvalidInputError(
                "--generator-tools works per subtask; the decomposer-free generator plans the "
                "whole task at once, so drop --decomposer-free or --generator-tools"
            )
        return cls(
            None if decomposer_free else source,
            with_tools(
                parse_policy(generator, "--generator"),
                tools,
                DEFAULT_MAX_TOOL_CALLS if max_tool_calls is None else max_tool_calls,
            ),
            parse_judge(judge),
            parse_detector(detector),
            parse_goal_form(goal_form),
            image_view or ImageView(),
            orientation=Orientation.parse(orientation),
            prompts=PromptSet.parse(prompts),
        )

    @property
    def ablation(self) -> str:
        return ablation_name(decomposer=self.decomposer is not None, judge=self.judge.enabled)

    @property
    def parses_instruction(self) -> bool:
        """Whether the rule-based planner reads the instruction itself (so it can be checked
        before the run): as the decomposer, or as the D/F generator."""
        if self.decomposer is not None:
            return self.decomposer.rule_based
        return self.generator.rule_based
