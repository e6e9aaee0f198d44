"""Language Movement Primitives: a vision-language model sets DMP parameters that drive a robot arm.

The pipeline, one subpackage per stage: ``perception`` (RGB-D frame to scene description),
``models`` (any VLM provider), ``policy`` (decomposer, generator, judges, rule-based planner),
``dmp`` (weights and goal to a trajectory), ``agent`` (Algorithm 1 over any robot), ``sim`` and
``pybullet`` (the simulated arms that execute it), ``checkers`` and ``eval`` (success checkers
and the evaluation harness), ``app`` (the command line and ``run_agent``). The interfaces a real
arm implements too: ``robot`` (the protocol and ``RobotDescription``), ``safety`` (the envelope),
``camera``, ``trajectory``.
"""

__version__ = "0.1.0"
