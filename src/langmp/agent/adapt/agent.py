"""LMP-Adapt: Algorithm 1 whose motions adapt while they run (the paper's "Reactive
Adaptation").

``AdaptiveLMPAgent`` is ``LMPAgent`` with one step changed: each motion runs through an
``AdaptiveMotion`` (``langmp.agent.adapt.executor``), which follows the subtask's target, lifts
the motion over an obstacle the plan did not know and, with re-generation on, asks the same
generator again with the newest look while the arm moves. The re-generation request is the
subtask's own request (in D/F, the task's) with the new scene, image and a line on the motion
so far; its start stays the subtask's start, since a plan shapes the whole motion: the executor
resumes the new one where it comes nearest the arm. In real time, on a robot that can capture
its looks, they are rendered and perceived in a process of their own
(``langmp.agent.adapt.looks``), started with the agent and ended with its run.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from langmp.agent.adapt.executor import AdaptiveMotion
from langmp.agent.adapt.looks import Look, LooksUnavailableError, ProcessLooks
from langmp.agent.adapt.records import AdaptSummary, MotionAdaptation
from langmp.agent.adapt.settings import AdaptSettings, LatencyMode
from langmp.agent.execution import CheckedExecution, execute_checked
from langmp.agent.loop import History, LMPAgent, RunResult, observe_scene
from langmp.errors import PlanningError
from langmp.perception import describe_scene
from langmp.perception.scene import SceneState
from langmp.perception.tracker import without_vanished
from langmp.policy.anchored import AnchoredPlan
from langmp.policy.calls import ADAPTING
from langmp.policy.generator import GenerationRequest, Generator, MotionPlan, SequenceRequest
from langmp.policy.motion_evidence import KEY_FRAMES_PER_MOTION
from langmp.robot import CapturingRobot


class _RememberingGenerator:
    """The run's generator, remembering the last request (the template of re-generation): a
    subtask's, or in D/F the whole task's with the sequence it got and which DMP of it runs."""

    def __init__(self, inner: Generator) -> None:
        self.inner = inner
        self.last: GenerationRequest | None = None
        self.sequence: SequenceRequest | None = None
        self.plans: tuple[MotionPlan, ...] = ()
        """The sequence as last re-generated (a DMP not started yet runs its newest version)."""
        self.running = -1
        """Which DMP of the sequence runs (counted by the agent)."""

    @property
    def name(self) -> str:
        return self.inner.name

    def generate(self, request: GenerationRequest) -> MotionPlan:
        self.last = request
        return self.inner.generate(request)

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        self.last = None
        self.sequence, self.running = request, -1
        self.plans = self.inner.generate_sequence(request)
        return self.plans


def newest_look(start: SceneState, scene: SceneState) -> SceneState:
    """The objects as seen now, the arm as at the start, and what it holds now or held then as
    it was at the start: a re-generation plans the same motion from the same start in the scene
    as it has become (an object the arm carries has not moved by itself)."""
    carried = {start.held_object, scene.held_object} - {None}
    objects = tuple(
        start.get(o.name) if o.name in carried and o.name in start.names else o
        for o in scene.objects
    )
    return replace(scene, objects=objects, end_effector=start.end_effector,
                   held_object=start.held_object, grasp=start.grasp)  # fmt: skip


def regeneration_request(
    template: GenerationRequest,
    scene: SceneState,
    image: NDArray[np.uint8],
    phase: float,
    duration_s: float,
) -> GenerationRequest:
    """The subtask's request again with the newest look: the objects as seen now (what the arm
    holds as it was at the start), the start as it was, and the motion so far in words."""
    now = newest_look(template.scene, scene)
    progress = (
        f"\n\nThe arm is executing this subtask's DMP: it is at phase {phase:.2f} of its "
        f"duration ({phase * duration_s:.1f} of {duration_s:.1f} s), and the scene above is the "
        "newest look. Keep the goal; new weights replace the rest of the motion from where the "
        "arm is now."
    )
    return replace(template, scene=now, description=describe_scene(now) + progress, image=image)


def _involved(template: GenerationRequest | None) -> tuple[str, ...]:
    """The objects the subtask acts on (never obstacles to the reactive layer)."""
    if template is None:
        return ()
    subtask = template.subtask
    return tuple(n for n in (subtask.object, subtask.target) if n is not None)


def sequence_regeneration_request(
    template: SequenceRequest,
    scene: SceneState,
    image: NDArray[np.uint8],
    index: int,
    count: int,
    phase: float,
    duration_s: float,
) -> SequenceRequest:
    """D/F: the task's request again with the newest look (the arm as it was when the sequence
    was planned, as ``regeneration_request``), and where the sequence is in words."""
    now = newest_look(template.scene, scene)
    progress = (
        f"\n\nThe arm is executing DMP {index + 1} of the {count} of this sequence: it is at "
        f"phase {phase:.2f} of that DMP's duration ({phase * duration_s:.1f} of "
        f"{duration_s:.1f} s), the ones before it are done, and the scene above is the newest "
        f"look. Give the whole sequence again, {count} DMPs from the same start: DMP "
        f"{index + 1} replaces the rest of the running motion from where the arm is now, and "
        "the later ones run as you give them."
    )
    return replace(template, scene=now, description=describe_scene(now) + progress, image=image)


class AdaptiveLMPAgent(LMPAgent):
    """Algorithm 1 with adaptive motions; its record is ``folder.summary.adapt``."""

    def __init__(self, *args: Any, settings: AdaptSettings, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.settings = settings
        self._remembering = _RememberingGenerator(self.generator)
        self.generator = self._remembering
        self.adapt = AdaptSummary(
            settings.describe(),
            settings.mode.value,
            settings.model_latency_s,
            settings.tracking_rate_hz,
        )
        self._latest_image: NDArray[np.uint8] = np.zeros((1, 1, 3), dtype=np.uint8)
        self._look_process = self._start_looks()
        self._replanned: dict[int, tuple[MotionPlan, ...]] = {}
        """D/F: each re-generated sequence by its running DMP's plan, until a motion ends."""
        if self.folder is not None:
            self.folder.summary.adapt = self.adapt

    def _start_looks(self) -> ProcessLooks | None:
        """Real time on a robot that can capture: the look process, started now so it is warm
        by the first motion (else, or if it cannot start, looks are taken inline)."""
        if self.settings.mode is not LatencyMode.REAL_TIME or not isinstance(
            self.robot, CapturingRobot
        ):
            return None
        try:
            return ProcessLooks(self.robot, self.config, self.perception)
        except LooksUnavailableError as error:
            self._record("adapt.look", error=str(error), then="looks taken inline")
            return None

    def run(self, task: str, history: History | None = None) -> RunResult:
        try:
            return super().run(task, history)
        finally:
            if self._look_process is not None:
                self._look_process.close()

    def _sequence_plans(self, plans: tuple[MotionPlan, ...]) -> Iterator[MotionPlan]:
        """D/F: a DMP not started yet runs as the last applied re-generation gave it."""
        for index in range(len(plans)):
            latest = self._remembering.plans
            yield latest[index] if len(latest) == len(plans) else plans[index]

    def _record(self, event: str, **fields: Any) -> None:
        if self.folder is not None:
            self.folder.record(event, **fields)

    def _execute(self, anchored: AnchoredPlan, frames: list[NDArray[np.uint8]]) -> CheckedExecution:
        start = self._start_pose()
        scene = self._scene
        assert scene is not None  # a motion is always planned from a look
        template = self._remembering.last
        motion = MotionAdaptation(anchored.plan.label or "motion", started_s=0.0)
        self.adapt.motions.append(motion)

        def took(look: Look) -> tuple[SceneState, float]:
            self._latest_image = look.image
            if look.gone:
                self._record("adapt.vanished", objects=list(look.gone),
                             sim_s=round(look.time_s, 4))  # fmt: skip
            self._scene = look.scene  # the newest look, which the next one merges into
            return look.scene, look.time_s

        def look(last: SceneState | None) -> tuple[SceneState, float]:
            perceived = observe_scene(self.robot, self.config, self.perception, last)
            frame = perceived.observation.frames[self.config.camera]
            scene, gone = without_vanished(perceived.scene, frame)
            return took(Look(scene, gone, perceived.image, perceived.observation.time_s))

        remembering = self._remembering
        regenerate = None
        generator = remembering.inner
        duration = anchored.parameters.duration_s
        sequence = remembering.sequence if template is None else None
        if sequence is not None:
            remembering.running += 1
        if self.settings.regenerate and sequence is not None:
            index, count = remembering.running, len(remembering.plans)

            def regenerate_sequence(scene: SceneState, phase: float) -> Callable[[], MotionPlan]:
                request = sequence_regeneration_request(
                    sequence, scene, self._latest_image, index, count, phase, duration
                )

                def call() -> MotionPlan:
                    ADAPTING.set(True)
                    plans = generator.generate_sequence(request)
                    if len(plans) != count:
                        raise PlanningError(
                            f"the re-generated sequence has {len(plans)} DMPs, the running one "
                            f"{count}: kept the running one"
                        )
                    self._replanned[id(plans[index])] = plans
                    return plans[index]

                return call

            regenerate = regenerate_sequence
        if self.settings.regenerate and template is not None:

            def regenerate(scene: SceneState, phase: float) -> Callable[[], MotionPlan]:
                request = regeneration_request(template, scene, self._latest_image, phase, duration)

                def call() -> MotionPlan:
                    ADAPTING.set(True)  # the request's own thread: its calls are re-generations
                    return generator.generate(request)

                return call

        adaptive = AdaptiveMotion(
            self.robot,
            anchored,
            anchored.trajectory.positions[0],
            scene,
            dmp=self.dmp,
            rollout_rate_hz=self.config.rollout_rate_hz,
            settle_tolerance=self.config.settle_tolerance,
            settings=self.settings,
            look=look,
            regenerate=regenerate,
            record=self._record,
            motion=motion,
            involved=_involved(template),
            predicted=()
            if template is None or template.subtask.target is None
            else (template.subtask.target,),
            announce=lambda line: self._say(f"  [{line}]"),
            process_looks=None if self._look_process is None else (self._look_process, took),
        )
        listening = self.judge is not None
        if listening:
            span_s = float(anchored.trajectory.times_s[-1] - anchored.trajectory.times_s[0])
            every_s = span_s / (KEY_FRAMES_PER_MOTION + 1)
            self.robot.add_frame_listener(frames.append, camera=self.config.camera, every_s=every_s)
        try:
            run = execute_checked(self.robot, anchored.trajectory, start, on_step=adaptive.on_step)
        finally:
            if listening:
                self.robot.remove_frame_listener(frames.append)
        ticks = len(run.result.measured_poses) if run.result is not None else 0
        adaptive.finish(ticks)
        replanned = self._replanned.get(id(adaptive.plan))
        if replanned is not None:  # the later DMPs as the applied reply gave them
            remembering.plans = replanned
        self._replanned.clear()
        self.adapt.tally()
        self._save_reference(adaptive)
        return run

    def _save_reference(self, adaptive: AdaptiveMotion) -> None:
        """The stitched reference and both weight sets, beside the attempt's own records."""
        if self.folder is None:
            return
        reference = adaptive.executed_reference()
        path = self.folder.root / f"adapt-{len(self.adapt.motions):02d}.npz"
        np.savez_compressed(
            path,
            times_s=reference.times_s,
            positions=reference.positions,
            original_weights=adaptive.original.weights,
            adapted_weights=adaptive.running.weights,
            final_goal=adaptive.running.goal,
        )
        self.folder.write_summary()
