"""The grounding prompt's numbers are the DMP module's own, for any configuration."""

from __future__ import annotations

import re

import numpy as np
import pytest

from langmp.dmp import (
    CartesianDMP,
    DMPConfig,
    DMPParameters,
    basis_centers,
    basis_effects,
    cartesian_rollout,
    constant_weight_gain,
    step_effects,
    worst_case_final_error,
)
from langmp.errors import InvalidInputError, UnknownNameError
from langmp.policy.grounding import EXAMPLE_PHASES, grounding_facts, render_grounding
from langmp.policy.templates import PromptTemplate, available_prompts, load_prompt

CONFIGS = [
    CartesianDMP(),
    CartesianDMP(
        config=DMPConfig(n_basis=7, alpha=16.0), gripper_config=DMPConfig(n_basis=7, alpha=64.0)
    ),
]


def _table_rows(text: str, header: str) -> list[list[str]]:
    start = text.index(header)
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in line.strip("|").split("|")])
    return rows


@pytest.mark.parametrize("dmp", CONFIGS, ids=["default", "7-bases-alpha16"])
def test_basis_table_matches_basis_effects(dmp: CartesianDMP) -> None:
    text = render_grounding(dmp)
    rows = _table_rows(text, "| basis | center (of T) | peak displacement")
    effects = basis_effects(dmp.config)
    assert len(rows) == dmp.n_basis == len(effects)
    for row, effect in zip(rows, effects, strict=True):
        assert int(row[0]) == effect.index
        assert float(row[1]) == pytest.approx(effect.center_phase, abs=0.0051)
        assert float(row[2]) == pytest.approx(effect.peak_gain, abs=0.0005)
        assert float(row[3]) == pytest.approx(effect.peak_phase, abs=0.0051)
        start, end = (float(v) for v in row[4].split("-"))
        assert start == pytest.approx(effect.active_from_phase, abs=0.0051)
        assert end == pytest.approx(effect.active_until_phase, abs=0.0051)


@pytest.mark.parametrize("dmp", CONFIGS, ids=["default", "7-bases-alpha16"])
def test_scalar_facts_match(dmp: CartesianDMP) -> None:
    text = render_grounding(dmp)
    assert f"{constant_weight_gain(dmp.config):.3f} w" in text
    worst = max(worst_case_final_error(dmp.config, b) for b in dmp.weight_bounds[:3])
    assert f"within\n  {worst:.4f} m" in text or f"within {worst:.4f} m" in text.replace(
        "\n  ", " "
    )
    centers = ", ".join(f"{c:.2f}" for c in basis_centers(dmp.config))
    assert centers in text.replace("\n", " ")
    assert f"{dmp.n_basis} bases per DoF" in text.replace("\n", " ")
    steps = _table_rows(text, "| basis | switches at (of T)")
    for row, effect in zip(steps, step_effects(dmp.gripper_config), strict=True):
        assert float(row[2]) == pytest.approx(effect.settled_phase, abs=0.0051)


def test_changing_the_dmp_changes_the_prompt() -> None:
    assert render_grounding(CONFIGS[0]) != render_grounding(CONFIGS[1])


def test_worked_examples_are_real_rollouts() -> None:
    dmp = CartesianDMP()
    for example in grounding_facts(dmp).examples:
        trajectory = cartesian_rollout(example.parameters, example.start_pose, dmp, n_samples=1501)
        for phase, pose in zip(EXAMPLE_PHASES, example.poses, strict=True):
            t = phase * example.parameters.duration_s
            expected = [
                np.interp(t, trajectory.times_s, trajectory.positions[:, d]) for d in range(5)
            ]
            np.testing.assert_allclose(pose, expected, atol=1e-9)
    text = render_grounding(dmp)
    approach = grounding_facts(dmp).examples[-1]
    z_row = re.search(r"- z_weights = \[([^\]]+)\]", text[text.index("fitted top-down") :])
    assert z_row is not None
    shown = np.array([float(v) for v in z_row.group(1).split(",")])
    np.testing.assert_allclose(shown, approach.parameters.weights[2], atol=0.0005)
    # the fitted approach stays high while travelling, then reaches its goal
    assert approach.poses[2, 2] > 0.25 and abs(approach.poses[-1, 2] - 0.05) < 0.005


