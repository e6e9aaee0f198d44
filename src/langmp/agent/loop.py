"""Algorithm 1 of the paper: perceive, decompose, generate, execute, judge, refine.

``LMPAgent.run(task)`` repeats until the decomposer says ``done``. For each subtask slot it
perceives the scene (the policy sees only the camera image and what perception derives from
it), asks pi_D for the next subtask and pi_G for its DMP, and runs one *attempt*: anchor the goal
at the target object's pose, roll the DMP out at a fixed rate, check it against the robot's own
safety envelope from the pose the robot reports just before it would run, and execute it. A
refusal, or a motion the robot's watchdog aborted, is unsafe: it goes back to the generator as
feedback. Otherwise the judge's feedback r, if any, is added to both prompts and the robot is
restored to its snapshot from before the subtask, at most ``max_refinements`` times per slot.
When the judge still objects after the last refinement, Algorithm 1 moves on
(Pi <- Pi u phi_i), but the subtask is *exhausted*, not completed: the record says so, and the
decomposer and the generator are shown it as exhausted with the judge's last feedback. Feedback
is only ever shown with the subtask of the slot it was given in. If the decomposer proposes a
different subtask on a retry, it gets a record of its own, and no feedback on the one it
replaced. ``RunBounds`` makes every run end (``AgentConfig``'s bounds). The decomposer-free
ablation (D/F) asks the generator for the whole sequence of DMPs at once and judges the whole
attempt; both modes share the same attempt step. With a judge, each motion also leaves key
frames from during it and its path traced over the scene, which the judge sees.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from langmp.agent.bounds import RunBounds
from langmp.agent.config import AgentConfig
from langmp.agent.execution import CheckedExecution, describe_execution, execute_checked
from langmp.agent.perceived import Perceived, observe_scene
from langmp.agent.progress import Progress, ProgressKind, ProgressLine
from langmp.agent.recorder import RunRecorder
from langmp.agent.run_folder import AttemptRecord, RunFolder, SubtaskRecord, SubtaskStatus
from langmp.arrays import FloatArray
from langmp.dmp import CartesianDMP
from langmp.errors import LangmpError, PlanningError, RunBoundError
from langmp.perception.detector_name import describe_detector
from langmp.perception.scene import SceneState
from langmp.policy.anchored import AnchoredPlan, rollout_plan
from langmp.policy.decomposer import Decomposer, DecompositionRequest, ExhaustedSubtask
from langmp.policy.generator import GenerationRequest, Generator, MotionPlan, SequenceRequest
from langmp.policy.grounding import render_grounding
from langmp.policy.judge import Judge, JudgeRequest, JudgeVerdict
from langmp.policy.motion_evidence import (
    KEY_FRAMES_PER_MOTION,
    MAX_KEY_FRAMES,
    MotionEvidence,
    draw_path_trace,
    pick_evenly,
)
from langmp.policy.subtask import Subtask
from langmp.robot import ExecutionResult, Robot


@dataclass(frozen=True)
class RunResult:
    """How the run ended: the subtasks completed (accepted, or unjudged in J/F), whether the
    decomposer said done, and why not. ``exhausted`` names the subtasks Algorithm 1 moved past
    that the judge never accepted. On an error, ``completed`` still holds the subtasks finished
    before it; ``stopped_by`` names the ``AgentConfig`` bound that stopped the run, if one did."""

    completed: tuple[Subtask, ...]
    finished: bool
    feedback_rounds: int
    error: str | None = None
    exhausted: tuple[str, ...] = ()
    stopped_by: str | None = None


@dataclass(frozen=True)
class AttemptOutcome:
    """One DMP from plan to robot. ``unsafe`` is the full report of a refusal or an abort (for
    the record), ``feedback`` what the generator can change about it (for the prompt)."""

    anchored: AnchoredPlan
    result: ExecutionResult | None
    unsafe: str | None = None
    feedback: str | None = None
    key_frames: tuple[NDArray[np.uint8], ...] = field(default=(), repr=False)
    """Camera frames taken during the motion, for the judge (none without a judge)."""
    scene: SceneState | None = None

    @property
    def execution(self) -> str:
        return describe_execution(self.result, self.scene) if self.result is not None else ""


@dataclass(frozen=True)
class History:
    """What a run leaves the next one in the same scene (the tasks of a chain): the subtasks
    completed in the earlier tasks, in order, which the decomposer is told, and the last look,
    into which the next task's first look is merged (what the hand holds or hides)."""

    subtasks: tuple[Subtask, ...] = ()
    scene: SceneState | None = None


