"""Algorithm 1 of the paper: perceive, decompose, generate, execute, judge, refine.

``LMPAgent.run(task)`` repeats until the decomposer says ``done``: it perceives the scene (the
policy sees only the camera image and what perception derives from it), asks pi_D for the next
subtask and pi_G for its DMP, anchors the goal at the target object's pose, rolls the DMP out at
a fixed rate, checks it against the safety envelope from the pose the robot reports just before
it would run (a violation goes back to the generator as feedback, nothing moves) and executes
it. The judge's feedback r, if any, is added to both prompts and the robot is restored to its
snapshot from before the subtask, at most ``max_refinements`` times per subtask. When the judge
still objects after the last refinement, Algorithm 1 moves on (Pi <- Pi u phi_i); the record
says so (status "exhausted", not accepted). If the decomposer proposes a different subtask on a
retry, it gets a record of its own. The decomposer-free ablation asks the generator for the
whole sequence of DMPs at once and judges the whole attempt.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from langmp.agent.config import AgentConfig
from langmp.agent.execution import AnchoredPlan, SafetyCheck, describe_execution, rollout_plan
from langmp.agent.recorder import RunRecorder
from langmp.agent.run_folder import AttemptRecord, RunFolder, SubtaskRecord
from langmp.agent.specs import describe_detector
from langmp.constants import GRIPPER
from langmp.dmp import CartesianDMP
from langmp.errors import LangmpError, PlanningError, SafetyViolationError
from langmp.perception import describe_scene, perceive
from langmp.perception.scene import SceneState
from langmp.policy.decomposer import Decomposer, DecompositionRequest
from langmp.policy.generator import GenerationRequest, Generator, MotionPlan, SequenceRequest
from langmp.policy.grounding import render_grounding
from langmp.policy.judge import Judge, JudgeRequest, Verdict
from langmp.policy.subtask import Subtask
from langmp.robot import EndEffectorState, ExecutionResult, Observation, Robot

Progress = Callable[[str], None]


@dataclass(frozen=True)
class Perceived:
    """One look at the world: the observation, the scene, its text and the RGB image."""

    observation: Observation
    scene: SceneState
    description: str
    image: NDArray[np.uint8]


@dataclass(frozen=True)
class RunResult:
    """How the run ended: the subtasks Algorithm 1 moved past (Pi), whether the decomposer said
    done, and why not. ``exhausted`` names those of them the judge never accepted."""

    completed: tuple[Subtask, ...]
    finished: bool
    feedback_rounds: int
    error: str | None = None
    exhausted: tuple[str, ...] = ()


class LMPAgent:
    """Algorithm 1 over any ``Robot``, decomposer, generator and (optional) judge."""

    def __init__(
        self,
        robot: Robot[Any],
        decomposer: Decomposer | None,
        generator: Generator,
        judge: Judge | None = None,
        *,
        config: AgentConfig | None = None,
        dmp: CartesianDMP | None = None,
        safety: SafetyCheck | None = None,
        folder: RunFolder | None = None,
        progress: Progress | None = None,
        plots: bool = True,
        on_restore: Callable[[], None] | None = None,
    ) -> None:
        self.robot = robot
        self.decomposer = decomposer
        self.generator = generator
        self.judge = judge
        self.config = config or AgentConfig()
        self.dmp = dmp or CartesianDMP()
        self.safety = safety
        self.folder = folder
        self.progress = progress
        self.plots = plots
        self.on_restore = on_restore
        self.grounding = render_grounding(self.dmp)
        self.recorder = RunRecorder(
            folder, self.dmp, self.config.rollout_rate_hz, robot.control_rate_hz, plots
        )
        self._looks = 0
        if folder is not None:
            folder.summary.detector = describe_detector(self.config.detector)
        if self.config.use_decomposer and decomposer is None:
            raise PlanningError("a decomposer is needed unless the D/F ablation is on")

    # --- perception ---------------------------------------------------------------------------

    @staticmethod
    def _policy_view(end_effector: EndEffectorState) -> EndEffectorState:
        """The end effector as the policy knows it: the gripper at its last *command*.

        The measured closure of fingers stopped on an object is well below the command; starting
        a DMP from it would open the gripper and drop the object.
        """
        pose = end_effector.pose.copy()
        pose[GRIPPER] = end_effector.gripper_command
        return replace(end_effector, pose=pose)

    def perceive(self, heading: str) -> Perceived:
        observation = self.robot.observe()
        if self.config.camera not in observation.frames:
            raise PlanningError(
                f"camera {self.config.camera!r} not on this robot; cameras: "
                + ", ".join(observation.frames)
            )
        frame = observation.frames[self.config.camera]
        end_effector = self._policy_view(observation.end_effector)
        scene = perceive(frame, end_effector, self.config.detector)
        description = describe_scene(scene)
        self._looks += 1
        if self.folder is not None:
            self.folder.add_scene(f"{self._looks}. {heading}", description)
        return Perceived(observation, scene, description, frame.rgb)

    # --- one DMP ------------------------------------------------------------------------------

    def _say(self, text: str) -> None:
        if self.progress is not None:
            self.progress(text)

    def _prepare(
        self, plan: MotionPlan, scene: SceneState, start: NDArray[np.float64]
    ) -> tuple[AnchoredPlan, str | None]:
        """Roll the plan out from ``start`` (the pose the policy planned from) and check it.

        The check's start is the pose the robot reports now, not the rollout's own first sample:
        if the arm moved since it was perceived, the reference would jump, and that is refused.
        """
        anchored = rollout_plan(plan, scene, start, self.dmp, self.config.rollout_rate_hz)
        problem = None
        if self.safety is not None:
            problem = self.safety(anchored.trajectory, self._start_pose())
        return anchored, problem

    def _execute(self, anchored: AnchoredPlan) -> tuple[ExecutionResult | None, str | None]:
        try:
            result = self.robot.execute(anchored.trajectory)
        except SafetyViolationError as error:
            return None, str(error)
        return result, None

    def _start_pose(self) -> NDArray[np.float64]:
        return self._policy_view(self.robot.end_effector_state()).pose

    @property
    def _judged(self) -> bool:
        return self.judge is not None and self.config.use_judge

    def _judge(
        self, task: str, label: str, before: Perceived, execution: str
    ) -> tuple[Verdict, Perceived]:
        if self.judge is None or not self.config.use_judge:
            return Verdict(True), before  # judge-free: nothing looks at the result
        after = self.perceive(f"after {label}")
        verdict = self.judge.judge(
            JudgeRequest(
                task=task,
                subtask=label,
                before_description=before.description,
                after_description=after.description,
                before_image=before.image,
                after_image=after.image,
                execution=execution,
            )
        )
        return verdict, after

    # --- Algorithm 1 --------------------------------------------------------------------------

    def run(self, task: str) -> RunResult:
        """Run the task to ``done`` (or to an error, which is recorded, not raised)."""
        try:
            if self.config.use_decomposer:
                return self._run_decomposed(task)
            return self._run_sequence(task)
        except LangmpError as error:
            self._say(f"[error] {error}")
            if self.folder is not None:
                self.folder.summary.error = str(error)
                self.folder.write_summary()
            return RunResult((), False, 0, str(error))
        except BaseException as error:  # a bug or an interrupt: say so in the record, re-raise
            self.recorder.crashed(error)
            raise

    def _run_decomposed(self, task: str) -> RunResult:
        assert self.decomposer is not None
        completed: list[Subtask] = []
        exhausted: list[str] = []
        feedback: list[str] = []
        rounds = 0
        retries = 0
        records: list[SubtaskRecord] = self.folder.summary.subtasks if self.folder else []
        record: SubtaskRecord | None = None
        while True:
            before = self.perceive(
                f"before subtask {len(completed) + 1}" + (f", retry {retries}" if retries else "")
            )
            started = time.monotonic()
            request = DecompositionRequest(
                task,
                before.scene,
                before.description,
                tuple(completed),
                before.image,
                tuple(feedback),
            )
            subtask = self.decomposer.next_subtask(request)
            self.recorder.decomposer(self.decomposer.name, request, subtask)
            if subtask.done:
                if record is not None and record.status == "pending":
                    record.settle("replaced")  # a retry's decomposer said done instead
                self._say("[done] the decomposer says the task is done")
                self._finish(True, rounds)
                return RunResult(tuple(completed), True, rounds, exhausted=tuple(exhausted))
            if len(completed) >= self.config.max_subtasks:
                raise PlanningError(
                    f"more than max_subtasks={self.config.max_subtasks} subtasks; stopping"
                )
            if record is None or retries == 0 or subtask.text != record.subtask:
                if record is not None and retries:
                    record.settle("replaced")
                    self._say(f"  [decomposer] {record.subtask} replaced by {subtask.text}")
                record = SubtaskRecord(subtask.text, subtask.reason)
                records.append(record)
                self._update(rounds)
            self._say(
                f"[subtask {len(completed) + 1}] {subtask.text}"
                + (f"  (retry {retries}/{self.config.max_refinements})" if retries else "")
            )
            snapshot = self.robot.snapshot()
            plan = self.generator.generate(
                GenerationRequest(
                    subtask,
                    task,
                    before.scene,
                    before.description,
                    self.grounding,
                    before.image,
                    tuple(feedback),
                    tuple(completed),
                )
            )
            self.recorder.generator(
                self.generator.name, subtask.text, retries, (plan,), len(feedback)
            )
            attempt = AttemptRecord(
                attempt=retries,
                subtask=subtask.text,
                goal_object=plan.goal_object,
                dz_m=plan.dz_m,
                dyaw_rad=plan.dyaw_rad,
                duration_s=plan.duration_s,
                reason=plan.reason,
            )
            record.attempts.append(attempt)
            start = before.scene.end_effector.pose
            anchored, problem = self._prepare(plan, before.scene, start)
            attempt.goal = [float(v) for v in anchored.parameters.goal]
            attempt.planning_s = time.monotonic() - started
            stem = self.recorder.planned(len(records), attempt, subtask.text, anchored, start)
            refinement: str | None
            result: ExecutionResult | None = None
            if problem is None:
                t0 = time.monotonic()
                result, problem = self._execute(anchored)
                attempt.execution_s = time.monotonic() - t0
            attempt.safety = problem
            if result is not None:
                attempt.executed = True
                attempt.execution = describe_execution(result)
            self.recorder.outcome(
                stem, len(records), attempt, subtask.text, anchored, result, problem
            )
            if problem is not None:
                refinement = (
                    "The last motion was refused before it ran because it leaves the safety "
                    f"envelope: {problem}. Change the weights or offsets to stay inside."
                )
                self._say(f"  [safety] {problem.splitlines()[0]}")
                after_ok = False
            else:
                t0 = time.monotonic()
                verdict, _ = self._judge(task, subtask.text, before, attempt.execution)
                attempt.judge_s = time.monotonic() - t0
                if self._judged:
                    assert self.judge is not None
                    self.recorder.judge(self.judge.name, subtask.text, retries, verdict)
                    refinement = verdict.refinement
                    attempt.verdict = "accepted" if refinement is None else "refine"
                else:
                    refinement = None
                    attempt.verdict = "not judged"
                attempt.feedback = refinement
                after_ok = True
            if refinement is not None and retries < self.config.max_refinements:
                feedback.append(refinement)
                retries += 1
                rounds += 1
                self._say(f"  [feedback] {refinement}; restoring the scene")
                self._restore(snapshot)
                self._update(rounds)
                continue
            if not after_ok:
                record.settle("unsafe")
                raise PlanningError(
                    f"{subtask.text}: still unsafe after {retries} refinements: "
                    + (attempt.safety or "").splitlines()[0]
                )
            if refinement is not None:
                # Algorithm 1 moves on after the last refinement; the feedback stays unresolved.
                record.settle("exhausted")
                exhausted.append(subtask.text)
                if self.folder is not None:
                    self.folder.summary.exhausted.append(subtask.text)
                self._say(
                    f"  [exhausted] {subtask.text}: the judge still gives feedback after "
                    f"{retries} refinements; moving on without its acceptance"
                )
            else:
                record.settle("accepted" if self._judged else "unjudged")
            completed.append(subtask)
            feedback = []
            retries = 0
            self._update(rounds)

    def _run_sequence(self, task: str) -> RunResult:
        """D/F: the generator plans every DMP of the task from the first look at the scene."""
        feedback: list[str] = []
        records: list[SubtaskRecord] = self.folder.summary.subtasks if self.folder else []
        rounds = 0
        for retries in range(self.config.max_refinements + 1):
            before = self.perceive("before the task" + (f", retry {retries}" if retries else ""))
            snapshot = self.robot.snapshot()
            self._say(
                "[sequence] planning the whole task" + (f" (retry {retries})" if retries else "")
            )
            plans = self.generator.generate_sequence(
                SequenceRequest(
                    task,
                    before.scene,
                    before.description,
                    self.grounding,
                    before.image,
                    tuple(feedback),
                )
            )
            record = SubtaskRecord(f"{task} (decomposer-free, {len(plans)} DMPs)")
            records.append(record)
            self.recorder.generator(
                self.generator.name, record.subtask, retries, plans, len(feedback)
            )
            self._update(rounds)
            problem: str | None = None
            executions = []
            for index, plan in enumerate(plans):
                start = before.scene.end_effector.pose if index == 0 else self._start_pose()
                anchored, problem = self._prepare(plan, before.scene, start)
                attempt = AttemptRecord(
                    attempt=retries,
                    subtask=plan.label or f"DMP {index + 1}",
                    goal_object=plan.goal_object,
                    goal=[float(v) for v in anchored.parameters.goal],
                    dz_m=plan.dz_m,
                    dyaw_rad=plan.dyaw_rad,
                    duration_s=plan.duration_s,
                    reason=plan.reason,
                )
                record.attempts.append(attempt)
                label = f"{index + 1}-{plan.label}"
                stem = self.recorder.planned(len(records), attempt, label, anchored, start)
                self._say(f"  [DMP {index + 1}/{len(plans)}] {plan.label}")
                result = None
                if problem is None:
                    result, problem = self._execute(anchored)
                attempt.safety = problem
                if result is not None:
                    attempt.executed = True
                    attempt.execution = describe_execution(result)
                self.recorder.outcome(stem, len(records), attempt, label, anchored, result, problem)
                if problem is not None:
                    break
                executions.append(attempt.execution)
            refinement: str | None = None
            if problem is not None:
                refinement = (
                    "A motion of the sequence was refused because it leaves the safety envelope: "
                    f"{problem}"
                )
            elif self._judged:
                assert self.judge is not None
                verdict, _ = self._judge(
                    task, f"the whole task: {task}", before, " | ".join(executions)
                )
                self.recorder.judge(self.judge.name, record.subtask, retries, verdict)
                refinement = verdict.refinement
            if problem is None:  # the verdict is on the whole sequence, so on each of its DMPs
                judged = "accepted" if refinement is None else "refine"
                for attempt in record.attempts:
                    attempt.verdict = judged if self._judged else "not judged"
                    attempt.feedback = refinement
            if refinement is None:
                record.settle("accepted" if self._judged else "unjudged")
                self._finish(True, rounds)
                return RunResult((), True, rounds)
            if retries == self.config.max_refinements:
                if problem is not None:
                    record.settle("unsafe")
                    raise PlanningError(f"sequence still unsafe after {retries} refinements")
                record.settle("exhausted")
                if self.folder is not None:
                    self.folder.summary.exhausted.append(record.subtask)
                self._say(
                    f"  [exhausted] the judge still gives feedback after {retries} refinements; "
                    "stopping without its acceptance"
                )
                self._finish(True, rounds)
                return RunResult((), True, rounds, exhausted=(record.subtask,))
            record.settle("replaced")
            feedback.append(refinement)
            rounds = retries + 1
            self._say(f"  [feedback] {refinement}; restoring the scene")
            self._restore(snapshot)
            self._update(rounds)
        raise AssertionError("unreachable")

    def _restore(self, snapshot: Any) -> None:
        """Back to the start of the subtask, as in Algorithm 1's reset(phi_i)."""
        self.robot.restore(snapshot)
        if self.on_restore is not None:
            self.on_restore()

    def _update(self, rounds: int) -> None:
        if self.folder is not None:
            self.folder.summary.feedback_rounds = rounds
            self.folder.write_summary()

    def _finish(self, finished: bool, rounds: int) -> None:
        if self.folder is not None:
            self.folder.summary.finished = finished
            self.folder.summary.feedback_rounds = rounds
            self.folder.write_summary()
