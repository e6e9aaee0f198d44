"""What the simulator judge sees of one attempt's motion, through the robot's tick hook.

Every ``SAMPLE_S`` of simulated time it notes where the gripper closed, what the arm and what it
carried touched, and how far objects slid over each other; ``MotionObserver.take_window`` hands
that over at the verdict and starts a new window.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Final, Protocol, runtime_checkable

import numpy as np

from langmp.arrays import FloatArray
from langmp.checkers.touch import RESTING_ON
from langmp.ground_truth import GroundTruthPose, GroundTruthRobot
from langmp.perception.describe import GRIPPER_CLOSED_THRESHOLD
from langmp.perception.pipeline import PerceptionConfig
from langmp.robot import EndEffectorState

SAMPLE_S: Final = 0.01
"""How often the judge looks, in simulated seconds."""
FINGERS: Final = frozenset({"panda_left_finger", "panda_right_finger"})
"""The gripper's two fingers, as the simulator's contacts name them."""
TABLE: Final = "table"


@runtime_checkable
class ObservedRobot(GroundTruthRobot, Protocol):
    """A simulated robot the judge can watch: ground truth plus its measured end effector."""

    def end_effector_state(self) -> EndEffectorState: ...


@dataclass(frozen=True)
class Closing:
    """The gripper's command crossed to closed with the tool point at ``tcp_m``."""

    tcp_m: FloatArray
    poses: Mapping[str, GroundTruthPose]


@dataclass
class Window:
    """What the judge saw since its last verdict (one attempt's motion)."""

    start: dict[str, GroundTruthPose] | None = None
    held_at_start: frozenset[str] = frozenset()
    held_ever: set[str] = field(default_factory=set)
    closings: list[Closing] = field(default_factory=list)
    arm_touched: set[str] = field(default_factory=set)
    carried_touched: set[tuple[str, str]] = field(default_factory=set)
    slid_m: dict[tuple[str, str], float] = field(default_factory=dict)
    last_xy: dict[str, FloatArray] = field(default_factory=dict)
    in_contact: set[tuple[str, str]] = field(default_factory=set)
    closed: bool | None = None
    disturbed: set[str] = field(default_factory=set)
    """Objects the robot moved: touched by it, or by something it moved (a scene script moves
    objects too, and those are no doing of the robot's)."""


@dataclass(frozen=True)
class Contacts:
    """The contacts active now: objects touching the robot, those between both fingers, pairs
    of objects touching each other (both orders, ``TABLE`` for the table top)."""

    robot: frozenset[str]
    pinched: frozenset[str]
    pairs: frozenset[tuple[str, str]]


class MotionObserver:
    """Watches ``robot``'s scene objects (``labels``' keys) from attachment until ``close``."""

    def __init__(self, robot: ObservedRobot, labels: Mapping[str, str]) -> None:
        self.robot = robot
        self._objects = labels
        self._min_held_width_m = PerceptionConfig().min_held_width_m
        self._window = Window()
        robot.add_tick_listener(self._sample, SAMPLE_S)

    def close(self) -> None:
        """Stop watching the robot."""
        self.robot.remove_tick_listener(self._sample)

    def take_window(self) -> Window:
        """What was seen since the last call; the next window starts empty."""
        window, self._window = self._window, Window()
        return window

    def held(self, contacts: Contacts) -> set[str]:
        """Objects the gripper holds now: closed on them, either between both fingers or with the
        fingers stopped apart and touching them (a thin tissue squeezes the fingers together)."""
        state = self.robot.end_effector_state()
        if state.gripper_command < GRIPPER_CLOSED_THRESHOLD:
            return set()
        if state.gripper_width_m < self._min_held_width_m:
            return set(contacts.pinched)
        return set(contacts.robot)

    def touching(self) -> Contacts:
        """The contacts active now among the robot, the scene objects and the table."""
        objects = self._objects
        robot: set[str] = set()
        by_finger: dict[str, set[str]] = {}
        pairs: set[tuple[str, str]] = set()
        for contact in self.robot.ground_truth_contacts():
            a, b = contact.entity_a, contact.entity_b
            if a in RESTING_ON or b in RESTING_ON:
                other = b if a in RESTING_ON else a
                if other in objects:
                    pairs.update({(other, TABLE), (TABLE, other)})
                continue
            if a in objects and b in objects:
                pairs.update({(a, b), (b, a)})
            elif a in objects or b in objects:
                obj, link = (a, b) if a in objects else (b, a)
                robot.add(obj)
                if link in FINGERS:
                    by_finger.setdefault(obj, set()).add(link)
        pinched = frozenset(o for o, fingers in by_finger.items() if fingers == FINGERS)
        return Contacts(frozenset(robot), pinched, frozenset(pairs))

    def _sample(self, robot: object) -> None:
        window = self._window
        poses = self.robot.ground_truth_object_poses()
        contacts = self.touching()
        held = self.held(contacts)
        if window.start is None:
            window.start = dict(poses)
            window.held_at_start = frozenset(held)
        window.held_ever |= held
        state = self.robot.end_effector_state()
        closed = state.gripper_command >= GRIPPER_CLOSED_THRESHOLD
        if closed and window.closed is False:
            window.closings.append(Closing(state.position_m.copy(), dict(poses)))
        window.closed = closed
        window.arm_touched |= contacts.robot
        window.disturbed |= contacts.robot
        grown = True
        while grown:
            reached = {b for a, b in contacts.pairs if a in window.disturbed and b in poses}
            grown = not reached <= window.disturbed
            window.disturbed |= reached
        for carried in held:
            window.carried_touched |= {
                (carried, other) for c, other in contacts.pairs if c == carried and other in poses
            }
        for mover, surface in contacts.pairs:
            if mover not in poses:
                continue
            xy = poses[mover].position_m[:2].copy()
            if (mover, surface) in window.in_contact and mover in window.last_xy:
                step = float(np.linalg.norm(xy - window.last_xy[mover]))
                window.slid_m[(mover, surface)] = window.slid_m.get((mover, surface), 0.0) + step
        window.in_contact = set(contacts.pairs)
        window.last_xy = {n: p.position_m[:2].copy() for n, p in poses.items()}
