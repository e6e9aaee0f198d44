"""openpi's wire protocol against a stand-in server (a real websocket server with the metadata
handshake, scripted replies; not a policy), and chunks executed on the simulated Panda."""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from openpi_stand_in import METADATA, Reply, StandIn, send_chunk, still
from websockets.sync.server import ServerConnection

from langmp.baselines.openpi.client import PolicyClient, server_uri
from langmp.baselines.openpi.episode import OpenpiConfig, run_openpi
from langmp.baselines.openpi.libero import (
    ACTION_STEP_S,
    POSITION_SCALE_M,
    chunk_poses,
    chunk_trajectory,
    hand_axis_angle_rad,
)
from langmp.baselines.openpi.wire import packb, unpackb
from langmp.cli.main import main
from langmp.config.options import MethodOptions
from langmp.errors import InvalidInputError, PolicyServerError
from langmp.eval.harness import EvalSpec, run_eval
from langmp.methods.registry import get_method, parse_methods
from langmp.sim import ObjectSpec, SceneSpec, SimRobot
from langmp.tasks.suite import get_task, select_tasks


@pytest.fixture
def stand_in() -> Iterator[Callable[[list[Reply]], StandIn]]:
    servers: list[StandIn] = []

    def make(replies: list[Reply]) -> StandIn:
        servers.append(StandIn(replies))
        return servers[-1]

    yield make
    for s in servers:
        s.server.shutdown()


@pytest.fixture(scope="module")
def robot() -> Iterator[SimRobot]:
    with SimRobot(SceneSpec((ObjectSpec("can", "can", (0.55, 0.1)),))) as r:
        yield r


def test_wire_matches_openpi_msgpack_numpy() -> None:
    """The bytes openpi's ``pack_array`` makes, field by field, and scalars as ``__npgeneric__``."""
    array = np.arange(6, dtype=np.float32).reshape(2, 3)
    message = unpackb(packb({"a": array, "s": np.float32(2.5), "p": "text"}))
    assert message["a"].dtype == np.float32
    np.testing.assert_array_equal(message["a"], array)
    assert message["s"] == 2.5
    assert isinstance(message["s"], np.float32)
    assert message["p"] == "text"
    import msgpack

    raw = msgpack.unpackb(packb(array))
    assert raw == {
        b"__ndarray__": True,
        b"data": array.tobytes(),
        b"dtype": "<f4",
        b"shape": [2, 3],
    }
    with pytest.raises(InvalidInputError, match="dtype"):
        packb(np.array([object()]))


def test_server_address_is_host_port() -> None:
    assert server_uri("10.0.0.2:8000") == "ws://10.0.0.2:8000"
    with pytest.raises(InvalidInputError, match="HOST:PORT"):
        server_uri("localhost")


def test_observation_in_the_libero_layout(robot: SimRobot, stand_in: Any) -> None:
    server = stand_in([send_chunk(still())])
    with PolicyClient(server.address) as client:
        assert client.metadata == METADATA
        run_openpi(robot, "pick up the can", client, OpenpiConfig(time_limit_s=0.2))
    first = server.observations[0]
    assert set(first) == {
        "observation/image",
        "observation/wrist_image",
        "observation/state",
        "prompt",
    }
    assert first["prompt"] == "pick up the can"
    for key in ("observation/image", "observation/wrist_image"):
        assert first[key].shape == (224, 224, 3)
        assert first[key].dtype == np.uint8
    assert first["observation/image"].std() > 5
    if "wrist" not in robot.camera_names:  # openpi's padding of a missing view
        assert not first["observation/wrist_image"].any()
    state = first["observation/state"]
    assert state.shape == (8,)
    assert state.dtype == np.float32
    ee = robot.end_effector_state()
    np.testing.assert_allclose(state[:3], ee.position_m, atol=2e-3)
    np.testing.assert_allclose(state[3:6], hand_axis_angle_rad(ee.yaw_rad), atol=1e-2)
    np.testing.assert_allclose(state[6] - state[7], ee.gripper_width_m, atol=1e-3)


