"""The TrajGen baseline's loop (Kwon et al. 2024), bounded, over any ``Robot`` and model.

Per attempt: look once (the image and scene description LMP's policies get), then ask the
model for one program per turn. Each runs in the sandbox (``sandbox.Sandbox``) against the
robot (``robot_api.RobotApi``); what it printed, or its traceback, goes back in the next turn
(the original's print-output and error-correction prompts). When a program calls
``task_completed``, a separate success-detection call compares the scene before and after; if
it says no, or the program calls ``task_failed``, or the turns run out, the scene is restored
and the next attempt starts with a summary of the failed one (the original's task-failure
loop). The original bounds none of these; ``TrajGenConfig`` bounds each.

Run-folder records: one ``SubtaskRecord`` per program ("unjudged" when it ran to its end,
"unsafe" when a motion was refused or stopped, "replaced" when it raised or was rejected), one
``AttemptRecord`` per motion it asked for, and a ``trajgen program`` transcript event with the
code, its output and its error.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any, Final

from langmp.agent.config import AgentConfig
from langmp.agent.execution import CheckedExecution, describe_execution
from langmp.agent.loop import Perceived, RunResult, observe_scene
from langmp.agent.progress import Progress, ProgressKind, ProgressLine
from langmp.agent.run_folder import AttemptRecord, RunFolder, SubtaskRecord, SubtaskStatus
from langmp.baselines.trajgen.api import API_NAMES
from langmp.baselines.trajgen.prompt import (
    ProgramReply,
    ProgramTurn,
    SuccessReply,
    error_feedback,
    history_text,
    output_feedback,
    program_request,
    success_request,
)
from langmp.baselines.trajgen.robot_api import RobotApi
from langmp.baselines.trajgen.sandbox import ProgramResult, ProgramStatus, Sandbox, SandboxLimits
from langmp.errors import InvalidInputError, LangmpError
from langmp.models import VisionLanguageModel
from langmp.perception.detector_name import describe_detector
from langmp.perception.scene import SceneState
from langmp.policy.calls import CallListener, call_from_reply, notify
from langmp.robot import Robot
from langmp.trajectory import CartesianTrajectory

NAME: Final = "TrajGen"


@dataclass(frozen=True)
class TrajGenConfig:
    """Bounds the original leaves open: programs per attempt, programs in a row that fail
    (raise, are rejected, or call no API function) before the attempt is given up, and
    attempts (the first plus re-plans after a failure); and each program's sandbox limits."""

    max_programs: int = 8
    max_errors_in_a_row: int = 3
    max_attempts: int = 2
    limits: SandboxLimits = field(default_factory=SandboxLimits)

    def __post_init__(self) -> None:
        for name in ("max_programs", "max_errors_in_a_row", "max_attempts"):
            if getattr(self, name) < 1:
                raise InvalidInputError(
                    f"TrajGenConfig.{name} must be >= 1, got {getattr(self, name)}"
                )


@dataclass
class _Attempt:
    """One attempt's running state: its programs so far, and its failures in a row."""

    turns: list[ProgramTurn] = field(default_factory=list)
    errors_in_a_row: int = 0


@dataclass(frozen=True)
class _Ran:
    """One program: its code, the sandbox's result, and what the API saw it do."""

    code: str
    result: ProgramResult
    api: RobotApi

    @property
    def ok(self) -> bool:
        return self.result.status is ProgramStatus.FINISHED and self.result.called_api


