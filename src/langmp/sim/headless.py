"""Headless rendering (EGL) for MuJoCo unless the user chose an OpenGL backend.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is imported (PyOpenGL reads
``PYOPENGL_PLATFORM`` when it loads), so ``use_headless_rendering`` must run before that:
``langmp.sim`` calls it before any of its modules imports MuJoCo, and the command line and the
evaluation workers call it before they start.
"""

from __future__ import annotations

import os


def use_headless_rendering() -> None:
    """Render with EGL (no display needed) unless ``MUJOCO_GL`` is set; PyOpenGL follows it."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
