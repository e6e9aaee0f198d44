"""``SimJudge``: after each subtask, the feedback a person watching the simulated robot would give.

It puts together what its ``MotionObserver`` saw, the ``rules`` of the subtask judged and, where
the task's checker has a part about the subtask's goal, that part's verdict in its own words
(``relations``): a subtask is accepted whenever the checker would accept that step. What the
task says to knock over (read with the rule-based planner's grammar) is the intent a push that
tips an object is judged by.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.checkers.base import CheckResult, TaskChecker
from langmp.errors import PlanningError
from langmp.ground_truth import GroundTruthPose
from langmp.perception.describe import number_duplicates
from langmp.policy.calls import CallListener, PolicyCall, notify
from langmp.policy.judge import JudgeRequest, Verdict
from langmp.policy.rule_based.grammar.lexicon import Verb
from langmp.policy.rule_based.grammar.parser import parse_instruction
from langmp.policy.sim_judge.observer import MotionObserver, ObservedRobot, Window
from langmp.policy.sim_judge.relations import Demands, covers, tolerance
from langmp.policy.sim_judge.rules import (
    SubtaskRules,
    View,
    bystanders,
    collisions,
    concerns,
    is_goal,
)
from langmp.policy.sim_judge.wording import Finding, problem_finding, unique
from langmp.policy.subtask import TABLE

if TYPE_CHECKING:
    from langmp.sim.scene_spec import SceneSpec

SIM_JUDGE_NAME: Final = "simulator judge (scripted)"


def knock_over_words(task: str) -> frozenset[str]:
    """The words naming what ``task`` says to knock over ("bottle" for "knock over the left
    bottle"), "" for a pronoun; none when it says nothing of the kind or cannot be read."""
    try:
        intents = parse_instruction(task)
    except PlanningError:
        return frozenset()
    words: set[str] = set()
    for intent in intents:
        if intent.verb is Verb.KNOCK_OVER and intent.obj is not None:
            words |= set(intent.obj.words) if intent.obj.words else {""}
    return frozenset(words)


@dataclass(frozen=True)
class Evidence:
    """What the judge has at a verdict: the motion's window, the poses and what the gripper holds
    now, where the tool point is, and each of the checker's parts' check now."""

    window: Window
    poses: Mapping[str, GroundTruthPose]
    held_now: set[str]
    tcp_m: FloatArray
    checks: tuple[tuple[TaskChecker, CheckResult], ...]
    check: CheckResult | None


class SimJudge:
    """Judges each subtask on ``robot`` in ``scene`` (its labels and sizes), by the relations
    and tolerances of ``checker`` (the scene's, if any). Attach it before the run."""

    def __init__(
        self,
        robot: ObservedRobot,
        scene: SceneSpec,
        checker: TaskChecker | None = None,
        *,
        on_call: CallListener | None = None,
    ) -> None:
        self.robot = robot
        self.checker = checker
        self.on_call = on_call
        self._labels = {o.name: o.resolved_label for o in scene.objects}
        self._rules = SubtaskRules(
            {o.name: np.asarray(o.resolved_size_m, dtype=np.float64) for o in scene.objects},
            robot.description.tool.finger_below_tcp_m,
        )
        self._demands = Demands.of(checker)
        self._observer = MotionObserver(robot, self._labels)

    @property
    def name(self) -> str:
        return SIM_JUDGE_NAME

    def close(self) -> None:
        """Stop watching the robot."""
        self._observer.close()

    def judge(self, request: JudgeRequest) -> Verdict:
        findings = self.findings(request, self.observe())
        texts = [f.text for f in findings]
        verdict = Verdict(False, " ".join(texts)) if texts else Verdict(True)
        summary = "accepted" if verdict.success else f"feedback: {verdict.feedback}"
        notify(self.on_call, PolicyCall("judge", self.name, summary))
        return verdict

    def observe(self) -> Evidence:
        """Close the motion's window and take what a verdict needs; the next window starts."""
        window = self._observer.take_window()
        poses = dict(self.robot.ground_truth_object_poses())
        held_now = self._observer.held(self._observer.touching())
        tcp_m = np.asarray(self.robot.end_effector_state().position_m, dtype=np.float64).copy()
        checks = tuple((part, part.check(self.robot)) for part in self._demands.goals)
        check = self.checker.check(self.robot) if self.checker is not None else None
        return Evidence(window, poses, held_now, tcp_m, checks, check)

    def findings(self, request: JudgeRequest, evidence: Evidence) -> list[Finding]:
        """What is wrong with the subtask of ``request`` on ``evidence``; none accepts it."""
        window, poses = evidence.window, evidence.poses
        start = window.start or dict(poses)
        names = self._names(start)
        by_name = {seen: sim for sim, seen in names.items()}
        subtask = request.parsed_subtask  # None: a whole attempt at the task (the D/F ablation)
        if subtask is not None and subtask.done:
            subtask = None
        findings: list[Finding] = []
        involved: set[str] = set(window.held_at_start)
        if subtask is None:
            check = evidence.check
            if check is not None and not check.success:
                findings += [problem_finding(p, names) for p in check.problems if is_goal(p)]
            return unique(findings)
        obj = by_name.get(subtask.object or "")
        target = by_name.get(subtask.target or "")
        if target is None and (subtask.target or "").strip().lower() == TABLE:
            target = TABLE
        involved |= {n for n in (obj, target) if n is not None and n != TABLE}
        wanted = knock_over_words(request.task)
        tip_wanted = obj is not None and bool(
            "" in wanted or wanted & {self._labels[obj], *names[obj].split()}
        )
        view = View(
            subtask,
            obj,
            target if target != TABLE else None,
            start,
            poses,
            window,
            evidence.held_now,
            names,
            tip_wanted,
            evidence.tcp_m,
        )
        findings += self._rules.findings(view)
        covering = [
            (part, result) for part, result in evidence.checks if covers(part, subtask, obj, target)
        ]
        goal: list[Finding] | None = None
        if covering:  # the checker's own relation and tolerance decide the subtask's goal
            goal = [
                problem_finding(p, names, tolerance(part, names))
                for part, result in covering
                for p in result.problems
                if is_goal(p)
            ]
        elif evidence.check is not None and not evidence.check.success:
            goal = [
                problem_finding(p, names)
                for p in evidence.check.problems
                if concerns(p, subtask, names)
            ] or None
        if goal is not None:
            findings = goal + [f for f in findings if f.topic[0] != "goal"]
        findings += collisions(window, involved, names, self._demands)
        # what the checker says must stay may not move, though the subtask names it (its target)
        movers = {obj} if self._demands.checked else involved
        findings += bystanders(
            window, poses, {m for m in movers if m is not None}, names, self._demands
        )
        return unique(findings)

    def _names(self, poses: Mapping[str, GroundTruthPose]) -> dict[str, str]:
        """Simulator name -> the scene description's name, from where the objects stand."""
        sims = list(self._labels)
        seen = number_duplicates(
            [self._labels[s] for s in sims], [poses[s].position_m for s in sims]
        )
        return dict(zip(sims, seen, strict=True))
