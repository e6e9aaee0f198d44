"""``SimJudge``: after each subtask, the feedback a person watching the simulated robot would give.

It puts together what its ``MotionObserver`` saw, the ``rules`` of the subtask judged and, on
the subtask that finishes the checker's goal, the checker's problems in its own words. What the
task says to knock over (read with the rule-based planner's grammar) is the intent a push that
tips an object is judged by.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Final

import numpy as np

from langmp.checkers.base import TaskChecker
from langmp.errors import PlanningError
from langmp.ground_truth import GroundTruthPose
from langmp.perception.describe import number_duplicates
from langmp.policy.calls import CallListener, PolicyCall, notify
from langmp.policy.judge import JudgeRequest, Verdict
from langmp.policy.rule_based.grammar.lexicon import Verb
from langmp.policy.rule_based.grammar.parser import parse_instruction
from langmp.policy.sim_judge.observer import MotionObserver, ObservedRobot
from langmp.policy.sim_judge.rules import SubtaskRules, View, bystanders, collisions, concerns
from langmp.policy.sim_judge.wording import Finding, problem_finding, unique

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


class SimJudge:
    """Judges each subtask on ``robot`` in ``scene`` (its labels and sizes), with ``checker``
    (the scene's, if any) on the subtask that finishes the task. Attach it before the run."""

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
        self._observer = MotionObserver(robot, self._labels)

    @property
    def name(self) -> str:
        return SIM_JUDGE_NAME

    def close(self) -> None:
        """Stop watching the robot."""
        self._observer.close()

    def judge(self, request: JudgeRequest) -> Verdict:
        window = self._observer.take_window()
        poses = self.robot.ground_truth_object_poses()
        start = window.start or dict(poses)
        names = self._names(start)
        by_name = {seen: sim for sim, seen in names.items()}
        subtask = request.parsed_subtask  # None: a whole attempt at the task (the D/F ablation)
        if subtask is not None and subtask.done:
            subtask = None
        robot_touching, _ = self._observer.touching()
        held_now = self._observer.held(poses, robot_touching)
        findings: list[Finding] = []
        involved: set[str] = set(window.held_at_start)
        if subtask is not None:
            obj = by_name.get(subtask.object or "")
            target = by_name.get(subtask.target or "")
            involved |= {n for n in (obj, target) if n is not None}
            wanted = knock_over_words(request.task)
            tip_wanted = obj is not None and bool(
                "" in wanted or wanted & {self._labels[obj], *names[obj].split()}
            )
            view = View(subtask, obj, target, start, poses, window, held_now, names, tip_wanted)
            findings += self._rules.findings(view)
        check = self.checker.check(self.robot) if self.checker is not None else None
        if check is not None and not check.success:
            goal = [
                problem_finding(p, names)
                for p in check.problems
                if subtask is None or concerns(p, subtask, names)
            ]
            if goal:  # the checker's words on the goal replace the judge's own
                findings = goal + [f for f in findings if f.topic[0] != "goal"]
        if subtask is not None:
            findings += collisions(window, involved, names)
            findings += bystanders(start, poses, involved, names)
        texts = [f.text for f in unique(findings)]
        verdict = Verdict(False, " ".join(texts)) if texts else Verdict(True)
        summary = "accepted" if verdict.success else f"feedback: {verdict.feedback}"
        notify(self.on_call, PolicyCall("judge", self.name, summary))
        return verdict

    def _names(self, poses: Mapping[str, GroundTruthPose]) -> dict[str, str]:
        """Simulator name -> the scene description's name, from where the objects stand."""
        sims = list(self._labels)
        seen = number_duplicates(
            [self._labels[s] for s in sims], [poses[s].position_m for s in sims]
        )
        return dict(zip(sims, seen, strict=True))
