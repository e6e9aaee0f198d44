"""The rule-based planner's decomposer: instruction grammar to a list of template subtasks.

``compile_task`` parses the instruction (``grammar.parser.parse_instruction``), resolves every
reference against the perceived scene, and expands each clause into subtasks: a pick becomes
GRASP then LIFT, a put becomes GRASP then PLACE(a) TO (b), a wipe becomes GRASP(tool),
CARRY(tool) TO (surface), WIPE(surface), and so on. ``RuleBasedDecomposer`` hands them out one
per call, like a model would, and says ``done`` after the last.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np

from langmp.errors import PlanningError
from langmp.perception.scene import SceneObject, SceneState
from langmp.policy.calls import CallListener, PolicyCall, notify
from langmp.policy.decomposer import DecompositionRequest
from langmp.policy.rule_based.desk import desk_subtasks, is_desk
from langmp.policy.rule_based.grammar.intent import Intent, Reference, is_group, is_table
from langmp.policy.rule_based.grammar.lexicon import (
    DRAWING_TOOLS,
    STIRRING_TOOLS,
    SURFACES,
    WIPING_TOOLS,
    Superlative,
    Verb,
)
from langmp.policy.rule_based.grammar.parser import parse_instruction
from langmp.policy.rule_based.grammar.references import UnresolvedReferenceError, find_tool, resolve
from langmp.policy.rule_based.grasp import HANG_REFUSAL
from langmp.policy.subtask import (
    TABLE,
    Action,
    Direction,
    Qualifier,
    Relation,
    Shape,
    Subtask,
    done_subtask,
)

_PLACE_ACTIONS: Final[dict[Verb, Action]] = {
    Verb.PLACE: Action.PLACE,
    Verb.MOVE: Action.PLACE,
    Verb.DROP: Action.DROP,
    Verb.INSERT: Action.INSERT,
    Verb.HANG: Action.HANG,
}
_VERB_ACTIONS: Final[dict[Verb, Action]] = {
    Verb.PUSH: Action.PUSH,
    Verb.SLIDE: Action.SLIDE,
    Verb.WIPE: Action.WIPE,
    Verb.STIR: Action.STIR,
}
_TABLE_SIDES: Final[dict[Superlative, Relation]] = {
    Superlative.LEFTMOST: Relation.LEFT_OF,
    Superlative.RIGHTMOST: Relation.RIGHT_OF,
    Superlative.NEAREST: Relation.FRONT_OF,
    Superlative.FARTHEST: Relation.BEHIND,
}
"""The part of the table a destination names ("the left of the table"), as the relation of
``PLACE_LEFT_OF(x) TO (table)``; the middle (or no part) is its center."""


@dataclass
class _Compiler:
    scene: SceneState
    plan: list[Subtask]
    held: str | None
    previous: SceneObject | None = None

    def resolve(
        self, reference: Reference | None, what: str, exclude: tuple[str, ...] = ()
    ) -> SceneObject:
        if reference is None:
            if self.previous is not None:
                return self.previous
            raise PlanningError(f"the instruction does not say which {what}")
        found = resolve(reference, self.scene, previous=self.previous, exclude=exclude)
        return found

    def add(
        self,
        action: Action,
        obj: str,
        target: str | None = None,
        reason: str = "",
        qualifier: Qualifier | None = None,
    ) -> None:
        self.plan.append(Subtask(action, obj, target, reason=reason, qualifier=qualifier))

    def ensure_held(self, obj: SceneObject) -> None:
        if self.held == obj.name:
            last = self.plan[-1] if self.plan else None
            if last is not None and last.action is Action.LIFT and last.object == obj.name:
                self.plan.pop()  # a later move replaces the lift
            return
        self.add(Action.GRASP, obj.name, reason=f"grasp the {obj.name} from above")
        self.held = obj.name

    def tool(
        self, reference: Reference | None, names: tuple[str, ...], exclude: str
    ) -> SceneObject | None:
        if reference is not None:
            return self.resolve(reference, "tool", exclude=(exclude,))
        if self.held is not None:
            return self.scene.get(self.held)
        found = find_tool(self.scene, names)
        return None if found is None or found.name == exclude else found

    def clause(self, intent: Intent) -> None:
        verb = intent.verb
        if verb is Verb.DRAW:
            self.draw(intent)
            return
        if verb is Verb.WIPE and intent.obj is not None and set(intent.obj.words) & SURFACES:
            tool = self.tool(intent.tool, WIPING_TOOLS, "")
            if tool is None:
                raise PlanningError(
                    "there is nothing to wipe with (no sponge or towel) in the scene"
                )
            self.ensure_held(tool)
            self.add(Action.WIPE, tool.name, reason=f"wipe the table with the {tool.name}")
            self.previous = tool
            return
        if verb is Verb.HANG and intent.destination is None:  # else the generator refuses HANG
            raise PlanningError(HANG_REFUSAL)
        obj = self.resolve(intent.obj, "object")
        self.previous = obj
        moves_a_way = verb in _PLACE_ACTIONS and intent.destination is None
        if moves_a_way and intent.direction is not None:
            # "move the pan to the left": along the table that way, not up
            self.add(
                Action.PUSH,
                obj.name,
                reason=f"{verb} the {obj.name} {intent.direction.name.lower()} along the table",
                qualifier=intent.direction,
            )
        elif verb is Verb.PICK or moves_a_way:
            self.ensure_held(obj)
            self.add(Action.LIFT, obj.name, reason=f"lift the {obj.name} off the table")
        elif verb in _PLACE_ACTIONS:
            place, relation = self.destination(intent, obj)
            self.ensure_held(obj)
            self.add(
                Action.PLACE if relation is not None else _PLACE_ACTIONS[verb],
                obj.name,
                place,
                f"carry the {obj.name} over to the {place}",
                relation,
            )
            self.held = None
        elif verb in (Verb.PUSH, Verb.SLIDE):
            action = _VERB_ACTIONS[verb]
            if intent.destination is not None:
                target = self.resolve(intent.destination, "destination", exclude=(obj.name,))
                self.add(
                    action, obj.name, target.name, f"{verb} the {obj.name} toward the {target.name}"
                )
            else:
                direction = intent.direction or Direction.FORWARD
                self.add(
                    action,
                    obj.name,
                    reason=f"{verb} the {obj.name} {direction.name.lower()}",
                    qualifier=direction,
                )
        elif verb in (Verb.WIPE, Verb.STIR):
            names = WIPING_TOOLS if verb is Verb.WIPE else STIRRING_TOOLS
            tool = self.tool(intent.tool, names, obj.name)
            if tool is None:
                self.add(
                    _VERB_ACTIONS[verb], obj.name, reason=f"{verb} the {obj.name} with the gripper"
                )
                return
            self.ensure_held(tool)
            self.add(Action.CARRY, tool.name, obj.name, f"bring the {tool.name} to the {obj.name}")
            self.add(_VERB_ACTIONS[verb], obj.name, reason=f"{verb} the {obj.name} in circles")
        elif verb is Verb.KNOCK_OVER:
            self.add(Action.KNOCK_OVER, obj.name, reason=f"push the {obj.name} over near its top")
        elif verb is Verb.OPEN:
            self.ensure_held(obj)
            self.add(Action.OPEN, obj.name, reason=f"pull the {obj.name} open")
            self.held = None
        elif verb is Verb.CLOSE:
            self.add(Action.CLOSE, obj.name, reason=f"push the {obj.name} closed")
        elif verb is Verb.PRESS:
            self.add(Action.PRESS, obj.name, reason=f"press down on the {obj.name}")
        else:  # pragma: no cover - every verb of the grammar is handled above
            raise PlanningError(f"the rule-based planner cannot {verb} yet")

    def destination(self, intent: Intent, obj: SceneObject) -> tuple[str, Relation | None]:
        """Where a put or move takes ``obj``: an object (beside it, for a relation), a part of
        the table (``TABLE``), or beside the nearest of the others ("to the others")."""
        reference = intent.destination
        if is_table(reference):
            assert reference is not None
            sides = [_TABLE_SIDES[q] for q in reference.qualifiers if q in _TABLE_SIDES]
            return TABLE, sides[0] if sides else None
        if is_group(reference):
            here = obj.position_m[:2]
            others = [o for o in self.scene.objects if o.name != obj.name]
            if not others:
                raise PlanningError(f"there are no other objects to bring the {obj.name} to")
            nearest = min(others, key=lambda o: float(np.linalg.norm(o.position_m[:2] - here)))
            return nearest.name, Relation.NEAR
        target = self.resolve(reference, "destination", exclude=(obj.name,))
        return target.name, intent.relation.relation if intent.relation is not None else None

    def draw(self, intent: Intent) -> None:
        if intent.closed_gripper:
            raise PlanningError(
                "the rule-based planner draws only with a held marker or pen, not with the "
                "closed gripper; use a model with --decomposer MODEL"
            )
        tool = self.tool(intent.tool, DRAWING_TOOLS, "")
        if tool is None:
            raise PlanningError("there is nothing to draw with (no marker or pen) in the scene")
        self.ensure_held(tool)
        shape = intent.shape or Shape.CIRCLE
        surface: SceneObject | None = None
        if intent.destination is not None and not set(intent.destination.words) & SURFACES:
            surface = self.resolve(intent.destination, "surface", exclude=(tool.name,))
        if surface is not None:
            self.add(
                Action.CARRY,
                tool.name,
                surface.name,
                f"bring the {tool.name} over the {surface.name}",
            )
            self.add(Action.DRAW, surface.name, reason=f"draw a {shape.lower()}", qualifier=shape)
        else:
            self.add(
                Action.DRAW,
                tool.name,
                reason=f"draw a {shape.lower()} on the table",
                qualifier=shape,
            )
        self.previous = tool


def compile_task(task: str, scene: SceneState) -> tuple[Subtask, ...]:
    """Every subtask of ``task`` in this scene, in order; ``PlanningError`` if it cannot."""
    if is_desk(scene) and (planned := desk_subtasks(task, scene)) is not None:
        return planned
    intents = parse_instruction(task)
    compiler = _Compiler(scene, [], scene.held_object)
    for intent in intents:
        try:
            compiler.clause(intent)
        except UnresolvedReferenceError as error:
            raise PlanningError(f"cannot plan {task!r}: {error}") from None
    if not compiler.plan:
        raise PlanningError(f"nothing to do for {task!r}")
    return tuple(compiler.plan)


class RuleBasedDecomposer:
    """The rule-based planner's pi_D: compiles the task once, then hands out one subtask per call.

    The plan is compiled on the first call of a task (no subtasks done) from that scene, and
    again whenever the subtasks moved past stop matching it. An exhausted subtask counts as
    moved past (Algorithm 1's Pi): the planner goes on to the next one and never proposes it
    again.
    """

    def __init__(self, *, on_call: CallListener | None = None) -> None:
        self.on_call = on_call
        self._task: str | None = None
        self._plan: tuple[Subtask, ...] = ()

    @property
    def name(self) -> str:
        return "rule-based planner"

    def next_subtask(self, request: DecompositionRequest) -> Subtask:
        done = request.moved_past
        stale = (
            self._task != request.task
            or not done
            or len(done) > len(self._plan)
            or any(a.text != b.text for a, b in zip(done, self._plan, strict=False))
        )
        if stale:
            self._task = request.task
            self._plan = (
                compile_task(request.task, request.scene)
                if not done
                else (
                    *done,
                    *compile_task(request.task, request.scene)[len(done) :],
                )
            )
        if len(done) >= len(self._plan):
            subtask = done_subtask("every subtask of the plan is done")
        else:
            subtask = self._plan[len(done)]
            missing = [
                n
                for n in (subtask.object, subtask.target)
                if n and n != TABLE and n not in request.scene.names
            ]
            if missing:
                raise PlanningError(
                    f"the plan's next subtask {subtask.text} names {', '.join(missing)}, which "
                    f"perception no longer sees; objects are: {', '.join(request.scene.names)}"
                )
        notify(self.on_call, PolicyCall("decomposer", self.name, subtask.text))
        return subtask
