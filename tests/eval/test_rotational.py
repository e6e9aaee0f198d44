"""The quaternion-against-Euler experiment in the harness: the 11 rotational tasks, the
``--orientation`` option and the ``*-quat`` methods, recorded in every summary and table."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from langmp.cli.main import main
from langmp.config.options import MethodOptions
from langmp.config.spec import JudgeSpec, PolicySpec
from langmp.dmp import Orientation
from langmp.errors import InvalidInputError
from langmp.eval.tables import make_provenance
from langmp.methods.registry import get_method
from langmp.tasks.rotational import ROTATIONAL_TASKS
from langmp.tasks.suite import select_tasks
from langmp.tasks.task import Tag


def test_the_rotational_selection_is_eleven_spatial_tasks_each_with_its_reason() -> None:
    chosen = select_tasks("rotational")
    assert len(chosen) == 11 == len({t.name for t in chosen})
    assert all(Tag.SPATIAL in t.tags for t in chosen)
    assert [t.name for t in chosen] == [r.task for r in ROTATIONAL_TASKS]
    assert all(len(r.reason) > 20 for r in ROTATIONAL_TASKS)


def test_methods_take_the_orientation_and_the_quat_methods_fix_it() -> None:
    euler, quat = get_method("rule-based"), get_method("rule-based-quat")
    assert euler.spec(MethodOptions()).orientation is Orientation.EULER
    assert (
        euler.spec(MethodOptions.parse(orientation="quaternion")).orientation
        is Orientation.QUATERNION
    )
    assert quat.spec(MethodOptions()).orientation is Orientation.QUATERNION
    options = MethodOptions.parse(model="openai:gpt-5.2", judge="sim")
    assert get_method("lmp-quat").spec(options).orientation is Orientation.QUATERNION
    assert get_method("lmp-jf-quat").uses_model and not get_method("lmp-jf-quat").uses_judge
    with pytest.raises(InvalidInputError, match="--orientation 'roll' is not valid"):
        euler.spec(MethodOptions.parse(orientation="roll"))
    with pytest.raises(InvalidInputError, match="rolls out yaw DMPs"):
        PolicySpec.parse(
            "rule-based", "openai:gpt-5.2", generator_tools="rollout", orientation="quaternion"
        )
    provenance = make_provenance((euler, quat), None, JudgeSpec("none"), 3, MethodOptions())
    assert "orientation: euler (rule-based); quaternion (rule-based-quat)" in provenance.lines()


@pytest.mark.slow
def test_an_eval_of_the_quaternion_planner_records_its_orientation_everywhere(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "eval"
    argv = ["eval", "--methods", "rule-based-quat", "--tasks", "banana-on-plate", "--trials", "1"]
    code = main([*argv, "--no-video", "--no-progress", "--out", str(out)])
    assert code == 0, capsys.readouterr().out
    assert "orientation: quaternion (rule-based-quat)" in (out / "table.md").read_text()
    (summary_path,) = out.glob("runs/rule-based-quat/banana-on-plate/*/summary.json")
    summary = json.loads(summary_path.read_text())
    assert summary["orientation"] == "quaternion"
    assert summary["success"] is True  # the simulator's checker
    spec = json.loads((summary_path.parent / "spec.json").read_text())
    assert spec["method"] == "rule-based-quat"
    assert spec["policies"]["orientation"] == "quaternion"  # what --resume runs again
    attempts = sorted(summary_path.parent.glob("attempts/*.npz"))
    assert attempts
    for path in attempts:
        with np.load(path) as data:
            q = data["commanded_orientations_wxyz"]
            np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-9)
    parameters = json.loads(attempts[0].with_suffix(".json").read_text())
    assert set(parameters["orientation"]["weights"]) == {"rx", "ry", "rz"}
    assert not any(parameters["weights"]["yaw"]["values"])
