"""The simulator judge (scripted): a human observer's feedback, from ground truth and the checker.

The paper's judge is a person watching the robot. ``SimJudge`` stands in for that person on a
simulated robot: it watches the motion through the robot's tick hook (where the gripper closed,
what the arm and what it carried touched, how objects moved) and, after each subtask, says what
a person would see, in words and whole centimeters: "the gripper closed 3 cm above the box",
"the box landed 12 cm left of the plate's center", "the arm hit the bottle", "the can tipped
over instead of sliding". It never quotes coordinates or the simulator's names: objects are
called as the scene description calls them (``number_duplicates``: labels, numbered left to
right). On the subtask that finishes the checker's goal it also reports the checker's problems.
Its name says it is scripted, so every record and table that uses it says so.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Final, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from langmp.checkers.base import CheckProblem, ProblemKind, TaskChecker
from langmp.checkers.touch import RESTING_ON
from langmp.ground_truth import GroundTruthPose, GroundTruthRobot
from langmp.perception.describe import GRIPPER_CLOSED_THRESHOLD, number_duplicates
from langmp.perception.pipeline import PerceptionConfig
from langmp.policy.calls import CallListener, PolicyCall, notify
from langmp.policy.judge import JudgeRequest, Verdict
from langmp.policy.subtask import (
    Action,
    Direction,
    Relation,
    Subtask,
    SubtaskFormatError,
    parse_subtask,
)
from langmp.robot import EndEffectorState

if TYPE_CHECKING:
    from langmp.sim.scene_spec import SceneSpec

FloatArray = NDArray[np.float64]

SIM_JUDGE_NAME: Final = "simulator judge (scripted)"
SAMPLE_S: Final = 0.01
"""How often the judge looks, in simulated seconds."""
UPRIGHT_MIN: Final = 0.9
"""An object stands when its up axis has at least this vertical component..."""
TIPPED_MAX: Final = 0.7
"""...and has tipped over when it has at most this one."""
CLOSED_ABOVE_M: Final = 0.005
"""Fingertips this far above an object's top when the gripper closed count as "above" it."""
MIN_MOVE_M: Final = 0.02
"""Less than this is "did not move" for a push, and unnoticed for a bystander."""
MIN_WIPE_M: Final = 0.10
"""A wipe slides the tool at least this far over the surface."""
MIN_LIFT_M: Final = 0.03
NEAR_M: Final = 0.10
"""Beyond the two objects' edges, the farthest a placement "near" or "beside" may land."""

PLACING: Final = frozenset(
    {Action.PLACE, Action.PUT, Action.MOVE, Action.CARRY, Action.DROP, Action.INSERT, Action.HANG}
)
GRASPING: Final = frozenset({Action.GRASP, Action.PICK})
PUSHING: Final = frozenset({Action.PUSH, Action.SLIDE, Action.PULL})
_GOAL_PROBLEMS: Final = frozenset(
    {
        ProblemKind.OFF_TARGET,
        ProblemKind.NOT_RESTING,
        ProblemKind.TOO_LITTLE_WIPING,
        ProblemKind.NOT_LIFTED,
        ProblemKind.WRONG_OBJECT_LIFTED,
        ProblemKind.SHORT_MOVE,
        ProblemKind.STILL_STANDING,
        ProblemKind.NOT_DONE,
        ProblemKind.WRONG_SHAPE,
        ProblemKind.TOO_LITTLE_STIRRING,
    }
)
_CONCERNED_ACTIONS: Final[Mapping[ProblemKind, frozenset[Action]]] = {
    ProblemKind.TOO_LITTLE_WIPING: frozenset({Action.WIPE}),
    ProblemKind.NOT_LIFTED: GRASPING | {Action.LIFT},
    ProblemKind.WRONG_OBJECT_LIFTED: GRASPING | {Action.LIFT},
    ProblemKind.SHORT_MOVE: PLACING | PUSHING,
    ProblemKind.STILL_STANDING: frozenset({Action.KNOCK_OVER, *PUSHING}),
    ProblemKind.NOT_DONE: frozenset({Action.OPEN, Action.PULL, Action.ROTATE, *GRASPING}),
    ProblemKind.WRONG_SHAPE: frozenset({Action.DRAW}),
    ProblemKind.TOO_LITTLE_STIRRING: frozenset({Action.STIR}),
}
"""Which subtasks a goal problem of the checker is about (placing problems: see ``_concerns``)."""
_SIDE_WORDS: Final = {
    Direction.LEFT: "left of",
    Direction.RIGHT: "right of",
    Direction.FORWARD: "farther from the robot than",
    Direction.BACK: "nearer the robot than",
}
_DIRECTION_WORDS: Final = {
    Direction.LEFT: "left",
    Direction.RIGHT: "right",
    Direction.FORWARD: "forward",
    Direction.BACK: "back",
}