def test_chunks_execute_replan_steps_actions_then_requery(robot: SimRobot, stand_in: Any) -> None:
    """+x then -y at a tenth of full scale: each query runs 5 actions (0.25 s), 5 x 5 mm."""
    plus_x, minus_y = still(), still()
    plus_x[:, 0] = 0.1
    minus_y[:, 1] = -0.1
    server = stand_in([send_chunk(plus_x), send_chunk(minus_y), send_chunk(still())])
    snapshot = robot.snapshot()
    start = robot.end_effector_state().position_m
    with PolicyClient(server.address) as client:
        outcome = run_openpi(robot, "move", client, OpenpiConfig(time_limit_s=0.5))
    robot.restore(snapshot)
    assert outcome.error is None
    assert outcome.chunks_received == 2
    assert [r.completed for r in outcome.results] == [True, True]
    assert all(abs(r.commanded.duration_s - 5 * ACTION_STEP_S) < 1e-9 for r in outcome.results)
    step_m = 5 * 0.1 * POSITION_SCALE_M
    after_x = outcome.results[0].measured_poses[-1, :3]
    after_y = outcome.results[1].measured_poses[-1, :3]
    np.testing.assert_allclose(after_x - start, [step_m, 0, 0], atol=3e-3)
    np.testing.assert_allclose(after_y - after_x, [0, -step_m, 0], atol=3e-3)
    second = server.observations[1]["observation/state"]
    np.testing.assert_allclose(second[:3], after_x, atol=3e-3)


def test_chunk_reference_rests_at_both_ends_and_closes_the_gripper() -> None:
    actions = still(5)
    actions[:, 2] = -1.0
    actions[2:, 6] = 1.0
    poses = chunk_poses(actions, np.array([0.5, 0.0, 0.3, 0.0, 0.0]))
    np.testing.assert_allclose(poses[-1], [0.5, 0.0, 0.3 - 5 * POSITION_SCALE_M, 0.0, 1.0])
    trajectory = chunk_trajectory(poses, 500.0, np.zeros(5))
    np.testing.assert_allclose(trajectory.velocities[0], 0.0, atol=1e-9)
    np.testing.assert_allclose(trajectory.velocities[-1, 2], -POSITION_SCALE_M / ACTION_STEP_S)
    assert trajectory.positions[:, 4].min() >= 0.0
    assert trajectory.positions[:, 4].max() <= 1.0


def test_envelope_refuses_a_chunk_into_the_table_and_the_arm_stays(
    robot: SimRobot, stand_in: Any
) -> None:
    down = still()
    down[:, 2] = -1.0
    down[:, 0] = 1.0
    server = stand_in([send_chunk(down)])
    before = robot.end_effector_state().pose
    with PolicyClient(server.address) as client:
        outcome = run_openpi(robot, "push down", client, OpenpiConfig(time_limit_s=5.0))
    assert outcome.error is not None
    assert "refused" in outcome.error
    assert outcome.results == ()
    np.testing.assert_allclose(robot.end_effector_state().pose, before, atol=1e-6)


def test_no_server_is_a_clear_error() -> None:
    with pytest.raises(PolicyServerError, match=r"no policy server at ws://127\.0\.0\.1:9"):
        PolicyClient("127.0.0.1:9", timeout_s=2.0)


def test_server_that_disconnects(robot: SimRobot, stand_in: Any) -> None:
    server = stand_in([lambda ws, _: ws.close()])
    with PolicyClient(server.address) as client, pytest.raises(PolicyServerError, match="closed"):
        run_openpi(robot, "x", client, OpenpiConfig(time_limit_s=1.0))


def test_slow_server_times_out(robot: SimRobot, stand_in: Any) -> None:
    def slow(ws: ServerConnection, _: dict[str, Any]) -> None:
        time.sleep(1.0)

    server = stand_in([slow])
    started = time.monotonic()
    with (
        PolicyClient(server.address, timeout_s=0.3) as client,
        pytest.raises(PolicyServerError, match=r"nothing within 0\.3 s"),
    ):
        run_openpi(robot, "x", client, OpenpiConfig(time_limit_s=1.0))
    assert time.monotonic() - started < 1.0