@dataclass
class _Run:
    """Algorithm 1's running state: the subtasks completed, those the judge left unresolved
    (together Pi), the rounds, and the bounds' counts."""

    completed: list[Subtask] = field(default_factory=list)
    exhausted: list[ExhaustedSubtask] = field(default_factory=list)
    exhausted_names: list[str] = field(default_factory=list)
    """Every exhausted record's subtask, the D/F sequence's too."""
    rounds: int = 0
    bounds: RunBounds = field(default_factory=lambda: RunBounds(AgentConfig()))

    @property
    def slots(self) -> int:
        """The subtask slots ended so far (completed or exhausted)."""
        return len(self.completed) + len(self.exhausted)

    def result(
        self, finished: bool, error: str | None = None, stopped_by: str | None = None
    ) -> RunResult:
        return RunResult(
            tuple(self.completed),
            finished,
            self.rounds,
            error,
            tuple(self.exhausted_names),
            stopped_by,
        )


class LMPAgent:
    """Algorithm 1 over any ``Robot``, decomposer, generator and (optional) judge.

    Without a judge the run is judge-free (J/F); without a decomposer it is decomposer-free
    (D/F): the generator plans the whole task as one sequence of DMPs. The safety check is the
    robot's own envelope (``robot.description.envelope``), so the agent refuses what the robot
    would, before anything moves. Perception uses the robot's table height and
    fingertip reach.
    """

    def __init__(
        self,
        robot: Robot[Any],
        decomposer: Decomposer | None,
        generator: Generator,
        judge: Judge | None = None,
        *,
        config: AgentConfig | None = None,
        dmp: CartesianDMP | None = None,
        folder: RunFolder | None = None,
        progress: Progress | None = None,
        plots: bool = True,
        on_restore: Callable[[], None] | None = None,
        on_subtask_done: Callable[[int], None] | None = None,
    ) -> None:
        self.config = config or AgentConfig()
        self.robot = robot
        self.description = robot.description
        self.perception = replace(
            self.config.perception,
            table_height_m=self.description.table_height_m,
            fingertips_below_tool_m=self.description.tool.finger_below_tcp_m,
        )
        self.decomposer = decomposer
        self.generator = generator
        self.judge = judge
        self.dmp = dmp or CartesianDMP()
        self.folder = folder
        self.progress = progress
        self.on_restore = on_restore
        self.on_subtask_done = on_subtask_done
        grounding = self.config.prompts.versions.grounding
        self.grounding = render_grounding(
            self.dmp, grounding, self.description, self.config.orientation
        )
        self.recorder = RunRecorder(
            folder,
            self.dmp,
            self.config.rollout_rate_hz,
            robot.control_rate_hz,
            plots,
            self.config.settle_tolerance,
        )
        self._looks = 0
        self._scene: SceneState | None = None
        """The last look, into which the next is merged (``langmp.perception.memory``)."""
        self._earlier: tuple[Subtask, ...] = ()
        """The subtasks of the earlier tasks in this scene (``History``)."""
        self._run = _Run()
        if folder is not None:
            folder.summary.detector = describe_detector(self.config.detector)
            folder.summary.prompts = self.config.prompts.value

    # --- perception ---------------------------------------------------------------------------

    def perceive(self, heading: str) -> Perceived:
        self._run.bounds.before_model_request()  # a VLM detector asks a model
        perceived = observe_scene(self.robot, self.config, self.perception, self._scene)
        self._scene = perceived.scene
        self._looks += 1
        self.recorder.look(f"{self._looks}. {heading}", perceived.scene, perceived.description)
        return perceived

    def _say(self, text: str, kind: ProgressKind = ProgressKind.INFO) -> None:
        if self.progress is not None:
            self.progress(ProgressLine(kind, text))

    # --- one attempt: plan to robot -----------------------------------------------------------

    def _attempt(
        self,
        index: int,
        attempt: AttemptRecord,
        label: str,
        plan: MotionPlan,
        scene: SceneState,
        start: FloatArray,
    ) -> AttemptOutcome:
        """Roll ``plan`` out from ``start`` (the pose the policy planned from), check it from
        the pose the robot reports now (if the arm moved since it was perceived, the reference
        would jump, and that is refused), execute it, and record all of it."""
        anchored = rollout_plan(
            plan,
            scene,
            start,
            self.dmp,
            self.config.rollout_rate_hz,
            self.config.settle_tolerance,
            self.robot.end_effector_state().orientation_wxyz,
        )
        attempt.goal = [float(v) for v in anchored.parameters.goal]
        stem = self.recorder.planned(index, attempt, label, anchored, start)
        frames: list[NDArray[np.uint8]] = []
        run = self._execute(anchored, frames)
        result, unsafe, feedback = run.result, run.unsafe, run.feedback
        attempt.execution_s = run.execution_s
        if result is not None:
            attempt.executed = True
            attempt.execution = describe_execution(result, scene)
        attempt.safety = unsafe
        self.recorder.outcome(stem, index, attempt, label, anchored, result, unsafe)
        if unsafe is not None:
            self._say(f"  [safety] {unsafe.splitlines()[0]}", ProgressKind.FEEDBACK)
        return AttemptOutcome(anchored, result, unsafe, feedback, tuple(frames), scene)

    def _execute(self, anchored: AnchoredPlan, frames: list[NDArray[np.uint8]]) -> CheckedExecution:
        """Check and execute; with a judge, keep key frames from during the motion in
        ``frames``."""
        start = self._start_pose()
        if self.judge is None:
            return execute_checked(self.robot, anchored.trajectory, start)
        span_s = float(anchored.trajectory.times_s[-1] - anchored.trajectory.times_s[0])
        every_s = span_s / (KEY_FRAMES_PER_MOTION + 1)
        self.robot.add_frame_listener(frames.append, camera=self.config.camera, every_s=every_s)
        try:
            return execute_checked(self.robot, anchored.trajectory, start)
        finally:
            self.robot.remove_frame_listener(frames.append)

    def _start_pose(self) -> FloatArray:
        return self.robot.end_effector_state().planning_pose

    def _judge(
        self,
        task: str,
        subtask: Subtask | None,
        attempt: int,
        before: Perceived,
        execution: str,
        outcomes: Sequence[AttemptOutcome],
    ) -> str | None:
        """The judge's refinement (None: accepted) of ``subtask`` (None: the whole task,
        decomposer-free), recorded; None without a judge (J/F)."""
        if self.judge is None:
            return None
        label = subtask.text if subtask is not None else f"the whole task: {task}"
        after = self.perceive(f"after {label}")
        motion = self._motion(outcomes, after)
        self._run.bounds.before_model_request()
        verdict = self.judge.judge(
            JudgeRequest(
                task=task,
                subtask=label,
                before_description=before.description,
                after_description=after.description,
                before_image=before.image,
                after_image=after.image,
                execution=execution,
                motion=motion,
                parsed_subtask=subtask,
            )
        )
        self.recorder.judge(self.judge.name, label, attempt, verdict, motion)
        return verdict.refinement

    def _motion(self, outcomes: Sequence[AttemptOutcome], after: Perceived) -> MotionEvidence:
        """Key frames of every DMP judged together, and their measured path traced on the
        image after them."""
        frames = [frame for outcome in outcomes for frame in outcome.key_frames]
        poses = [o.result.measured_poses for o in outcomes if o.result is not None]
        poses = [p for p in poses if len(p)]
        trace = None
        if poses:
            camera = after.observation.frames[self.config.camera].camera
            trace = draw_path_trace(
                after.image, camera, np.concatenate(poses), self.description.table_height_m
            )
        return MotionEvidence(pick_evenly(frames, MAX_KEY_FRAMES), trace)

    # --- Algorithm 1 --------------------------------------------------------------------------

    def run(self, task: str, history: History | None = None) -> RunResult:
        """Run the task to ``done`` (or to an error, which is recorded, not raised), after the
        earlier tasks of ``history`` in the same scene, if any."""
        usage = self.folder.usage if self.folder is not None else None
        self._run = _Run(bounds=RunBounds(self.config, usage))
        self._scene = history.scene if history is not None else None
        self._earlier = history.subtasks if history is not None else ()
        try:
            if self.decomposer is not None:
                self._run_decomposed(task)
            else:
                self._run_sequence(task)
        except LangmpError as error:
            self._say(f"[error] {error}", ProgressKind.ERROR)
            stopped_by = error.bound if isinstance(error, RunBoundError) else None
            if self.folder is not None:
                self.folder.summary.error = str(error)
                self.folder.summary.stopped_by = stopped_by
                self.folder.write_summary()
            return self._run.result(False, str(error), stopped_by)
        except BaseException as error:  # a bug or an interrupt: say so in the record, re-raise
            self.recorder.crashed(error)
            raise
        self._finish()
        return self._run.result(True)

    def history(self) -> History:
        """What the last run leaves the next task in this scene."""
        return History((*self._earlier, *self._run.completed), self._scene)

    def _run_decomposed(self, task: str) -> None:
        run = self._run
        while True:
            if not self._subtask_slot(task):
                self._say("[done] the decomposer says the task is done")
                return
            self._update()
            if self.on_subtask_done is not None:
                self.on_subtask_done(run.slots)

    def _subtask_slot(self, task: str) -> bool:
        """One subtask phi_i and its refinements, which ends completed (accepted, or unjudged)
        or exhausted; False when the decomposer says done."""
        decomposer = self.decomposer
        assert decomposer is not None
        run = self._run
        records = self.folder.summary.subtasks if self.folder else []
        feedback: list[str] = []
        """The refinements of ``current``'s attempts: never shown for another subtask."""
        current: Subtask | None = None
        record: SubtaskRecord | None = None
        for retry in range(self.config.max_refinements + 1):
            before = self.perceive(
                f"before subtask {run.slots + 1}" + (f", retry {retry}" if retry else "")
            )
            started = time.monotonic()
            request = DecompositionRequest(
                task,
                before.scene,
                before.description,
                tuple(run.completed),
                before.image,
                tuple(feedback),
                earlier=self._earlier,
                exhausted=tuple(run.exhausted),
                attempted=current if feedback else None,
                judged=self.judge is not None,
            )
            run.bounds.before_model_request()
            subtask = decomposer.next_subtask(request)
            self.recorder.decomposer(decomposer.name, request, subtask)
            if subtask.done:
                if record is not None:
                    record.settle(SubtaskStatus.REPLACED)  # a retry's decomposer said done instead
                return False
            if record is None:
                run.bounds.before_slot(run.slots)
            if record is None or subtask.text != record.subtask:
                if record is not None:
                    record.settle(SubtaskStatus.REPLACED)
                    self._say(f"  [decomposer] {record.subtask} replaced by {subtask.text}")
                    feedback = []  # it was on the replaced subtask
                record = SubtaskRecord(subtask.text, subtask.reason)
                records.append(record)
                self._update()
            current = subtask
            self._say(
                f"[subtask {run.slots + 1}] {subtask.text}"
                + (f"  (retry {retry}/{self.config.max_refinements})" if retry else ""),
                ProgressKind.STEP,
            )
            snapshot = self.robot.snapshot()
            run.bounds.before_attempt()
            run.bounds.before_model_request()
            plan = self.generator.generate(
                GenerationRequest(
                    subtask,
                    task,
                    before.scene,
                    before.description,
                    self.grounding,
                    before.image,
                    tuple(feedback),
                    tuple(run.completed),
                    camera=before.camera,
                    exhausted=tuple(run.exhausted),
                    earlier=self._earlier,
                )
            )
            self.recorder.generator(self.generator.name, subtask.text, retry, (plan,), retry)
            attempt = AttemptRecord.for_plan(retry, subtask.text, plan)
            record.attempts.append(attempt)
            attempt.planning_s = time.monotonic() - started
            start = before.scene.end_effector.planning_pose
            outcome = self._attempt(len(records), attempt, subtask.text, plan, before.scene, start)
            refinement = self._assess(task, subtask, before, outcome, (attempt,))
            if refinement is None:
                record.settle(
                    SubtaskStatus.ACCEPTED if self.judge is not None else SubtaskStatus.UNJUDGED
                )
                run.completed.append(subtask)
                return True
            if retry < self.config.max_refinements:
                self._refine(feedback, refinement, snapshot, before.scene)
                continue
            if outcome.unsafe is not None:
                record.settle(SubtaskStatus.UNSAFE)
                raise PlanningError(
                    f"{subtask.text}: still unsafe after {retry} refinements: "
                    + outcome.unsafe.splitlines()[0]
                )
            self._exhaust(
                record, retry, ExhaustedSubtask(subtask, refinement, len(run.completed), retry + 1)
            )
            return True
        raise PlanningError("no refinement left")  # the loop returns or raises on its last turn

    def _run_sequence(self, task: str) -> None:
        """D/F: the generator plans every DMP of the task from the first look at the scene."""
        records = self.folder.summary.subtasks if self.folder else []
        feedback: list[str] = []
        for retry in range(self.config.max_refinements + 1):
            before = self.perceive("before the task" + (f", retry {retry}" if retry else ""))
            snapshot = self.robot.snapshot()
            self._say(
                "[sequence] planning the whole task" + (f" (retry {retry})" if retry else ""),
                ProgressKind.STEP,
            )
            started = time.monotonic()
            self._run.bounds.before_attempt()
            self._run.bounds.before_model_request()
            plans = self.generator.generate_sequence(
                SequenceRequest(
                    task,
                    before.scene,
                    before.description,
                    self.grounding,
                    before.image,
                    tuple(feedback),
                    camera=before.camera,
                )
            )
            record = SubtaskRecord(f"{task} (decomposer-free, {len(plans)} DMPs)")
            records.append(record)
            self.recorder.generator(self.generator.name, record.subtask, retry, plans, retry)
            self._update()
            planning_s = time.monotonic() - started
            outcome: AttemptOutcome | None = None
            outcomes: list[AttemptOutcome] = []
            executions: list[str] = []
            for index, plan in enumerate(self._sequence_plans(plans)):
                start = (
                    before.scene.end_effector.planning_pose if index == 0 else self._start_pose()
                )
                attempt = AttemptRecord.for_plan(retry, plan.label or f"DMP {index + 1}", plan)
                attempt.planning_s = planning_s if index == 0 else 0.0
                record.attempts.append(attempt)
                self._say(f"  [DMP {index + 1}/{len(plans)}] {plan.label}")
                label = f"{index + 1}-{plan.label}"
                outcome = self._attempt(len(records), attempt, label, plan, before.scene, start)
                if outcome.unsafe is not None:
                    break
                outcomes.append(outcome)
                executions.append(outcome.execution)
            assert outcome is not None  # a sequence holds at least one plan
            refinement = self._assess(
                task,
                None,
                before,
                outcome,
                record.attempts,
                executions,
                outcomes,
            )
            if refinement is None:
                record.settle(
                    SubtaskStatus.ACCEPTED if self.judge is not None else SubtaskStatus.UNJUDGED
                )
                return
            if retry < self.config.max_refinements:
                record.settle(SubtaskStatus.REPLACED)
                self._refine(feedback, refinement, snapshot, before.scene)
                continue
            if outcome.unsafe is not None:
                record.settle(SubtaskStatus.UNSAFE)
                raise PlanningError(f"sequence still unsafe after {retry} refinements")
            self._exhaust(record, retry)
            return

    def _sequence_plans(self, plans: tuple[MotionPlan, ...]) -> Iterator[MotionPlan]:
        return iter(plans)  # LMP-Adapt's gives each DMP as re-generated when it starts

    # --- the steps both modes share -----------------------------------------------------------

    def _assess(
        self,
        task: str,
        subtask: Subtask | None,
        before: Perceived,
        outcome: AttemptOutcome,
        attempts: Sequence[AttemptRecord],
        executions: Sequence[str] | None = None,
        outcomes: Sequence[AttemptOutcome] = (),
    ) -> str | None:
        """The feedback for an attempt at ``subtask`` (None: the whole task): the unsafe motion's,
        else the judge's (None: done). ``outcomes``: every DMP judged together (default:
        ``outcome`` alone)."""
        if outcome.unsafe is not None:
            return f"The last motion was unsafe, so it was refused or stopped: {outcome.feedback}"
        t0 = time.monotonic()
        execution = " | ".join(executions) if executions is not None else outcome.execution
        refinement = self._judge(
            task, subtask, attempts[0].attempt, before, execution, outcomes or (outcome,)
        )
        attempts[0].judge_s = time.monotonic() - t0  # one verdict, timed once
        for attempt in attempts:
            attempt.verdict = (
                JudgeVerdict.NOT_JUDGED
                if self.judge is None
                else (JudgeVerdict.ACCEPTED if refinement is None else JudgeVerdict.REFINE)
            )
            attempt.feedback = refinement
        return refinement

    def _refine(
        self, feedback: list[str], refinement: str, snapshot: Any, scene: SceneState
    ) -> None:
        """Add r to both prompts and reset the scene to before the subtask (Algorithm 1); the
        perception memory goes back with it, to the look taken then."""
        feedback.append(refinement)
        self._run.rounds += 1
        self._say(f"  [feedback] {refinement}; restoring the scene", ProgressKind.FEEDBACK)
        self.robot.restore(snapshot)
        self._scene = scene
        if self.on_restore is not None:
            self.on_restore()
        self._update()

    def _exhaust(
        self, record: SubtaskRecord, retry: int, exhausted: ExhaustedSubtask | None = None
    ) -> None:
        """Algorithm 1 moves on after the last refinement; the feedback stays unresolved, and
        ``exhausted`` (the decomposer's subtask, None in D/F) is shown to the decomposer as such.
        The run goes on unless the subtask has now been exhausted too often (``RunBounds``)."""
        record.settle(SubtaskStatus.EXHAUSTED)
        if exhausted is not None:
            self._run.exhausted.append(exhausted)
        self._run.exhausted_names.append(record.subtask)
        if self.folder is not None:
            self.folder.summary.exhausted.append(record.subtask)
        self._say(
            f"  [exhausted] {record.subtask}: the judge still gives feedback after "
            f"{retry} refinements; moving on without its acceptance"
        )
        self._update()
        self._run.bounds.after_exhaustion(record.subtask)

    def _update(self) -> None:
        if self.folder is not None:
            self.folder.summary.feedback_rounds = self._run.rounds
            self.folder.write_summary()

    def _finish(self) -> None:
        if self.folder is not None:
            self.folder.summary.finished = True
            self.folder.summary.feedback_rounds = self._run.rounds
            self.folder.write_summary()
