"""The checker-only reads of ``langmp.ground_truth.GroundTruthRobot`` on a MuJoCo ``World``:
true object poses, contacts, joints, lights and traces. ``SimRobot`` has them through this base,
so its own module is the robot the policy sees; the policy must never call these."""

from __future__ import annotations

from langmp.arrays import FloatArray
from langmp.ground_truth import GroundTruthContact, GroundTruthPose
from langmp.sim.world import World


class WorldGroundTruth:
    """``ground_truth_*`` of ``world`` (set by the robot that has these)."""

    world: World

    def ground_truth_object_poses(self) -> dict[str, GroundTruthPose]:
        """True object poses by name. For task checkers only: the policy must use perception."""
        return self.world.object_poses()

    def ground_truth_contacts(self) -> tuple[GroundTruthContact, ...]:
        """Contacts active now, by entity name. For task checkers only."""
        return self.world.active_contacts()

    def ground_truth_time_s(self) -> float:
        return float(self.world.time_s)

    def ground_truth_joint_value(self, joint: str) -> float:
        """True value of an articulated object's joint (``"<object>/cap_hinge"``,
        ``"<object>/plug_slide"``). For task checkers only."""
        return self.world.joint_value(joint)

    def ground_truth_light_on(self, light: str) -> bool:
        """Whether the desk's LED or light bulb named ``light`` is lit
        (``langmp.sim.objects.desk``)."""
        return self.world.light_on(light)

    def ground_truth_traces(self) -> dict[str, FloatArray]:
        """Where marker tips and the gripper pads touched the table. For task checkers only."""
        return self.world.traces()