class TrajGenAgent:
    """TrajGen over ``robot``, writing programs with ``model``; ``run`` has ``LMPAgent.run``'s
    contract (errors are recorded, not raised). ``finished`` means the success-detection step
    accepted the result."""

    name = NAME

    def __init__(
        self,
        robot: Robot[Any],
        model: VisionLanguageModel,
        *,
        config: AgentConfig | None = None,
        trajgen: TrajGenConfig | None = None,
        folder: RunFolder | None = None,
        progress: Progress | None = None,
        on_call: CallListener | None = None,
        on_restore: Callable[[], None] | None = None,
    ) -> None:
        self.robot = robot
        self.model = model
        self.config = config or AgentConfig()
        self.trajgen = trajgen or TrajGenConfig()
        self.folder = folder
        self.progress = progress
        self.on_call = on_call
        self.on_restore = on_restore
        self.description = robot.description
        self.perception = replace(
            self.config.perception, table_height_m=self.description.table_height_m
        )
        self._looks = 0
        self._programs = 0
        self._rounds = 0
        if folder is not None:
            folder.summary.detector = describe_detector(self.config.detector)

    def run(self, task: str) -> RunResult:
        """Run ``task`` until the success detection accepts it or the bounds run out."""
        self._rounds = 0
        try:
            with Sandbox(self.trajgen.limits) as sandbox:
                finished = self._run(task, sandbox)
        except LangmpError as error:
            self._say(f"[error] {error}", ProgressKind.ERROR)
            if self.folder is not None:
                self.folder.summary.error = str(error)
                self.folder.write_summary()
            return RunResult((), False, self._rounds, str(error))
        if self.folder is not None:
            self.folder.summary.finished = finished
            self.folder.summary.feedback_rounds = self._rounds
            self.folder.write_summary()
        return RunResult((), finished, self._rounds)

    def _run(self, task: str, sandbox: Sandbox) -> bool:
        snapshot = self.robot.snapshot()
        failures: list[str] = []
        for attempt in range(self.trajgen.max_attempts):
            if attempt:
                self._say(
                    f"  [feedback] {failures[-1]}; restoring the scene", ProgressKind.FEEDBACK
                )
                self.robot.restore(snapshot)
                if self.on_restore is not None:
                    self.on_restore()
                self._rounds += 1
            failure = self._attempt(task, attempt, sandbox, failures)
            if failure is None:
                return True
            failures.append(failure)
        self._say(f"[failed] {failures[-1]}")
        return False

    def _attempt(
        self, task: str, attempt: int, sandbox: Sandbox, failures: list[str]
    ) -> str | None:
        """One attempt; None when the success detection accepts it, else why it failed."""
        before = self._look(f"before attempt {attempt + 1}")
        state = _Attempt()
        for index in range(1, self.trajgen.max_programs + 1):
            ran = self._program(task, attempt, index, before, state, sandbox, failures)
            if ran.api.failed:
                return f"program {index} called task_failed()"
            if ran.api.completed:
                verdict = self._success(task, before, ran.api)
                if verdict.completed:
                    return None
                return f"the success check said it was not completed: {verdict.reasoning}"
            feedback = self._feedback(index, ran)
            state.turns.append(ProgramTurn(ran.code, feedback))
            if ran.ok:
                state.errors_in_a_row = 0
                continue
            state.errors_in_a_row += 1
            self._rounds += 1
            if state.errors_in_a_row >= self.trajgen.max_errors_in_a_row:
                return f"{state.errors_in_a_row} programs in a row failed; the last: {feedback}"
        return f"{self.trajgen.max_programs} programs did not complete the command"

    def _program(
        self,
        task: str,
        attempt: int,
        index: int,
        before: Perceived,
        state: _Attempt,
        sandbox: Sandbox,
        failures: list[str],
    ) -> _Ran:
        """Ask for program ``index``, run it in the sandbox against the robot, record it."""
        self._programs += 1
        started = time.monotonic()
        end_effector = before.scene.end_effector
        if state.turns:  # the earlier programs moved the arm
            end_effector = self.robot.end_effector_state()
        reply = self.model.complete(
            program_request(
                task,
                self.description,
                end_effector,
                before.description,
                before.image,
                history_text(state.turns, failures),
            )
        )
        program: ProgramReply = reply.value
        summary = f"program {index}: {len(program.code.splitlines())} lines"
        notify(self.on_call, call_from_reply("trajgen", reply, summary))
        self._say(f"[program {index}] {_first_line(program.reasoning)}")
        record = SubtaskRecord(f"program {self._programs}", program.reasoning)
        if self.folder is not None:
            self.folder.summary.subtasks.append(record)
            self.folder.write_summary()
        planning_s = time.monotonic() - started

        def on_motion(label: str, trajectory: CartesianTrajectory, run: CheckedExecution) -> None:
            self._record_motion(record, attempt, label, trajectory, run)

        api = RobotApi(self.robot, self._detect_look, self.config.rollout_rate_hz, on_motion)
        result = sandbox.run(program.code, api)
        if record.attempts:
            record.attempts[0].planning_s = planning_s
        ran = _Ran(program.code, result, api)
        if any(a.safety for a in record.attempts):
            record.settle(SubtaskStatus.UNSAFE)
        else:
            record.settle(
                SubtaskStatus.UNJUDGED
                if ran.ok or api.completed or api.failed
                else SubtaskStatus.REPLACED
            )
        if self.folder is not None:
            self.folder.record(
                "trajgen program",
                program=self._programs,
                attempt=attempt,
                code=program.code,
                status=result.status.value,
                output=result.output,
                error=result.error,
                calls=[c.name for c in result.calls],
                sandbox_startup_s=result.startup_s,
                sandbox_total_s=result.total_s,
            )
            self.folder.write_summary()
        if result.error:
            self._say(
                f"  [safety] program {index}: {_last_line(result.error)}", ProgressKind.FEEDBACK
            )
        return ran

    def _feedback(self, index: int, ran: _Ran) -> str:
        """The next turn's text about program ``index``: its output, or its error."""
        result = ran.result
        if result.status is not ProgramStatus.FINISHED:
            return error_feedback(index, result.error or result.status.value, result.output)
        if not result.called_api:
            return error_feedback(
                index,
                "the program ran to its end without calling any of the functions "
                f"({', '.join(API_NAMES)}); the robot did nothing",
                result.output,
            )
        return output_feedback(index, result.output)

    def _success(self, task: str, before: Perceived, api: RobotApi) -> SuccessReply:
        """The success-detection step: a separate call compares the scene before and after."""
        after = self._look("after task_completed()")
        reply = self.model.complete(
            success_request(task, before.description, after.description, " | ".join(api.executions))
        )
        verdict: SuccessReply = reply.value
        word = "completed" if verdict.completed else "not completed"
        notify(self.on_call, call_from_reply("trajgen success", reply, word))
        self._say(f"  [success detection] {word}: {_first_line(verdict.reasoning)}")
        if self.folder is not None:
            self.folder.record(
                "trajgen success detection",
                completed=verdict.completed,
                reasoning=verdict.reasoning,
            )
        return verdict

    def _record_motion(
        self,
        record: SubtaskRecord,
        attempt: int,
        label: str,
        trajectory: CartesianTrajectory,
        run: CheckedExecution,
    ) -> None:
        entry = AttemptRecord(
            attempt=attempt,
            subtask=label,
            duration_s=trajectory.duration_s,
            safety=run.unsafe,
            executed=run.result is not None,
            execution=describe_execution(run.result) if run.result is not None else "",
            execution_s=run.execution_s,
        )
        record.attempts.append(entry)
        if self.folder is not None:
            index = len(self.folder.summary.subtasks)
            stem = self.folder.attempt_stem(index, len(record.attempts), label)
            entry.trajectory = self.folder.save_trajectories(
                stem, trajectory, run.result, self.robot.control_rate_hz
            )
            self.folder.write_summary()
        if run.unsafe is not None:
            self._say(f"  [safety] {label}: {_first_line(run.unsafe)}", ProgressKind.FEEDBACK)

    def _look(self, heading: str) -> Perceived:
        perceived = observe_scene(self.robot, self.config, self.perception)
        self._looks += 1
        if self.folder is not None:
            self.folder.add_scene(
                f"{self._looks}. {heading}", perceived.scene, perceived.description
            )
        return perceived

    def _detect_look(self, heading: str) -> SceneState:
        return self._look(heading).scene

    def _say(self, text: str, kind: ProgressKind = ProgressKind.INFO) -> None:
        if self.progress is not None:
            self.progress(ProgressLine(kind, text))


def _first_line(text: str) -> str:
    lines = text.strip().splitlines()
    return lines[0][:160] if lines else ""


def _last_line(text: str) -> str:
    lines = text.strip().splitlines()
    return lines[-1][:200] if lines else ""
