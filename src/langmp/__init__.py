"""Language Movement Primitives: a vision-language model sets DMP parameters that drive a robot arm.

The pipeline, one subpackage per stage: ``perception`` (RGB-D frame to scene description),
``models`` (any VLM provider), ``policy`` (decomposer, generator, judges, rule-based planner),
``dmp`` (weights and goal to a trajectory), ``sim`` (the MuJoCo tabletop that executes it),
``agent`` (Algorithm 1), ``tasks`` and ``eval`` (checkers and benchmarks).
"""

__version__ = "0.1.0"
