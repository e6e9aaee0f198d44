"""Gymnasium's name for the tabletop, registered by import path so that MuJoCo and the
environment load only at ``gymnasium.make``.

``gymnasium.make("langmp.sim:langmp/Tabletop-v0")`` imports ``langmp.sim``, which registers when
Gymnasium is loaded; ``langmp.sim.gym_env`` registers too. (Gymnasium 1.x has no plugin entry
points.)
"""

from __future__ import annotations

from typing import Final

import gymnasium as gym

ENV_ID: Final = "langmp/Tabletop-v0"


def register() -> None:
    """Register ``langmp/Tabletop-v0`` with Gymnasium (idempotent)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="langmp.sim.gym_env:TabletopEnv")
