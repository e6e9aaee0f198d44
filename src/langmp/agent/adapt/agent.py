"""LMP-Adapt: Algorithm 1 whose motions adapt while they run (the paper's "Reactive
Adaptation").

``AdaptiveLMPAgent`` is ``LMPAgent`` with one step changed: each motion runs through an
``AdaptiveMotion`` (``langmp.agent.adapt.executor``), which follows the subtask's target and,
with re-generation on, asks the same generator again with the newest look while the arm moves.
The re-generation request is the subtask's own request with the new scene, image and a line on
the motion so far; its start stays the subtask's start, since the weights shape the whole
motion and the new ones continue it from the current phase.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from langmp.agent.adapt.executor import AdaptiveMotion
from langmp.agent.adapt.records import AdaptSummary, MotionAdaptation
from langmp.agent.adapt.settings import AdaptSettings
from langmp.agent.execution import CheckedExecution, execute_checked
from langmp.agent.loop import LMPAgent, observe_scene
from langmp.perception import describe_scene
from langmp.perception.scene import SceneState
from langmp.perception.tracker import without_vanished
from langmp.policy.anchored import AnchoredPlan
from langmp.policy.generator import GenerationRequest, Generator, MotionPlan, SequenceRequest
from langmp.policy.motion_evidence import KEY_FRAMES_PER_MOTION


class _RememberingGenerator:
    """The run's generator, remembering the last request (the template of re-generation)."""

    def __init__(self, inner: Generator) -> None:
        self.inner = inner
        self.last: GenerationRequest | None = None

    @property
    def name(self) -> str:
        return self.inner.name

    def generate(self, request: GenerationRequest) -> MotionPlan:
        self.last = request
        return self.inner.generate(request)

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        self.last = None  # D/F: no subtask to re-generate; the goal is still tracked
        return self.inner.generate_sequence(request)


def regeneration_request(
    template: GenerationRequest,
    scene: SceneState,
    image: NDArray[np.uint8],
    phase: float,
    duration_s: float,
) -> GenerationRequest:
    """The subtask's request again with the newest look: the objects as seen now (what the arm
    holds as it was at the start), the start as it was, and the motion so far in words."""
    start = template.scene
    held = start.held_object
    objects = tuple(
        start.get(o.name) if held is not None and o.name == held and held in start.names else o
        for o in scene.objects
    )
    now = replace(scene, objects=objects, end_effector=start.end_effector, held_object=held,
                  grasp=start.grasp)  # fmt: skip
    progress = (
        f"\n\nThe arm is executing this subtask's DMP: it is at phase {phase:.2f} of its "
        f"duration ({phase * duration_s:.1f} of {duration_s:.1f} s), and the scene above is the "
        "newest look. Keep the goal; new weights replace the rest of the motion from where the "
        "arm is now."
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
        if self.folder is not None:
            self.folder.summary.adapt = self.adapt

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

        def look(last: SceneState | None) -> tuple[SceneState, float]:
            perceived = observe_scene(self.robot, self.config, self.perception, last)
            self._latest_image = perceived.image
            frame = perceived.observation.frames[self.config.camera]
            scene, gone = without_vanished(perceived.scene, frame)
            if gone:
                self._record("adapt.vanished", objects=list(gone),
                             sim_s=round(perceived.observation.time_s, 4))  # fmt: skip
            self._scene = scene  # the newest look, which the next one merges into
            return scene, perceived.observation.time_s

        regenerate = None
        if self.settings.regenerate and template is not None:
            generator = self._remembering.inner
            duration = anchored.parameters.duration_s

            def regenerate(scene: SceneState, phase: float) -> Callable[[], MotionPlan]:
                request = regeneration_request(template, scene, self._latest_image, phase, duration)
                return lambda: generator.generate(request)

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
