"""``--robot module:factory``: bring your own arm or simulator without forking langmp.

The factory is a callable in an importable module, ``factory(scene: SceneSpec) -> Robot``. It
gets the scene ``--scene`` names (a simulator builds it; a real arm's driver may ignore it) and
returns an object implementing ``langmp.robot.Robot``; if it also implements
``langmp.ground_truth.GroundTruthRobot``, a built-in scene's checker scores the run.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

from langmp.errors import InvalidInputError
from langmp.robot import Robot
from langmp.sim.scene_spec import SceneSpec

RobotFactory = Callable[[SceneSpec], Robot[Any]]


def load_robot_factory(text: str) -> RobotFactory:
    """Import ``module:factory`` and check that it is callable."""
    module_name, sep, attribute = text.strip().partition(":")
    if not sep or not module_name or not attribute:
        raise InvalidInputError(
            f"--robot {text!r} is not 'module:factory', for example "
            "'langmp.pybullet:PyBulletRobot' or 'my_lab.franka:connect'"
        )
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise InvalidInputError(
            f"--robot {text!r}: cannot import {module_name!r}: {error}"
        ) from None
    factory: object = module
    for part in attribute.split("."):
        factory = getattr(factory, part, None)
        if factory is None:
            raise InvalidInputError(f"--robot {text!r}: {module_name!r} has no {attribute!r}")
    if not callable(factory):
        raise InvalidInputError(f"--robot {text!r}: {attribute!r} is not callable")
    return factory


def make_robot(factory: RobotFactory, scene: SceneSpec, text: str) -> Robot[Any]:
    """Call the factory and check that what it returns is a ``Robot``."""
    robot = factory(scene)
    missing = [
        name
        for name in (
            "description",
            "observe",
            "execute",
            "snapshot",
            "restore",
            "end_effector_state",
            "add_frame_listener",
            "control_rate_hz",
        )
        if not hasattr(robot, name)
    ]
    if missing:
        close = getattr(robot, "close", None)
        if callable(close):
            close()
        raise InvalidInputError(
            f"--robot {text!r} returned a {type(robot).__name__}, which lacks "
            f"{', '.join(missing)} of langmp.robot.Robot"
        )
    return robot
