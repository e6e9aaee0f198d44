"""One ``langmp run``: build the simulated robot, the policies and the run folder, then run.

``PolicySpec`` names the decomposer, generator, judge and detector the way the command line
does ("rule-based", a model string such as "openai:gpt-5.2", "none", "human", "vlm:MODEL",
"sim"; parsed by ``langmp.agent.specs``); ``build_policies`` turns them into objects, failing
early (missing key, unknown provider) before anything moves. ``run_scene`` does the whole run
and returns its summary.

The VLM labeler's vocabulary is the object library's kinds (``langmp.sim.objects.LIBRARY``):
every label a built-in object can have, the same for every scene, so the detector is not told
which objects this scene holds (the scene spec's labels are ground truth).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from langmp.agent.config import AgentConfig
from langmp.agent.execution import envelope_check
from langmp.agent.loop import LMPAgent, RunResult
from langmp.agent.run_folder import RunFolder, RunSummary
from langmp.agent.specs import (
    RULE_BASED,
    describe_policy,
    is_rule_based,
    parse_detector,
    parse_judge,
)
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError, UnknownNameError
from langmp.models.transcript import Transcript
from langmp.models.usage import UsageTracker
from langmp.perception.detector import Detector
from langmp.perception.sim_segmentation import SimSegmentationDetector
from langmp.perception.vlm_labeler import VLMLabelerDetector
from langmp.policy.calls import PolicyCall
from langmp.policy.decomposer import Decomposer, VLMDecomposer
from langmp.policy.generator import Generator, VLMGenerator
from langmp.policy.human_judge import HumanJudge
from langmp.policy.judge import Judge
from langmp.policy.rule_based.decomposer import RuleBasedDecomposer
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.vlm_judge import VLMJudge


@dataclass(frozen=True)
class PolicySpec:
    decomposer: str = RULE_BASED
    generator: str = RULE_BASED
    judge: str = "none"
    detector: str = "sim"


@dataclass(frozen=True)
class Policies:
    decomposer: Decomposer
    generator: Generator
    judge: Judge | None
    detector: Detector = field(default_factory=SimSegmentationDetector)
    models: tuple[Any, ...] = ()
    transcript: Any = None

    def close(self) -> None:
        for model in self.models:
            model.close()
        if self.transcript is not None:
            self.transcript.close()


def detector_vocabulary() -> tuple[str, ...]:
    """The VLM labeler's labels: every kind in the object library (not this scene's objects)."""
    from langmp.sim.objects import LIBRARY

    return tuple(sorted(LIBRARY))


def build_policies(
    spec: PolicySpec,
    transcript: Path | Transcript,
    on_call: Callable[[PolicyCall], None] | None = None,
    dmp: CartesianDMP = CartesianDMP(),
    model_options: dict[str, Any] | None = None,
    usage: UsageTracker | None = None,
) -> Policies:
    """Decomposer, generator and judge for ``spec``; model strings load through langmp.models.

    ``transcript`` is the run's shared ``Transcript`` (left open; its owner closes it) or a path
    to open one at (closed with the policies).
    """
    from langmp.models import load_model

    options = dict(model_options or {})
    shared = transcript if isinstance(transcript, Transcript) else Transcript(transcript)
    owned = shared if shared is not transcript else None
    models: dict[str, Any] = {}

    def model(name: str) -> Any:
        if name not in models:
            models[name] = load_model(name, transcript=shared, usage=usage, **options)
        return models[name]

    decomposer: Decomposer
    if is_rule_based(spec.decomposer):
        decomposer = RuleBasedDecomposer(on_call=on_call)
    else:
        decomposer = VLMDecomposer(model(spec.decomposer), on_call=on_call)
    generator: Generator
    if is_rule_based(spec.generator):
        generator = RuleBasedGenerator(dmp, on_call=on_call)
    else:
        generator = VLMGenerator(model(spec.generator), dmp, on_call=on_call)
    judge: Judge | None
    judge_spec = parse_judge(spec.judge)
    if judge_spec.kind == "none":
        judge = None
    elif judge_spec.kind == "human":
        judge = HumanJudge(on_call=on_call)
    else:
        assert judge_spec.model is not None
        judge = VLMJudge(model(judge_spec.model), on_call=on_call)
    detector_spec = parse_detector(spec.detector)
    detector: Detector = SimSegmentationDetector()
    if detector_spec.kind == "vlm":
        assert detector_spec.model is not None
        detector = VLMLabelerDetector(model(detector_spec.model), labels=detector_vocabulary())
    return Policies(decomposer, generator, judge, detector, tuple(models.values()), owned)


def load_scene(scene: str, seed: int | None) -> Any:
    """A built-in scene by name, or a scene file (JSON of a SceneSpec), as a ``SceneSpec``."""
    from langmp.sim.builtin_scenes import get_scene
    from langmp.sim.scene_spec import ObjectSpec, SceneSpec, randomize_poses

    path = Path(scene)
    if path.suffix == ".json" or path.exists():
        if not path.is_file():
            raise UnknownNameError(f"scene file {scene!r} does not exist")
        try:
            data = json.loads(path.read_text("utf-8"))
            items: list[dict[str, Any]] = [
                {k: tuple(v) if isinstance(v, list) else v for k, v in item.items()}
                for item in data["objects"]
            ]
            objects = tuple(ObjectSpec(**item) for item in items)
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise InvalidInputError(
                f"scene file {scene!r} is not a valid scene: {error}. Expected JSON like "
                '{"name": "mine", "objects": [{"name": "cube", "kind": "box", "xy_m": [0.5, 0.1]}]}'
            ) from None
        spec = SceneSpec(objects=objects, name=str(data.get("name", path.stem)))
        return randomize_poses(spec, seed) if seed is not None else spec
    return get_scene(scene, 0 if seed is None else seed)


@dataclass(frozen=True)
class RunOutcome:
    result: RunResult
    summary: RunSummary
    folder: RunFolder


def run_scene(
    task: str,
    scene_name: str,
    *,
    seed: int | None = 0,
    spec: PolicySpec = PolicySpec(),
    out: Path,
    config: AgentConfig | None = None,
    progress: Callable[[str], None] | None = None,
    on_call: Callable[[PolicyCall], None] | None = None,
    video: bool = True,
    video_fps: float = 12.0,
    plots: bool = True,
    model_options: dict[str, Any] | None = None,
    overwrite: bool = False,
) -> RunOutcome:
    """Run ``task`` in a simulated scene and write the run folder under ``out``.

    ``out`` must be new or empty unless ``overwrite`` (which deletes an earlier run's files).
    A judge string meaning "no judge" ("none", "off", "") makes the run judge-free (J/F)
    whatever ``config.use_judge`` says, so the summary's ablation is what actually ran.
    """
    from langmp.sim import SimRobot
    from langmp.tasks import checker_for_scene
    from langmp.video import VideoRecorder

    config = config or AgentConfig()
    if not parse_judge(spec.judge).enabled:
        config = replace(config, use_judge=False)
    parse_detector(spec.detector)  # a bad --detector fails before the run folder is made
    scene = load_scene(scene_name, seed)
    dmp = CartesianDMP()
    summary = RunSummary(
        task=task,
        scene=scene_name,
        seed=seed,
        decomposer=describe_policy(spec.decomposer) if config.use_decomposer else "none (D/F)",
        generator=describe_policy(spec.generator),
        judge=spec.judge if config.use_judge else "none (J/F)",
        ablation=config.ablation,
    )
    folder = RunFolder(out, summary, overwrite=overwrite)

    def record_call(call: PolicyCall) -> None:
        folder.add_call(call.line())
        if on_call is not None:
            on_call(call)

    try:
        policies = build_policies(
            spec, folder.transcript, record_call, dmp, model_options, usage=folder.usage
        )
    except BaseException:
        folder.close()
        raise
    config = replace(config, detector=policies.detector)
    started = time.monotonic()
    try:
        robot = SimRobot(scene)
        checker = checker_for_scene(scene.name) if scene.name == scene_name else None
        if checker is not None:
            checker.attach(robot)
        restart = getattr(checker, "restart", None)
        agent = LMPAgent(
            robot,
            policies.decomposer if config.use_decomposer else None,
            policies.generator,
            policies.judge if config.use_judge else None,
            config=config,
            dmp=dmp,
            safety=envelope_check(robot.envelope),
            folder=folder,
            progress=progress,
            plots=plots,
            on_restore=restart,
        )
        recorder = VideoRecorder(robot, config.camera, video_fps) if video else None
        if recorder is not None:
            with recorder:
                result = agent.run(task)
            recorder.save(folder.video_path)
        else:
            result = agent.run(task)
        summary.sim_s = float(robot.world.time_s)
        if checker is not None:
            check = checker.check(robot)
            summary.success = bool(result.finished and check.success)
            summary.check = check.details
        else:
            summary.success = None
            summary.check = "no checker for this scene; success is unknown"
        summary.timings_s = _timings(summary, time.monotonic() - started)
        folder.write_summary()
    finally:
        policies.close()
        folder.close()
    return RunOutcome(result, summary, folder)


def _timings(summary: RunSummary, total_s: float) -> dict[str, float]:
    attempts = [a for s in summary.subtasks for a in s.attempts]
    return {
        "total": total_s,
        "planning": sum(a.planning_s for a in attempts),
        "execution": sum(a.execution_s for a in attempts),
        "judging": sum(a.judge_s for a in attempts),
    }
