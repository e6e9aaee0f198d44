"""Demonstrations: successful simulated episodes as a LeRobot v3.0 dataset (``langmp demos``).

``frames`` samples an episode at a fixed rate of simulated time, ``lerobot_v3`` writes LeRobot's
on-disk layout, ``record`` runs tasks through the harness's episode runner and keeps the
episodes the checker scored successful.
"""
