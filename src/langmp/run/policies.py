"""Policies from a ``PolicySpec``: decomposer, generator, judge and detector, ready to run.

``build_policies`` loads every model string before any run folder exists, so a bad string, a
missing key or an unreadable ``replay:`` file fails with nothing written; ``Policies.attach``
then points the models at the run's transcript and usage tracker. The VLM labeler's vocabulary
is the object library's kinds (``langmp.sim.objects.LIBRARY``): every label a built-in object
can have, the same for every scene, so the detector is not told which objects this scene holds.
The simulator judge (``--judge sim``) watches one robot, so ``sim_judge`` builds it per run
(``run_agent`` does), from the robot, its scene and its checker. The model policies are
prompted with the spec's prompt set (``PolicySpec.prompts``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from langmp.checkers.base import TaskChecker
from langmp.config.spec import PolicySource, PolicySpec
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError
from langmp.models.model import StructuredModel
from langmp.models.replay import RecordedFirstBackend, ReplayBackend
from langmp.models.transcript import Transcript
from langmp.models.usage import UsageTracker
from langmp.perception.detector import Detector
from langmp.perception.sim_segmentation import SimSegmentationDetector
from langmp.perception.vlm_labeler import VLMLabelerDetector
from langmp.policy.calls import PolicyCall
from langmp.policy.decomposer import Decomposer, VLMDecomposer
from langmp.policy.generator import Generator
from langmp.policy.human_judge import HumanJudge
from langmp.policy.judge import Judge
from langmp.policy.rollout_tool import generator_tools
from langmp.policy.rule_based.decomposer import RuleBasedDecomposer
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.policy.sim_judge import ObservedRobot, SimJudge
from langmp.policy.vlm_generator import VLMGenerator
from langmp.policy.vlm_judge import VLMJudge
from langmp.robot import Robot, RobotDescription

if TYPE_CHECKING:
    from langmp.sim.scene_spec import SceneSpec


@dataclass
class Policies:
    """The policy roles of one run and the models behind them (closed with ``close``).

    ``decomposer`` None is the D/F ablation, ``judge`` None is J/F (or, for ``--judge sim``,
    a judge ``sim_judge`` builds per run). Every policy decision is sent to the ``listeners``
    (the run folder registers one).
    """

    spec: PolicySpec
    decomposer: Decomposer | None
    generator: Generator
    judge: Judge | None
    detector: Detector
    dmp: CartesianDMP
    models: dict[str, StructuredModel] = field(default_factory=dict)
    """Every model the roles use, by model string (one per distinct string)."""
    listeners: list[Callable[[PolicyCall], None]] = field(default_factory=list)

    def notify(self, call: PolicyCall) -> None:
        for listener in self.listeners:
            listener(call)

    def attach(self, transcript: Transcript, usage: UsageTracker) -> None:
        """Record every model call of these policies in ``transcript`` and ``usage``."""
        for model in self.models.values():
            model.transcript = transcript
            model.usage = usage

    def close(self) -> None:
        for model in self.models.values():
            model.close()

    @property
    def replayed_calls(self) -> int:
        """Model calls answered from a recording (``build_policies(recorded=...)``)."""
        return sum(
            m.backend.replayed
            for m in self.models.values()
            if isinstance(m.backend, RecordedFirstBackend)
        )


def detector_vocabulary() -> tuple[str, ...]:
    """The VLM labeler's labels: every kind in the object library (not this scene's objects)."""
    from langmp.sim.objects import LIBRARY

    return tuple(sorted(LIBRARY))


def build_policies(
    spec: PolicySpec,
    *,
    description: RobotDescription | None = None,
    dmp: CartesianDMP | None = None,
    model_options: dict[str, Any] | None = None,
    recorded: Path | None = None,
) -> Policies:
    """Decomposer, generator, judge and detector for ``spec``; models load through
    ``langmp.models`` (one model per distinct string, shared between roles). The rule-based
    planner plans for ``description`` (default: the MuJoCo tabletop's). With ``recorded`` (a
    transcript), every model answers from it first and asks its provider only for requests it
    does not hold (resuming a run).

    Args:
        spec: who plays each role (``langmp.config.PolicySpec``).
        description: the robot the rule-based planner and the model generator plan for.

    Returns:
        The run's ``Policies``; the caller closes them (``Policies.close``).

    Raises:
        InvalidInputError: a model string, a key or a ``replay:`` file that cannot be used;
            nothing is left open.
    """
    from langmp.models import load_model

    dmp = dmp or CartesianDMP()
    options = dict(model_options or {})
    models: dict[str, StructuredModel] = {}
    policies = Policies(
        spec,
        None,
        RuleBasedGenerator(dmp, orientation=spec.orientation),
        None,
        SimSegmentationDetector(),
        dmp,
    )

    def model(name: str) -> StructuredModel:
        if name not in models:
            models[name] = load_model(name, **options)
            if recorded is not None and not isinstance(models[name].backend, ReplayBackend):
                models[name].backend = RecordedFirstBackend(
                    models[name].backend, ReplayBackend(recorded)
                )
        return models[name]

    try:
        on_call = policies.notify
        versions = spec.prompts.versions
        policies.decomposer = _decomposer(spec.decomposer, model, on_call, versions.decomposer)
        generator_source: PolicySource = spec.generator
        if generator_source.model is None:
            policies.generator = RuleBasedGenerator(
                dmp,
                description=description or TABLETOP_DESCRIPTION,
                on_call=on_call,
                orientation=spec.orientation,
            )
        else:
            envelope = (description or TABLETOP_DESCRIPTION).envelope
            policies.generator = VLMGenerator(
                model(generator_source.model),
                dmp,
                on_call=on_call,
                tools=generator_tools(generator_source.tools, dmp, envelope),
                max_tool_calls=generator_source.max_tool_calls,
                goal_form=spec.goal_form,
                robot=description,
                image_view=spec.image_view,
                orientation=spec.orientation,
                prompt_version=versions.generator,
            )
        if spec.judge.kind == "human":
            policies.judge = HumanJudge(on_call=on_call)
        elif spec.judge.model is not None:
            policies.judge = VLMJudge(
                model(spec.judge.model), on_call=on_call, prompt_version=versions.judge
            )
        if spec.detector.model is not None:
            policies.detector = VLMLabelerDetector(
                model(spec.detector.model), labels=detector_vocabulary()
            )
    except BaseException:
        for built in models.values():
            built.close()
        raise
    policies.models = models
    return policies


def check_sim_judge(spec: PolicySpec, robot: Robot[Any], scene: SceneSpec | None) -> None:
    """Refuse ``--judge sim`` without ground truth to judge from (before anything runs)."""
    if spec.judge.kind != "sim":
        return
    if not isinstance(robot, ObservedRobot):
        raise InvalidInputError(
            f"--judge sim needs a simulated robot with ground truth; {type(robot).__name__} has "
            "none (use --judge human or vlm:MODEL)"
        )
    if scene is None:
        raise InvalidInputError(
            "--judge sim needs the scene (its objects' labels and sizes): pass the SceneSpec as "
            "run_agent's scene"
        )


def sim_judge(
    policies: Policies,
    robot: Robot[Any],
    scene: SceneSpec | None,
    checker: TaskChecker | None,
) -> Judge | None:
    """The run's judge: the simulator judge for ``--judge sim`` (watching ``robot``, reporting to
    the policies' listeners), else ``policies.judge``."""
    if policies.spec.judge.kind != "sim":
        return policies.judge
    check_sim_judge(policies.spec, robot, scene)
    assert isinstance(robot, ObservedRobot) and scene is not None
    return SimJudge(robot, scene, checker, on_call=policies.notify)


def _decomposer(
    source: PolicySource | None,
    model: Callable[[str], StructuredModel],
    on_call: Callable[[PolicyCall], None],
    prompt_version: str,
) -> Decomposer | None:
    if source is None:
        return None
    if source.model is None:
        return RuleBasedDecomposer(on_call=on_call)
    return VLMDecomposer(model(source.model), on_call=on_call, prompt_version=prompt_version)