@runtime_checkable
class ObservedRobot(GroundTruthRobot, Protocol):
    """A simulated robot the judge can watch: ground truth plus its measured end effector."""

    def end_effector_state(self) -> EndEffectorState: ...


def cm(length_m: float) -> int:
    """A length as a person would say it: whole centimeters, at least 1."""
    return max(1, round(abs(length_m) * 100))


def offset_words(offset_xy_m: FloatArray) -> str:
    """ "12 cm left of and 3 cm nearer the robot than": the offset's components a person would
    notice (2 cm or more, or the larger one), in the robot's directions."""
    x, y = float(offset_xy_m[0]), float(offset_xy_m[1])
    parts = [
        (abs(y), Direction.LEFT if y > 0 else Direction.RIGHT),
        (abs(x), Direction.FORWARD if x > 0 else Direction.BACK),
    ]
    parts.sort(key=lambda part: -part[0])
    shown = [p for i, p in enumerate(parts) if i == 0 or p[0] >= MIN_MOVE_M]
    words = [f"{cm(size)} cm {_SIDE_WORDS[side]}" for size, side in shown]
    if len(words) == 1:
        return words[0]
    first, second = words
    return f"{first.removesuffix(' than').removesuffix(' of')} and {second}"


def _corrections(offset_xy_m: FloatArray, verb: str) -> list[str]:
    """Sentences the other way, one per noticeable component ("Release it further right by
    12 cm.")."""
    sentences = []
    x, y = float(offset_xy_m[0]), float(offset_xy_m[1])
    for size, side in ((y, Direction.RIGHT), (x, Direction.BACK)):
        if abs(size) >= MIN_MOVE_M:
            toward = side if size > 0 else Direction(tuple(-v for v in side.value))
            sentences.append(f"{verb} further {_DIRECTION_WORDS[toward]} by {cm(size)} cm.")
    return sentences


def _direction_of(offset_xy_m: FloatArray) -> Direction:
    x, y = float(offset_xy_m[0]), float(offset_xy_m[1])
    if abs(y) >= abs(x):
        return Direction.LEFT if y > 0 else Direction.RIGHT
    return Direction.FORWARD if x > 0 else Direction.BACK


@dataclass(frozen=True)
class _Closing:
    """The gripper's command crossed to closed with the tool point at ``tcp_m``."""

    tcp_m: FloatArray
    poses: Mapping[str, GroundTruthPose]


@dataclass
class _Window:
    """What the judge saw since its last verdict (one attempt's motion)."""

    start: dict[str, GroundTruthPose] | None = None
    held_at_start: frozenset[str] = frozenset()
    closings: list[_Closing] = field(default_factory=list)
    arm_touched: set[str] = field(default_factory=set)
    carried_touched: set[tuple[str, str]] = field(default_factory=set)
    slid_m: dict[tuple[str, str], float] = field(default_factory=dict)
    last_xy: dict[str, FloatArray] = field(default_factory=dict)
    in_contact: set[tuple[str, str]] = field(default_factory=set)
    closed: bool | None = None


