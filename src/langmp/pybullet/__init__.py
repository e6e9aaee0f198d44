"""A second backend: the Franka Panda of ``pybullet_data`` in PyBullet (``langmp[pybullet]``).

``PyBulletRobot(scene)`` builds the same ``SceneSpec`` as the MuJoCo tabletop and implements
``langmp.robot.Robot`` and ``langmp.ground_truth.GroundTruthRobot``, so the agent, perception
(``SimSegmentationDetector``) and the task checkers run on it unchanged.
"""

from langmp.pybullet.robot import PyBulletRobot, PyBulletSnapshot

__all__ = ["PyBulletRobot", "PyBulletSnapshot"]
