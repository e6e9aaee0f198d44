"""What each kind of subtask should achieve, and what every subtask must avoid, as findings.

The rules read one subtask's evidence (``View``: the typed subtask, its objects, the poses before
and after, what the observer saw) and say what a person watching would: the gripper closed above
the object, the object landed off the target, the push tipped it over, the arm hit a bystander.
A rule judges the subtask's intent within the task: a push that tips over an object the task says
to knock over achieves it (``View.tip_wanted``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.arrays import FloatArray
from langmp.checkers.base import CheckProblem, ProblemKind
from langmp.ground_truth import GroundTruthPose
from langmp.policy.sim_judge.observer import Window
from langmp.policy.sim_judge.relations import Demands
from langmp.policy.sim_judge.wording import (
    DIRECTION_WORDS,
    MIN_MOVE_M,
    Finding,
    cm,
    corrections,
    direction_of,
    offset_words,
)
from langmp.policy.subtask import TABLE, Action, Relation, Subtask

UPRIGHT_MIN: Final = 0.9
"""An object stands when its up axis has at least this vertical component..."""
TIPPED_MAX: Final = 0.7
"""...and has tipped over when it has at most this one."""
CLOSED_ABOVE_M: Final = 0.005
"""Fingertips this far above an object's top when the gripper closed count as "above" it."""
MIN_WIPE_M: Final = 0.10
"""A wipe slides the tool at least this far over the surface."""
MIN_LIFT_M: Final = 0.03
NEAR_M: Final = 0.10
"""Beyond the two objects' edges, the farthest a placement "near" or "beside" may land."""
SUPPORT_MAX_M: Final = 0.06
"""A target this low (a plate, a bowl) is set upon (into); a taller one (a bottle, a box) is set
beside."""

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
    ProblemKind.NOT_LIFTED: frozenset({Action.PICK, Action.LIFT}),
    ProblemKind.WRONG_OBJECT_LIFTED: GRASPING | {Action.LIFT},
    ProblemKind.SHORT_MOVE: PLACING | PUSHING,
    ProblemKind.STILL_STANDING: frozenset({Action.KNOCK_OVER, *PUSHING}),
    ProblemKind.NOT_DONE: frozenset({Action.OPEN, Action.PULL, Action.ROTATE}),
    ProblemKind.WRONG_SHAPE: frozenset({Action.DRAW}),
    ProblemKind.TOO_LITTLE_STIRRING: frozenset({Action.STIR}),
}
"""Which subtasks a goal problem of the checker is about (placing problems: see ``concerns``).
A grasp is about holding: the task's own criteria (a plug out, a cap off) are no grasp's."""


@dataclass(frozen=True)
class View:
    """One subtask's evidence: the typed subtask, its objects by simulator name, the poses at
    the start and end of its motion, and what the judge saw."""

    subtask: Subtask
    obj: str | None
    target: str | None
    start: Mapping[str, GroundTruthPose]
    end: Mapping[str, GroundTruthPose]
    window: Window
    held_now: set[str]
    names: Mapping[str, str]
    tip_wanted: bool = False
    tcp_end_m: FloatArray | None = None
    """Where the tool point ended (None: not seen)."""
    """The task says to knock the subtask's object over, so a push that tips it is no fault."""


