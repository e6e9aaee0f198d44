"""TrajGen (Kwon, Di Palo, Johns 2024): the model writes Python that computes end-effector
waypoints; here each program runs in a confined process and only validated API calls return.

``TrajGenAgent`` is the loop, ``Sandbox`` runs one program, ``api`` holds the messages and the
waypoint-to-trajectory conversion, ``prompt`` the prompts adapted from the original.
"""

from langmp.baselines.trajgen.agent import TrajGenAgent, TrajGenConfig
from langmp.baselines.trajgen.sandbox import ProgramResult, ProgramStatus, Sandbox, SandboxLimits

__all__ = [
    "ProgramResult",
    "ProgramStatus",
    "Sandbox",
    "SandboxLimits",
    "TrajGenAgent",
    "TrajGenConfig",
]
