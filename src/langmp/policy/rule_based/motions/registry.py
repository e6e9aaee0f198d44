"""Which rule-based motion builds the path of each ``Action``."""

from __future__ import annotations

from collections.abc import Callable
from typing import Final

from langmp.errors import PlanningError
from langmp.policy.rule_based.motions.articulated import open_close, press
from langmp.policy.rule_based.motions.context import BuiltPath, MotionContext
from langmp.policy.rule_based.motions.pick_place import grasp, lift, place, release
from langmp.policy.rule_based.motions.push import knock_over, push
from langmp.policy.rule_based.motions.rotate import rotate
from langmp.policy.rule_based.motions.strokes import circles, draw
from langmp.policy.subtask import Action, UnknownVerb

Builder = Callable[[MotionContext], BuiltPath]
ACTION_BUILDERS: dict[Action, Builder] = {
    Action.GRASP: grasp,
    Action.PICK: grasp,
    Action.LIFT: lift,
    Action.PLACE: place,
    Action.PUT: place,
    Action.MOVE: place,
    Action.CARRY: place,
    Action.DROP: place,
    Action.INSERT: place,
    Action.HANG: place,
    Action.WIPE: lambda ctx: circles(ctx, stir=False),
    Action.STIR: lambda ctx: circles(ctx, stir=True),
    Action.PUSH: lambda ctx: push(ctx, slide=False),
    Action.SLIDE: lambda ctx: push(ctx, slide=True),
    Action.KNOCK_OVER: knock_over,
    Action.PRESS: press,
    Action.OPEN: lambda ctx: open_close(ctx, open_=True),
    Action.CLOSE: lambda ctx: open_close(ctx, open_=False),
    Action.DRAW: draw,
    Action.RELEASE: release,
    Action.ROTATE: rotate,
}
GRASPS: Final = frozenset({Action.GRASP, Action.PICK})


def builder_for(action: Action | UnknownVerb) -> Builder:
    """The path builder for an action; ``PlanningError`` listing the known ones otherwise."""
    if isinstance(action, Action) and action in ACTION_BUILDERS:
        return ACTION_BUILDERS[action]
    raise PlanningError(
        f"the rule-based planner has no motion for action {str(action)!r}; it knows "
        + ", ".join(sorted(ACTION_BUILDERS))
    )