class SubtaskRules:
    """The per-subtask rules for objects of ``sizes_m`` (scene name -> size, m) and a gripper
    whose fingertips are ``finger_m`` below its tool point."""

    def __init__(self, sizes_m: Mapping[str, FloatArray], finger_m: float) -> None:
        self._sizes_m = sizes_m
        self._finger_m = finger_m

    def _top_m(self, name: str, pose: GroundTruthPose) -> float:
        return float(pose.position_m[2]) + float(self._sizes_m[name][2] * pose.up_axis[2])

    def _radius_m(self, name: str) -> float:
        return 0.5 * float(min(self._sizes_m[name][:2]))

    def findings(self, view: View) -> list[Finding]:
        """What went wrong with the subtask's own goal; nothing when it was achieved."""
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
                return [Finding(("goal", obj), f"The {said} is not in the gripper.")]
            if rise < MIN_LIFT_M:
                return [Finding(("goal", obj), f"The {said} rose only {cm(rise)} cm.")]
            return []
        if action in PLACING:
            return self._place(view)
        if action in PUSHING:
            return self._push(view)
        if action is Action.KNOCK_OVER:
            if float(view.end[obj].up_axis[2]) > TIPPED_MAX:
                return [Finding(("goal", obj), f"The {said} is still standing.")]
            return []
        if action is Action.WIPE:
            return self._wipe(view)
        if action is Action.RELEASE and obj in view.held_now:
            return [Finding(("goal", obj), f"The {said} is still in the gripper.")]
        return []

    def _grasp(self, view: View) -> list[Finding]:
        """A grasp is judged by whether the object ends held between the fingers (and, when the
        motion lifted, came up with them); the feedback says so."""
        obj = view.obj
        assert obj is not None
        said = view.names[obj]
        if obj in view.held_now:
            if view.subtask.action is Action.PICK:
                rise = float(view.end[obj].position_m[2] - view.start[obj].position_m[2])
                if rise < MIN_LIFT_M:
                    return [
                        Finding(
                            ("goal", obj),
                            f"The {said} is held but rose only {cm(rise)} cm; picking it "
                            f"means lifting it at least {cm(MIN_LIFT_M)} cm.",
                            ProblemKind.NOT_LIFTED,
                        )
                    ]
            return []
        topic = ("goal", obj)
        if not view.window.closings:
            return [
                Finding(topic, f"The gripper never closed on the {said}.", ProblemKind.NOT_LIFTED)
            ]
        closing = view.window.closings[-1]
        pose = closing.poses[obj]
        gap_m = float(closing.tcp_m[2]) - self._finger_m - self._top_m(obj, pose)
        if gap_m > CLOSED_ABOVE_M:
            return [
                Finding(
                    topic,
                    f"The gripper closed {cm(gap_m)} cm above the {said}. "
                    f"Grasp lower by {cm(gap_m)} cm.",
                    ProblemKind.NOT_LIFTED,
                )
            ]
        offset = closing.tcp_m[:2] - pose.position_m[:2]
        if not self._over(obj, pose, offset):
            return [
                Finding(
                    topic,
                    f"The gripper closed beside the {said}, {offset_words(offset)} its center.",
                    ProblemKind.NOT_LIFTED,
                )
            ]
        rose = 0.0 if view.tcp_end_m is None else float(view.tcp_end_m[2] - closing.tcp_m[2])
        if rose >= MIN_LIFT_M:
            text = (
                f"The gripper closed on the {said} and rose {cm(rose)} cm, but the {said} did not "
                "stay between its fingers; a grasp must end with it held there."
            )
        else:
            text = (
                f"The gripper closed on the {said} but does not hold it between its fingers; "
                "a grasp must end with it held there."
            )
        return [Finding(topic, text, ProblemKind.NOT_LIFTED)]

    def _over(self, name: str, pose: GroundTruthPose, offset_xy_m: FloatArray) -> bool:
        """Whether a point ``offset_xy_m`` from the object's center lies over its footprint."""
        yaw = pose.yaw_rad
        along = float(offset_xy_m[0] * np.cos(yaw) + offset_xy_m[1] * np.sin(yaw))
        across = float(-offset_xy_m[0] * np.sin(yaw) + offset_xy_m[1] * np.cos(yaw))
        half = 0.5 * self._sizes_m[name][:2]
        return abs(along) <= half[0] and abs(across) <= half[1]

    def _place(self, view: View) -> list[Finding]:
        obj, target, subtask = view.obj, view.target, view.subtask
        assert obj is not None
        said = view.names[obj]
        topic = ("goal", obj)
        keeps_holding = subtask.action is Action.CARRY
        if keeps_holding and obj not in view.held_now:
            return [Finding(topic, f"The {said} fell out of the gripper.")]
        if not keeps_holding and obj in view.held_now:
            return [Finding(topic, f"The {said} is still in the gripper.")]
        if target is None:
            return []
        there = view.names[target]
        offset = view.end[obj].position_m[:2] - view.end[target].position_m[:2]
        distance = float(np.linalg.norm(offset))
        relation = subtask.relation
        verb = "Carry it" if keeps_holding else "Release it"
        landed = "is" if keeps_holding else "landed"
        edges_m = self._radius_m(target) + self._radius_m(obj)
        if relation is None and float(self._sizes_m[target][2]) <= SUPPORT_MAX_M:
            # onto (into) a low support: the object's center over the support's footprint
            if self._over(target, view.end[target], offset):
                return []
            text = f"The {said} {landed} {offset_words(offset)} the {there}'s center."
            return [
                Finding(topic, " ".join([text, *corrections(offset, verb)]), ProblemKind.OFF_TARGET)
            ]
        if relation is None:
            # to a solid object: beside it, on the table, as the checkers' "near" has it
            if not keeps_holding and self._top_m(target, view.end[target]) < float(
                view.end[obj].position_m[2]
            ):
                return [
                    Finding(
                        topic,
                        f"The {said} {landed} on top of the {there}; set it down on the table "
                        f"beside the {there}.",
                        ProblemKind.NOT_RESTING,
                    )
                ]
            if distance <= edges_m + NEAR_M:
                return []
            return [
                Finding(
                    topic,
                    f"The {said} {landed} {cm(distance - edges_m)} cm from the {there}'s edge; "
                    f"set it down beside the {there}, within {cm(NEAR_M)} cm of it.",
                    ProblemKind.OFF_TARGET,
                )
            ]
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
            Finding(
                topic,
                f"The {said} {landed} {offset_words(offset)} the {there}'s center, not {where} "
                f"the {there}.",
                ProblemKind.OFF_TARGET,
            )
        ]

    def _push(self, view: View) -> list[Finding]:
        obj, subtask = view.obj, view.subtask
        assert obj is not None
        said = view.names[obj]
        topic = ("goal", obj)
        before, after = view.start[obj], view.end[obj]
        if float(before.up_axis[2]) >= UPRIGHT_MIN and float(after.up_axis[2]) <= TIPPED_MAX:
            if view.tip_wanted:
                return []  # the push did what the task wants of this object
            return [
                Finding(
                    topic,
                    f"The {said} tipped over instead of sliding. Push it lower and slower.",
                    ProblemKind.KNOCKED_OVER,
                )
            ]
        moved = after.position_m[:2] - before.position_m[:2]
        direction = subtask.direction
        if direction is not None:
            along = float(moved @ direction.unit_xy)
            if along >= MIN_MOVE_M:
                return []
            if float(np.linalg.norm(moved)) < MIN_MOVE_M:
                return [Finding(topic, f"The {said} did not move.", ProblemKind.SHORT_MOVE)]
            return [
                Finding(
                    topic,
                    f"The {said} slid {cm(float(np.linalg.norm(moved)))} cm "
                    f"{DIRECTION_WORDS[direction_of(moved)]} instead of "
                    f"{DIRECTION_WORDS[direction]}.",
                    ProblemKind.SHORT_MOVE,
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
                return [
                    Finding(
                        topic,
                        f"The {said} did not get closer to the {there}.",
                        ProblemKind.SHORT_MOVE,
                    )
                ]
            return []
        # a pull may as well go up (a tissue out of its box): it moved if it went anywhere
        shift = after.position_m - before.position_m
        if float(np.linalg.norm(shift if subtask.action is Action.PULL else moved)) < MIN_MOVE_M:
            return [Finding(topic, f"The {said} did not move.", ProblemKind.SHORT_MOVE)]
        return []

    def _wipe(self, view: View) -> list[Finding]:
        """``WIPE(sponge)`` wipes with the held sponge (the target, or the table, is wiped);
        ``WIPE(plate)`` wipes the plate with what the gripper holds."""
        obj = view.obj
        assert obj is not None
        held = view.window.held_at_start | view.window.held_ever
        if obj in held:
            tool, surface = obj, view.target or TABLE
        else:
            tools = sorted(held - {obj})
            if not tools:
                there = view.names[obj]
                return [
                    Finding(
                        ("goal", obj),
                        f"The gripper held nothing while wiping the {there}.",
                        ProblemKind.TOO_LITTLE_WIPING,
                    )
                ]
            tool, surface = tools[0], obj
        there = "table" if surface == TABLE else view.names[surface]
        slid = view.window.slid_m.get((tool, surface), 0.0)
        if slid >= MIN_WIPE_M:
            return []
        said = view.names[tool]
        if slid < 0.005:
            text = f"The {said} never touched the {there}. Wipe lower by 1 cm."
        else:
            text = f"The {said} slid only {cm(slid)} cm over the {there}; wipe a longer path."
        return [Finding(("goal", obj), text, ProblemKind.TOO_LITTLE_WIPING)]


def collisions(
    window: Window, involved: set[str], names: Mapping[str, str], demands: Demands
) -> list[Finding]:
    """What the arm, or what it carried, hit that the subtask is not about (``involved``): with
    a checker, only what it says nothing may touch (a hit that moved something is a bystander's
    finding); without one, every hit."""

    def counts(obj: str) -> bool:
        return obj not in involved and (not demands.checked or obj in demands.must_not_touch)

    found = [
        Finding(("hit", obj), f"The arm hit the {names[obj]}.", ProblemKind.TOUCHED)
        for obj in sorted(window.arm_touched)
        if counts(obj)
    ]
    found += [
        Finding(
            ("hit", other), f"The {names[carried]} hit the {names[other]}.", ProblemKind.TOUCHED
        )
        for carried, other in sorted(window.carried_touched)
        if counts(other)
    ]
    return found


def bystanders(
    window: Window,
    end: Mapping[str, GroundTruthPose],
    involved: set[str],
    names: Mapping[str, str],
    demands: Demands,
) -> list[Finding]:
    """Objects the subtask is not about that the robot knocked over or pushed away: only those it
    (or what it moved) touched, as a scene script moves objects too; with a checker, only those
    it says must stay, beyond the shift it allows."""
    start = window.start or dict(end)
    found = []
    for obj in sorted(set(end) - involved):
        if obj not in window.disturbed:
            continue
        if demands.checked and obj not in demands.must_stay_m:
            continue
        before, after = start[obj], end[obj]
        if float(before.up_axis[2]) >= UPRIGHT_MIN and float(after.up_axis[2]) <= TIPPED_MAX:
            found.append(
                Finding(
                    ("moved", obj), f"The {names[obj]} was knocked over.", ProblemKind.KNOCKED_OVER
                )
            )
            continue
        shift = after.position_m[:2] - before.position_m[:2]
        allowed_m = max(MIN_MOVE_M, demands.must_stay_m.get(obj, 0.0))
        if float(np.linalg.norm(shift)) > allowed_m:
            found.append(
                Finding(
                    ("moved", obj),
                    f"The {names[obj]} was pushed {cm(float(np.linalg.norm(shift)))} cm "
                    f"{DIRECTION_WORDS[direction_of(shift)]}.",
                    ProblemKind.MOVED,
                )
            )
    return found


def is_goal(problem: CheckProblem) -> bool:
    """Whether a problem of the checker is about a goal (not a bystander or a hit)."""
    return problem.kind in _GOAL_PROBLEMS


def concerns(problem: CheckProblem, subtask: Subtask, names: Mapping[str, str]) -> bool:
    """Whether a problem of the checker is about a goal, and that goal this subtask's business."""
    if problem.kind not in _GOAL_PROBLEMS:
        return False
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
