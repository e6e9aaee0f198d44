"""The README's Python snippets run as written, each in a new folder, with no GL backend chosen
(``MUJOCO_GL`` and ``PYOPENGL_PLATFORM`` unset, as for a user on a machine without a display)."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNIPPET = re.compile(r"<!-- snippet: ([\w-]+) -->\n```python\n(.*?)\n```", re.DOTALL)


def readme_snippets() -> dict[str, str]:
    """Each fenced Python block that follows a ``<!-- snippet: NAME -->`` line, by name."""
    return dict(SNIPPET.findall((ROOT / "README.md").read_text()))


def test_the_readme_marks_its_snippets() -> None:
    assert {"python", "gymnasium", "pybullet"} <= readme_snippets().keys()


@pytest.mark.parametrize(
    "name", ["python", "gymnasium", pytest.param("pybullet", marks=pytest.mark.slow)]
)
def test_a_readme_snippet_runs_headless(name: str, tmp_path: Path) -> None:
    if name == "pybullet":
        pytest.importorskip("pybullet")
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env["PYTHONPATH"] = str(ROOT / "src")
    result = subprocess.run(
        [sys.executable, "-c", readme_snippets()[name]],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip(), "the snippet prints its result"