@dataclass(frozen=True)
class _Finding:
    """One observation; ``topic`` keeps the checker and the judge from saying one thing twice."""

    topic: tuple[str, str]
    text: str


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
        self._sizes_m = {
            o.name: np.asarray(o.resolved_size_m, dtype=np.float64) for o in scene.objects
        }
        self._finger_m = robot.description.tool.finger_below_tcp_m
        self._min_held_width_m = PerceptionConfig().min_held_width_m
        self._window = _Window()
        robot.add_tick_listener(self._sample, SAMPLE_S)

    @property
    def name(self) -> str:
        return SIM_JUDGE_NAME

    def close(self) -> None:
        """Stop watching the robot."""
        self.robot.remove_tick_listener(self._sample)

    # --- watching ---------------------------------------------------------------------------

    def _held(self, poses: Mapping[str, GroundTruthPose], robot_touching: set[str]) -> set[str]:
        """Objects the gripper holds now: closed, fingers stopped apart, touching it."""
        state = self.robot.end_effector_state()
        if state.gripper_command < GRIPPER_CLOSED_THRESHOLD:
            return set()
        if state.gripper_width_m < self._min_held_width_m:
            return set()
        return {name for name in robot_touching if name in poses}

    def _touching(self) -> tuple[set[str], set[tuple[str, str]]]:
        """Objects touching the robot, and pairs of objects touching each other."""
        objects = self._labels
        robot_touching: set[str] = set()
        pairs: set[tuple[str, str]] = set()
        for contact in self.robot.ground_truth_contacts():
            a, b = contact.entity_a, contact.entity_b
            if a in RESTING_ON or b in RESTING_ON:
                continue
            if a in objects and b in objects:
                pairs.update({(a, b), (b, a)})
            elif a in objects:
                robot_touching.add(a)
            elif b in objects:
                robot_touching.add(b)
        return robot_touching, pairs

    def _sample(self, robot: object) -> None:
        window = self._window
        poses = self.robot.ground_truth_object_poses()
        robot_touching, pairs = self._touching()
        held = self._held(poses, robot_touching)
        if window.start is None:
            window.start = dict(poses)
            window.held_at_start = frozenset(held)
        state = self.robot.end_effector_state()
        closed = state.gripper_command >= GRIPPER_CLOSED_THRESHOLD
        if closed and window.closed is False:
            window.closings.append(_Closing(state.position_m.copy(), dict(poses)))
        window.closed = closed
        window.arm_touched |= robot_touching
        for carried in held:
            window.carried_touched |= {(carried, other) for c, other in pairs if c == carried}
        for mover, surface in pairs:
            xy = poses[mover].position_m[:2].copy()
            if (mover, surface) in window.in_contact and mover in window.last_xy:
                step = float(np.linalg.norm(xy - window.last_xy[mover]))
                window.slid_m[(mover, surface)] = window.slid_m.get((mover, surface), 0.0) + step
        window.in_contact = pairs
        window.last_xy = {n: p.position_m[:2].copy() for n, p in poses.items()}

    # --- judging ----------------------------------------------------------------------------

    def judge(self, request: JudgeRequest) -> Verdict:
        window, self._window = self._window, _Window()
        poses = self.robot.ground_truth_object_poses()
        start = window.start or dict(poses)
        names = self._names(start)
        by_name = {seen: sim for sim, seen in names.items()}
        subtask = _parse(request.subtask)
        robot_touching, _ = self._touching()
        held_now = self._held(poses, robot_touching)
        findings: list[_Finding] = []
        involved: set[str] = set(window.held_at_start)
        if subtask is not None:
            obj = by_name.get(subtask.object or "")
            target = by_name.get(subtask.target or "")
            involved |= {n for n in (obj, target) if n is not None}
            view = _View(subtask, obj, target, start, poses, window, held_now, names)
            findings += self._subtask_findings(view)
        check = self.checker.check(self.robot) if self.checker is not None else None
        if check is not None and not check.success:
            goal = [
                self._problem_finding(p, names)
                for p in check.problems
                if subtask is None or (p.kind in _GOAL_PROBLEMS and _concerns(p, subtask, names))
            ]
            if goal:  # the checker's words on the goal replace the judge's own
                findings = goal + [f for f in findings if f.topic[0] != "goal"]
        if subtask is not None:
            findings += self._collisions(window, involved, names)
            findings += self._bystanders(start, poses, involved, names)
        texts = [f.text for f in _unique(findings)]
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

    # --- what each kind of subtask should achieve -------------------------------------------

    def _top_m(self, name: str, pose: GroundTruthPose) -> float:
        return float(pose.position_m[2]) + float(self._sizes_m[name][2] * pose.up_axis[2])

    def _radius_m(self, name: str) -> float:
        return 0.5 * float(min(self._sizes_m[name][:2]))

    def _subtask_findings(self, view: _View) -> list[_Finding]:
        subtask, obj = view.subtask, view.obj
        if obj is None:
            return []
        action = subtask.action
        said = view.names[obj]
        if action in GRASPING:
            return self._grasp(view)
        if action is Action.LIFT:
            rise = float(view.end[obj].position_m[2] - view.start[obj].position_m[2])
            if obj not in view.held_now:
                return [_Finding(("goal", obj), f"The {said} is not in the gripper.")]
            if rise < MIN_LIFT_M:
                return [_Finding(("goal", obj), f"The {said} rose only {cm(rise)} cm.")]
            return []
        if action in PLACING:
            return self._place(view)
        if action in PUSHING:
            return self._push(view)
        if action is Action.KNOCK_OVER:
            if float(view.end[obj].up_axis[2]) > TIPPED_MAX:
                return [_Finding(("goal", obj), f"The {said} is still standing.")]
            return []
        if action is Action.WIPE:
            return self._wipe(view)
        if action is Action.RELEASE and obj in view.held_now:
            return [_Finding(("goal", obj), f"The {said} is still in the gripper.")]
        return []

    def _grasp(self, view: _View) -> list[_Finding]:
        obj = view.obj
        assert obj is not None
        said = view.names[obj]
        if obj in view.held_now:
            return []
        topic = ("goal", obj)
        if not view.window.closings:
            return [_Finding(topic, f"The gripper never closed on the {said}.")]
        closing = view.window.closings[-1]
        pose = closing.poses[obj]
        gap_m = float(closing.tcp_m[2]) - self._finger_m - self._top_m(obj, pose)
        if gap_m > CLOSED_ABOVE_M:
            return [
                _Finding(
                    topic,
                    f"The gripper closed {cm(gap_m)} cm above the {said}. "
                    f"Grasp lower by {cm(gap_m)} cm.",
                )
            ]
        offset = closing.tcp_m[:2] - pose.position_m[:2]
        if not self._over(obj, pose, offset):
            return [
                _Finding(
                    topic,
                    f"The gripper closed beside the {said}, {offset_words(offset)} its center.",
                )
            ]
        return [_Finding(topic, f"The gripper closed on the {said} but did not hold it.")]

    def _over(self, name: str, pose: GroundTruthPose, offset_xy_m: FloatArray) -> bool:
        """Whether a point ``offset_xy_m`` from the object's center lies over its footprint."""
        yaw = pose.yaw_rad
        along = float(offset_xy_m[0] * np.cos(yaw) + offset_xy_m[1] * np.sin(yaw))
        across = float(-offset_xy_m[0] * np.sin(yaw) + offset_xy_m[1] * np.cos(yaw))
        half = 0.5 * self._sizes_m[name][:2]
        return abs(along) <= half[0] and abs(across) <= half[1]

    def _place(self, view: _View) -> list[_Finding]:
        obj, target, subtask = view.obj, view.target, view.subtask
        assert obj is not None
        said = view.names[obj]
        topic = ("goal", obj)
        keeps_holding = subtask.action is Action.CARRY
        if keeps_holding and obj not in view.held_now:
            return [_Finding(topic, f"The {said} fell out of the gripper.")]
        if not keeps_holding and obj in view.held_now:
            return [_Finding(topic, f"The {said} is still in the gripper.")]
        if target is None:
            return []
        there = view.names[target]
        offset = view.end[obj].position_m[:2] - view.end[target].position_m[:2]
        distance = float(np.linalg.norm(offset))
        relation = subtask.relation
        verb = "Carry it" if keeps_holding else "Release it"
        landed = "is" if keeps_holding else "landed"
        if relation is None:
            tolerance = max(0.03, 0.8 * self._radius_m(target))
            if distance <= tolerance:
                return []
            text = f"The {said} {landed} {offset_words(offset)} the {there}'s center."
            return [_Finding(topic, " ".join([text, *_corrections(offset, verb)]))]
        edges_m = self._radius_m(target) + self._radius_m(obj)
        side = relation.side
        wanted = (side is not None and float(offset @ side.unit_xy) >= 0.5 * edges_m) or (
            side is None and distance >= 0.5 * edges_m
        )
        if wanted and distance <= edges_m + NEAR_M:
            return []
        where = {
            Relation.NEAR: "near",
            Relation.LEFT_OF: "left of",
            Relation.RIGHT_OF: "right of",
            Relation.FRONT_OF: "in front of",
            Relation.BEHIND: "behind",
        }[relation]
        return [
            _Finding(
                topic,
                f"The {said} {landed} {offset_words(offset)} the {there}'s center, not {where} "
                f"the {there}.",
            )
        ]

    def _push(self, view: _View) -> list[_Finding]:
        obj, subtask = view.obj, view.subtask
        assert obj is not None
        said = view.names[obj]
        topic = ("goal", obj)
        before, after = view.start[obj], view.end[obj]
        if float(before.up_axis[2]) >= UPRIGHT_MIN and float(after.up_axis[2]) <= TIPPED_MAX:
            return [
                _Finding(
                    topic,
                    f"The {said} tipped over instead of sliding. Push it lower and slower.",
                )
            ]
        moved = after.position_m[:2] - before.position_m[:2]
        direction = subtask.direction
        if direction is not None:
            along = float(moved @ direction.unit_xy)
            if along >= MIN_MOVE_M:
                return []
            if float(np.linalg.norm(moved)) < MIN_MOVE_M:
                return [_Finding(topic, f"The {said} did not move.")]
            return [
                _Finding(
                    topic,
                    f"The {said} slid {cm(float(np.linalg.norm(moved)))} cm "
                    f"{_DIRECTION_WORDS[_direction_of(moved)]} instead of "
                    f"{_DIRECTION_WORDS[direction]}.",
                )
            ]
        if view.target is not None:
            goal = view.end[view.target].position_m[:2]
            closer = float(
                np.linalg.norm(before.position_m[:2] - goal)
                - np.linalg.norm(after.position_m[:2] - goal)
            )
            if closer < MIN_MOVE_M:
                there = view.names[view.target]
                return [_Finding(topic, f"The {said} did not get closer to the {there}.")]
            return []
        if float(np.linalg.norm(moved)) < MIN_MOVE_M:
            return [_Finding(topic, f"The {said} did not move.")]
        return []

    def _wipe(self, view: _View) -> list[_Finding]:
        surface = view.obj
        assert surface is not None
        there = view.names[surface]
        tools = sorted(view.window.held_at_start - {surface})
        if not tools:
            return [_Finding(("goal", surface), f"The gripper held nothing to wipe the {there}.")]
        tool = tools[0]
        slid = view.window.slid_m.get((tool, surface), 0.0)
        if slid >= MIN_WIPE_M:
            return []
        said = view.names[tool]
        if slid < 0.005:
            text = f"The {said} never touched the {there}. Wipe lower by 1 cm."
        else:
            text = f"The {said} slid only {cm(slid)} cm over the {there}; wipe a longer path."
        return [_Finding(("goal", surface), text)]

    # --- what every subtask must avoid ------------------------------------------------------

    def _collisions(
        self, window: _Window, involved: set[str], names: Mapping[str, str]
    ) -> list[_Finding]:
        found = [
            _Finding(("hit", obj), f"The arm hit the {names[obj]}.")
            for obj in sorted(window.arm_touched - involved)
        ]
        found += [
            _Finding(("hit", other), f"The {names[carried]} hit the {names[other]}.")
            for carried, other in sorted(window.carried_touched)
            if other not in involved
        ]
        return found

    def _bystanders(
        self,
        start: Mapping[str, GroundTruthPose],
        end: Mapping[str, GroundTruthPose],
        involved: set[str],
        names: Mapping[str, str],
    ) -> list[_Finding]:
        found = []
        for obj in sorted(set(end) - involved):
            before, after = start[obj], end[obj]
            if float(before.up_axis[2]) >= UPRIGHT_MIN and float(after.up_axis[2]) <= TIPPED_MAX:
                found.append(_Finding(("moved", obj), f"The {names[obj]} was knocked over."))
                continue
            shift = after.position_m[:2] - before.position_m[:2]
            if float(np.linalg.norm(shift)) >= MIN_MOVE_M:
                found.append(
                    _Finding(
                        ("moved", obj),
                        f"The {names[obj]} was pushed {cm(float(np.linalg.norm(shift)))} cm "
                        f"{_DIRECTION_WORDS[_direction_of(shift)]}.",
                    )
                )
        return found

    def _problem_finding(self, problem: CheckProblem, names: Mapping[str, str]) -> _Finding:
        said = names.get(problem.obj, "object")
        # a place that is no scene object keeps its words ("the center of the table")
        other = names.get(problem.other or "", problem.other or "target")
        spot = f"the {other}'s center" if problem.other in names else other
        kind = problem.kind
        goal = ("goal", problem.obj)
        if kind is ProblemKind.OFF_TARGET and problem.offset_xy_m is not None:
            offset = np.asarray(problem.offset_xy_m)
            text = " ".join(
                [
                    f"The {said} landed {offset_words(offset)} {spot}.",
                    *_corrections(offset, "Release it"),
                ]
            )
            return _Finding(goal, text)
        if kind is ProblemKind.NOT_LIFTED:
            return _Finding(goal, f"The {said} is not held up; it is still on the table.")
        if kind is ProblemKind.WRONG_OBJECT_LIFTED:
            return _Finding(goal, f"The {said} is not the one the instruction asks for.")
        if kind is ProblemKind.SHORT_MOVE:
            moved = np.asarray(problem.offset_xy_m or (0.0, 0.0))
            if float(np.linalg.norm(moved)) < MIN_MOVE_M:
                return _Finding(goal, f"The {said} hardly moved.")
            return _Finding(
                goal,
                f"The {said} moved about {cm(float(np.linalg.norm(moved)))} cm "
                f"{_DIRECTION_WORDS[_direction_of(moved)]}, not far enough the way it should go.",
            )
        if kind is ProblemKind.STILL_STANDING:
            return _Finding(goal, f"The {said} is still standing.")
        if kind is ProblemKind.NOT_DONE:
            return _Finding(goal, f"The {said} is not done yet: it has not come free.")
        if kind is ProblemKind.WRONG_SHAPE:
            return _Finding(goal, f"What was drawn does not look like a {other}.")
        if kind is ProblemKind.TOO_LITTLE_STIRRING:
            return _Finding(goal, f"The {said} did not go around inside the {other} enough.")
        if kind is ProblemKind.NOT_RESTING:
            return _Finding(("goal", problem.obj), f"The {said} is not resting on the table.")
        if kind is ProblemKind.TOO_LITTLE_WIPING:
            slid = problem.amount_m or 0.0
            return _Finding(
                ("goal", problem.other or problem.obj),
                f"The {said} slid only {cm(slid)} cm over the {other}; wipe a longer path.",
            )
        if kind is ProblemKind.TOUCHED:
            hitters = [names.get(o) for o in problem.others]
            who = next((f"the {h}" for h in hitters if h is not None), "the arm")
            return _Finding(("hit", problem.obj), f"{who.capitalize()} hit the {said}.")
        if kind is ProblemKind.KNOCKED_OVER:
            return _Finding(("moved", problem.obj), f"The {said} was knocked over.")
        offset = np.asarray(problem.offset_xy_m or (0.0, 0.0))
        return _Finding(
            ("moved", problem.obj),
            f"The {said} was pushed {cm(float(np.linalg.norm(offset)))} cm "
            f"{_DIRECTION_WORDS[_direction_of(offset)]}.",
        )


