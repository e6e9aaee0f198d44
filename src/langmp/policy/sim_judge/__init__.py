"""The simulator judge (scripted): a human observer's feedback, from ground truth and the checker.

The paper's judge is a person watching the robot. ``SimJudge`` stands in for that person on a
simulated robot: it watches the motion through the robot's tick hook (``observer``) and, after
each subtask, says what a person would see (``rules``), in words and whole centimeters
(``wording``): "the gripper closed 3 cm above the box", "the box landed 12 cm left of the
plate's center", "the arm hit the bottle". Objects are called as the scene description calls
them (``number_duplicates``: labels, numbered left to right). Where the task's checker has a part
about a subtask's goal (``relations``), that part's relation and tolerance decide the subtask, so
the judge accepts every outcome the checker accepts for that step. Its name says it is scripted,
so every record and table that uses it says so.
"""

from langmp.policy.sim_judge.judge import SIM_JUDGE_NAME, SimJudge
from langmp.policy.sim_judge.observer import ObservedRobot

__all__ = ["SIM_JUDGE_NAME", "ObservedRobot", "SimJudge"]
