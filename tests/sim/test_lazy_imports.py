"""Importing a data module loads no simulator (MuJoCo, mink) and no Gymnasium; ``langmp.sim``'s
public names load on first use and registering the Gymnasium environment loads no MuJoCo."""

from __future__ import annotations

import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import langmp.sim

SRC = Path(__file__).resolve().parents[2] / "src"
HEAVY = ("mujoco", "mink", "gymnasium")


def _run(code: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env["PYTHONPATH"] = str(SRC)
    return subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )


def _assert_loads_none(module: str, heavy: tuple[str, ...] = HEAVY) -> None:
    code = f"import {module}, sys; loaded = [m for m in {heavy!r} if m in sys.modules]; "
    code += f"assert not loaded, f'import {module} loaded {{loaded}}'"
    result = _run(code)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize(
    "module",
    [
        "langmp.sim",
        "langmp.sim.headless",
        "langmp.dmp",
        "langmp.safety",
        "langmp.robot",
        "langmp.trajectory",
        "langmp.checkers",
        "langmp.camera",
        "langmp.ground_truth",
    ],
)
def test_a_data_module_loads_no_simulator(module: str) -> None:
    _assert_loads_none(module)


def test_the_scene_spec_loads_neither_mink_nor_gymnasium() -> None:
    _assert_loads_none("langmp.sim.scene_spec", ("mink", "gymnasium"))


@pytest.mark.xfail(
    strict=True,
    reason="scene_spec reads the kinds' defaults from langmp.sim.objects, whose builders "
    "import MuJoCo with the library",
)
def test_the_scene_spec_loads_no_mujoco() -> None:
    _assert_loads_none("langmp.sim.scene_spec", ("mujoco",))


def test_gymnasium_finds_the_environment_through_langmp_sim_without_mujoco() -> None:
    result = _run(
        # what gymnasium.make("langmp.sim:langmp/Tabletop-v0") does before it makes the env
        "import importlib, sys, gymnasium; importlib.import_module('langmp.sim'); "
        "spec = gymnasium.spec('langmp/Tabletop-v0'); "
        "assert spec.entry_point == 'langmp.sim.gym_env:TabletopEnv', spec; "
        "assert 'mujoco' not in sys.modules; "
        "import os; assert os.environ['MUJOCO_GL'] == 'egl'"
    )
    assert result.returncode == 0, result.stderr


def test_every_public_name_resolves() -> None:
    assert set(langmp.sim.__all__) == set(langmp.sim._EXPORTS)
    # importing a submodule binds its name in the package, over a lazy name it shares
    submodules = {m.name for m in pkgutil.iter_modules(langmp.sim.__path__)}
    assert not submodules & set(langmp.sim.__all__)
    for name in langmp.sim.__all__:
        assert getattr(langmp.sim, name) is not None, name
    assert set(langmp.sim.__all__) <= set(dir(langmp.sim))
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        _ = langmp.sim.nothing  # type: ignore[attr-defined]