@pytest.mark.parametrize(
    ("reply", "match"),
    [
        (send_chunk(np.zeros((10, 8))), r"\(H, 7\)"),
        (send_chunk(np.full((10, 7), np.nan)), "finite"),
        (lambda ws, _: ws.send(packb({"action": still()})), "no 'actions'"),
        (lambda ws, _: ws.send("Traceback: boom"), "boom"),
    ],
)
def test_malformed_replies_are_refused_before_the_arm_moves(
    robot: SimRobot, stand_in: Any, reply: Reply, match: str
) -> None:
    server = stand_in([reply])
    before = robot.end_effector_state().pose
    with PolicyClient(server.address) as client, pytest.raises(PolicyServerError, match=match):
        run_openpi(robot, "x", client, OpenpiConfig(time_limit_s=1.0))
    np.testing.assert_allclose(robot.end_effector_state().pose, before, atol=1e-6)


def test_an_episode_of_a_task_ends_at_its_time_limit_and_the_checker_decides(
    stand_in: Any,
) -> None:
    """A stand-in that only lowers the open hand cannot pick the can: the checker says no."""
    task = get_task("pick-rightmost-can")
    lower = still()
    lower[:, 2] = -0.1
    server = stand_in([send_chunk(lower), send_chunk(still())])
    scene = task.scene(0)
    with SimRobot(scene) as sim, PolicyClient(server.address) as client:
        checker = task.make_checker(scene)
        checker.attach(sim)
        outcome = run_openpi(sim, task.instruction, client, OpenpiConfig(time_limit_s=1.0))
        verdict = checker.check(sim)
    assert outcome.error is None
    assert outcome.time_s >= 1.0
    assert outcome.chunks_received == 4
    assert not verdict.success


def test_langmp_run_drives_a_task_from_the_server(stand_in: Any, tmp_path: Path) -> None:
    server = stand_in([send_chunk(still())])
    out = tmp_path / "run"
    code = main(
        [
            "run",
            "--task",
            "pick-rightmost-can",
            "--policy-server",
            server.address,
            "--time-limit",
            "0.5",
            "--out",
            str(out),
            "--no-video",
        ]
    )
    assert code == 1  # EXIT_TASK_FAILED: a still arm picks nothing
    record = json.loads((out / "openpi.json").read_text())
    assert record["server_metadata"] == METADATA
    assert record["success"] is False
    assert record["chunks_received"] == 2
    assert server.observations[0]["prompt"] == get_task("pick-rightmost-can").instruction


def test_langmp_run_without_a_server_exits_with_bad_input(tmp_path: Path) -> None:
    args = ["run", "--task", "pick-rightmost-can", "--policy-server", "127.0.0.1:9"]
    assert main([*args, "--out", str(tmp_path / "run"), "--no-video"]) == 2


@pytest.mark.slow  # a worker process and the report: about a minute on 2 cores
def test_the_harness_runs_the_openpi_method_into_table_one(stand_in: Any, tmp_path: Path) -> None:
    server = stand_in([send_chunk(still())])
    with pytest.raises(InvalidInputError, match="--policy-server"):
        get_method("openpi").spec(MethodOptions.parse())
    spec = EvalSpec(
        select_tasks("pick-rightmost-can"),
        parse_methods("openpi"),
        MethodOptions.parse(policy_server=server.address, time_limit_s=0.5),
        trials=1,
        out=tmp_path / "eval",
        video_fps=None,
    )
    outcome = run_eval(spec)
    assert outcome.ran == 1 and not outcome.crashed
    (row,) = [json.loads(line) for line in (spec.out / "results.jsonl").read_text().splitlines()]
    assert row["method"] == "openpi" and row["success"] is False
    assert (spec.out / row["run_folder"] / "openpi.json").is_file()
    assert "pi-0.5" in (spec.out / "table.md").read_text()