@dataclass(frozen=True)
class _View:
    """One subtask's evidence: the parsed subtask, its objects by simulator name, the poses at
    the start and end of its motion, and what the judge saw."""

    subtask: Subtask
    obj: str | None
    target: str | None
    start: Mapping[str, GroundTruthPose]
    end: Mapping[str, GroundTruthPose]
    window: _Window
    held_now: set[str]
    names: Mapping[str, str]


def _concerns(problem: CheckProblem, subtask: Subtask, names: Mapping[str, str]) -> bool:
    """Whether a goal problem of the checker is this subtask's business."""
    said = names.get(problem.obj)
    other = names.get(problem.other or "")
    concerned = _CONCERNED_ACTIONS.get(problem.kind)
    if concerned is not None:
        if problem.kind is ProblemKind.WRONG_SHAPE:
            return subtask.action in concerned
        return subtask.action in concerned and subtask.object in (said, other)
    if subtask.action not in PLACING or subtask.action is Action.CARRY:
        return False
    return subtask.object == said and (
        problem.kind is ProblemKind.NOT_RESTING
        or other is None  # a place that is no object: any placement of the object aims there
        or subtask.target == other
    )


def _parse(text: str) -> Subtask | None:
    """The subtask judged, or None for a whole attempt at the task (the D/F ablation)."""
    try:
        subtask = parse_subtask(text)
    except SubtaskFormatError:
        return None
    return None if subtask.done else subtask


def _unique(findings: list[_Finding]) -> list[_Finding]:
    seen: set[tuple[str, str]] = set()
    kept = []
    for finding in findings:
        if finding.topic not in seen:
            seen.add(finding.topic)
            kept.append(finding)
    return kept
