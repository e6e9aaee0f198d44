"""The agent's side of the run record: every decision and every attempt, written as it happens.

``RunRecorder`` turns what Algorithm 1 does into run-folder writes: each look at the scene
(``scenes.md`` and ``scene.json``), one transcript line per
decomposer, generator and judge decision (``decision`` events, whoever made it: a model, the
rule-based planner or a person), one per safety refusal (``safety``) and one per executed DMP
(``execution``); per attempt the DMP's parameters (JSON) before it runs and its trajectories
(``.npz``) and plot right after; ``summary.json`` after each of these. Without a run folder every
method does nothing, so the loop never asks whether it is recording.
"""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from langmp.agent.execution import describe_execution
from langmp.agent.records import attempt_parameters
from langmp.agent.run_folder import AttemptRecord, RunFolder
from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.errors import InvalidInputError
from langmp.perception.scene import SceneState
from langmp.policy.anchored import AnchoredPlan
from langmp.policy.decomposer import DecompositionRequest
from langmp.policy.generator import MotionPlan
from langmp.policy.judge import Verdict
from langmp.policy.motion_evidence import MotionEvidence
from langmp.policy.subtask import Subtask
from langmp.robot import ExecutionResult


def _plan_fields(plan: MotionPlan) -> dict[str, object]:
    return {
        "label": plan.label,
        "goal_object": plan.goal_object,
        "dz_m": plan.dz_m,
        "dyaw_rad": plan.dyaw_rad,
        "duration_s": plan.duration_s,
        "reason": plan.reason,
        "weights": {
            dof: [float(w) for w in row]
            for dof, row in zip(CARTESIAN_DOFS, plan.weights, strict=True)
        },
    }


@dataclass
class RunRecorder:
    """Writes the agent's decisions and attempts into ``folder`` (a no-op when it is None)."""

    folder: RunFolder | None
    dmp: CartesianDMP
    rollout_rate_hz: float
    control_rate_hz: float
    plots: bool = True
    settle_tolerance: tuple[float, float, float, float, float] | None = None
    _judged: int = field(default=0, init=False)

    # --- looks --------------------------------------------------------------------------------

    def look(self, heading: str, scene: SceneState, description: str) -> None:
        """One look at the scene: its description and its objects."""
        if self.folder is not None:
            self.folder.add_scene(heading, scene, description)

    # --- decisions ----------------------------------------------------------------------------

    def decomposer(self, source: str, request: DecompositionRequest, subtask: Subtask) -> None:
        if self.folder is None:
            return
        self.folder.record(
            "decision",
            role="decomposer",
            source=source,
            task=request.task,
            completed=[s.text for s in request.completed],
            feedback=list(request.feedback),
            subtask=subtask.text,
            done=subtask.done,
            reason=subtask.reason,
            **({"earlier": [s.text for s in request.earlier]} if request.earlier else {}),
            **(
                {"exhausted": [e.subtask.text for e in request.exhausted]}
                if request.exhausted
                else {}
            ),
        )
        self.folder.write_summary()

    def generator(
        self, source: str, subtask: str, attempt: int, plans: Sequence[MotionPlan], feedback: int
    ) -> None:
        if self.folder is None:
            return
        self.folder.record(
            "decision",
            role="generator",
            source=source,
            subtask=subtask,
            attempt=attempt,
            feedback_rounds=feedback,
            plans=[_plan_fields(p) for p in plans],
        )

    def judge(
        self,
        source: str,
        subtask: str,
        attempt: int,
        verdict: Verdict,
        motion: MotionEvidence | None = None,
    ) -> None:
        """The verdict, with the images of the motion the judge saw (``RUN/motion/``)."""
        if self.folder is None:
            return
        images: list[str] = []
        if motion is not None:
            self._judged += 1
            stem = self.folder.attempt_stem(self._judged, attempt, subtask)
            images = self.folder.save_motion(stem, motion)
        self.folder.record(
            "decision",
            role="judge",
            source=source,
            subtask=subtask,
            attempt=attempt,
            success=verdict.success,
            feedback=verdict.refinement,
            reasoning=verdict.reasoning,
            motion_images=images,
        )
        self.folder.write_summary()

    # --- attempts -----------------------------------------------------------------------------

    def planned(
        self,
        index: int,
        record: AttemptRecord,
        label: str,
        anchored: AnchoredPlan,
        start_pose: NDArray[np.float64],
    ) -> str:
        """Save the anchored DMP before it runs; return the attempt's file stem."""
        if self.folder is None:
            return ""
        stem = self.folder.attempt_stem(index, record.attempt, label)
        plan = anchored.plan
        record.parameters = self.folder.save_parameters(
            stem,
            attempt_parameters(
                subtask=record.subtask,
                attempt=record.attempt,
                label=plan.label,
                goal_object=plan.goal_object,
                reason=plan.reason,
                parameters=anchored.parameters,
                dz_m=plan.dz_m,
                dyaw_rad=plan.dyaw_rad,
                start_pose=start_pose,
                dmp=self.dmp,
                rollout_rate_hz=self.rollout_rate_hz,
                settle_tolerance=self.settle_tolerance,
                orientation=anchored.orientation,
                goal_rotation_rad=(
                    None if plan.orientation is None else plan.orientation.goal_rotation_rad
                ),
                start_wxyz=anchored.start_orientation,
            ),
        )
        self.folder.write_summary()
        return stem

    def outcome(
        self,
        stem: str,
        index: int,
        record: AttemptRecord,
        label: str,
        anchored: AnchoredPlan,
        result: ExecutionResult | None,
        problem: str | None,
    ) -> None:
        """Save what ran (or that it was refused): trajectories, plot, a transcript line."""
        if self.folder is None:
            return
        record.trajectory = self.folder.save_trajectories(
            stem, anchored.trajectory, result, self.control_rate_hz
        )
        if self.plots:
            path = self.folder.plot_attempt(
                index,
                record.attempt,
                label,
                anchored.trajectory,
                result,
                self.dmp,
                anchored.parameters.duration_s,
                self.control_rate_hz,
            )
            record.plot = str(path.relative_to(self.folder.root))
        files = {"parameters": record.parameters, "trajectory": record.trajectory}
        if problem is not None:
            self.folder.record(
                "safety", subtask=record.subtask, attempt=record.attempt, problem=problem, **files
            )
        if result is not None:
            self.folder.record(
                "execution",
                subtask=record.subtask,
                attempt=record.attempt,
                label=label,
                completed=result.completed,
                description=describe_execution(result),
                **files,
            )
        self.folder.write_summary()

    def crashed(self, error: BaseException) -> None:
        """Note an unexpected exception in the summary and transcript (the caller re-raises)."""
        if self.folder is None:
            return
        text = f"crashed: {type(error).__name__}: {error}"
        self.folder.summary.error = text
        with contextlib.suppress(InvalidInputError):  # the transcript was already closed
            self.folder.record("crash", error=text)
        self.folder.write_summary()
