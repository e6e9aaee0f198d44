"""Shared helpers for the simulator tests: real MuJoCo, offscreen EGL rendering."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
