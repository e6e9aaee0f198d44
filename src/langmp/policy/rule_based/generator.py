"""The rule-based planner's generator: geometric paths fitted to DMP weights.

For each subtask it builds a path from what perception reports (object centers, top heights,
sizes, yaws, the gripper's pose and what it holds): approach from above, lift over whatever lies
on the way, descend; circles for wiping and stirring; strokes for drawing; pushes from behind.
The path ends exactly at the DMP goal anchored at the subtask's goal object, and
``langmp.dmp.fit_weights`` turns it into the weights W. Nothing here reads simulator state.

On a retry it applies what ``feedback.interpret_feedback`` understood of the judge's words
(lower, higher, shift left/right/forward/back, more clearance after a collision); feedback it
does not understand gets the generic retry: grasp a little lower, clear obstacles a little
higher, the two corrections a judge most often asks for.
"""

from __future__ import annotations

from langmp.dmp import CartesianDMP, Orientation
from langmp.errors import PlanningError
from langmp.policy.calls import CallListener, PolicyCall, notify
from langmp.policy.generator import GenerationRequest, MotionPlan, SequenceRequest, plan_summary
from langmp.policy.rule_based.decomposer import compile_task
from langmp.policy.rule_based.feedback import interpret_feedback
from langmp.policy.rule_based.fitting import fit_motion
from langmp.policy.rule_based.motions.context import arm_state
from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
from langmp.robot import RobotDescription


class RuleBasedGenerator:
    """The rule-based planner's pi_G: no model, no key, only the scene perception reports and
    the robot's description (table height, tool geometry, envelope floor)."""

    def __init__(
        self,
        dmp: CartesianDMP = CartesianDMP(),
        *,
        description: RobotDescription = TABLETOP_DESCRIPTION,
        on_call: CallListener | None = None,
        orientation: Orientation = Orientation.EULER,
    ) -> None:
        self.dmp = dmp
        self.description = description
        self.on_call = on_call
        self.orientation = orientation

    @property
    def name(self) -> str:
        return "rule-based planner"

    def generate(self, request: GenerationRequest) -> MotionPlan:
        subtask = request.subtask
        if subtask.done:
            raise PlanningError("cannot generate a motion for 'done'")
        motion = fit_motion(
            subtask,
            request.scene,
            arm_state(request.scene),
            self.dmp,
            interpret_feedback(request.feedback),
            self.description,
            self.orientation,
        )
        notify(
            self.on_call,
            PolicyCall("generator", self.name, f"{subtask.text}: {plan_summary(motion.plan)}"),
        )
        return motion.plan

    def generate_sequence(self, request: SequenceRequest) -> tuple[MotionPlan, ...]:
        """Decomposer-free: compile the task and chain the motions from the first scene only."""
        subtasks = compile_task(request.task, request.scene)
        arm = arm_state(request.scene)
        correction = interpret_feedback(request.feedback)
        plans = []
        for subtask in subtasks:
            motion = fit_motion(
                subtask,
                request.scene,
                arm,
                self.dmp,
                correction,
                self.description,
                self.orientation,
            )
            plans.append(motion.plan)
            arm = motion.end_state
        notify(
            self.on_call,
            PolicyCall(
                "generator", self.name, f"{len(plans)} DMPs: " + ", ".join(p.label for p in plans)
            ),
        )
        return tuple(plans)
