"""One run of an instruction on a robot: the policies a spec names, wired to Algorithm 1.

- ``build_policies(spec)``: decomposer, generator, judge and detector, every model loaded.
- ``run_agent(robot, instruction, policies, *, out, ...)``: one run on any ``langmp.robot.Robot``,
  writing a run folder.
- ``run_scene(instruction, scene, ...)``: the same on the built-in MuJoCo tabletop.
"""

from langmp.run.policies import Policies, build_policies
from langmp.run.scenes import load_scene
from langmp.run.wiring import RunOutcome, run_agent, run_scene

__all__ = ["Policies", "RunOutcome", "build_policies", "load_scene", "run_agent", "run_scene"]