def test_templates_ship_and_refuse_holes() -> None:
    names = available_prompts()
    for name in ("grounding.v1", "decomposer.v1", "generator.v1", "judge.v1"):
        assert name in names
    template = load_prompt("decomposer_user")
    with pytest.raises(InvalidInputError, match="missing fields"):
        template.render(task="x")
    with pytest.raises(InvalidInputError, match="unknown fields"):
        PromptTemplate("t", "v1", "hello $name").render(name="a", other="b")
    with pytest.raises(UnknownNameError, match="available"):
        load_prompt("nope")


def test_the_prompt_quotes_the_robots_table_and_fingers() -> None:
    """The frame facts come from the robot's description, not from one simulator's constants."""
    from dataclasses import replace

    from langmp.policy.rule_based.tabletop import TABLETOP_DESCRIPTION
    from langmp.robot import ToolGeometry
    from langmp.safety import SafetyEnvelope

    default = render_grounding()
    assert "z = 0 is the\n  table top" in default and "about\n  1 cm below it" in default
    lowered = replace(
        TABLETOP_DESCRIPTION,
        table_height_m=-0.2,
        envelope=SafetyEnvelope(table_height_m=-0.2, min_height_m=0.02),
        tool=ToolGeometry(finger_below_tcp_m=0.03),
    )
    text = render_grounding(description=lowered)
    assert "z = -0.2 is the" in text
    assert "3 cm below it, so keep it at least 0.025 m above the table" in " ".join(text.split())


@pytest.mark.parametrize("dmp", CONFIGS, ids=["default", "7-bases-alpha16"])
def test_a_path_added_up_from_the_prompts_table_matches_the_rollout(dmp: CartesianDMP) -> None:
    """What a model computes from the printed table (superposition) is the executed reference,
    for random weights at the bounds' scale, starts, goals and durations."""
    rows = _table_rows(render_grounding(dmp), "| t (of T) | reach | b0 |")
    phases = np.array([float(row[0]) for row in rows])
    reach = np.array([float(row[1]) for row in rows])
    unit = np.array([[float(v) for v in row[2:]] for row in rows])
    assert phases[-1] == pytest.approx(1.0 + dmp.config.settle_fraction)
    assert unit.shape == (phases.size, dmp.n_basis)
    rng = np.random.default_rng(16)
    dt_s = 0.01  # the agent's rollout rate
    for duration_s in (1.0, 4.0, 13.7) * 7:  # 0.1 T falls on the sample grid
        bounds = np.array(dmp.weight_bounds)
        weights = rng.uniform(-1.0, 1.0, (5, dmp.n_basis)) * bounds[:, None]
        weights[4] = 0.0
        start = np.append(rng.uniform([0.3, -0.3, 0.05, -1.5], [0.7, 0.3, 0.5, 1.5]), 0.0)
        goal = rng.uniform([0.3, -0.3, 0.05, -1.5], [0.7, 0.3, 0.5, 1.5])
        trajectory = cartesian_rollout(
            DMPParameters(weights, goal, duration_s), start, dmp, dt_s=dt_s
        )
        samples = np.rint(phases * duration_s / dt_s).astype(int)
        executed = trajectory.positions[samples, :4]
        predicted = start[:4] + (goal - start[:4]) * reach[:, None] + unit @ weights[:4].T
        np.testing.assert_allclose(predicted[:, :3], executed[:, :3], atol=0.001)
        np.testing.assert_allclose(predicted[:, 3], executed[:, 3], atol=0.001 * np.pi / 0.5)
