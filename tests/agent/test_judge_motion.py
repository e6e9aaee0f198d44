"""The judge sees the motion, not only its end: frames from during it and the end effector's
path traced over the scene image, for the VLM judge (through the local wire-protocol server)
and a person alike, recorded in the run folder."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest
from rich.console import Console
from vlm_servers import Step, VLMServer, images_sent, texts_sent

from langmp.agent import LMPAgent, RunFolder, RunSummary
from langmp.camera import project_points
from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.models import RetryPolicy, load_model
from langmp.policy import HumanJudge
from langmp.policy.judge import JudgeRequest
from langmp.policy.motion_evidence import MotionEvidence, draw_path_trace
from langmp.policy.vlm_generator import VLMGenerator
from langmp.policy.vlm_judge import TRACE_LABEL, VLMJudge
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene

FAST = RetryPolicy(max_attempts=2, request_timeout_s=5.0, total_timeout_s=10.0)


def _hover_over(goal_object: str, duration_s: float) -> str:
    """One DMP (zero weights: a straight reach) to 15 cm above ``goal_object``."""
    step: dict[str, object] = {"label": f"HOVER({goal_object})", "goal_object": goal_object}
    for dof in CARTESIAN_DOFS:
        step[f"{dof}_weights"] = [0.0] * CartesianDMP().n_basis
    step.update(dz_m=0.15, dyaw_rad=0.0, duration_s=duration_s)
    return json.dumps({"reasoning": "reach over the plate", "steps": [step]})


@pytest.mark.slow
def test_the_vlm_judge_sees_frames_during_the_motion_and_its_trace(tmp_path: Path) -> None:
    judged = json.dumps({"reasoning": "it moved over the plate", "success": True, "feedback": ""})
    with VLMServer() as server, SimRobot(get_scene("wipe-plate", 0)) as robot:
        server.script(Step(text=_hover_over("plate", 3.0)), Step(text=judged))
        model = load_model(f"openai-compatible:{server.url}/v1#vlm", retry=FAST)
        summary = RunSummary("wipe the plate", "wipe-plate", 0, "none", "vlm", "vlm", "D/F")
        folder = RunFolder(tmp_path / "run", summary)
        agent = LMPAgent(
            robot,  # type: ignore[arg-type]
            None,
            VLMGenerator(model),
            VLMJudge(model),
            folder=folder,
            plots=False,
        )
        with model, folder:
            result = agent.run("wipe the plate")
        received = list(server.received)
    assert result.finished and result.error is None
    judge_request = received[1]
    texts = texts_sent(judge_request)
    frames = [t for t in texts if t.startswith("During the motion (")]
    assert len(frames) >= 3, texts
    assert TRACE_LABEL in texts
    images = images_sent(judge_request)
    assert len(images) == 2 + len(frames) + 1, "before, after, the frames and the trace"
    assert len({data for _, data in images}) == len(images), "every frame shows another moment"
    decision = next(
        json.loads(line)
        for line in folder.transcript_path.read_text().splitlines()
        if '"role": "judge"' in line
    )
    saved = decision["motion_images"]
    assert len(saved) == len(frames) + 1 and saved[-1].endswith("-trace.png")
    assert all((tmp_path / "run" / path).is_file() for path in saved)


def test_the_trace_tells_a_wipe_from_a_hand_that_stays_put() -> None:
    """The trace is drawn where the path's shadow falls in the camera image: a circle over the
    plate colours a ring of pixels there; a hand held still leaves only its start/end dot."""
    with SimRobot(get_scene("wipe-plate", 0)) as robot:
        frame = robot.observe().frames["front"]
        plate = robot.ground_truth_object_poses()["plate"].position_m
        table_m = robot.description.table_height_m
    angles = np.linspace(0, 2 * np.pi, 200)
    circle = np.column_stack(
        (plate[0] + 0.05 * np.cos(angles), plate[1] + 0.05 * np.sin(angles), np.full(200, 0.1))
    )
    wiped = draw_path_trace(frame.rgb, frame.camera, circle, table_m)
    still = draw_path_trace(frame.rgb, frame.camera, circle[:1].repeat(200, axis=0), table_m)
    changed_wipe = np.any(wiped != frame.rgb, axis=2)
    changed_still = np.any(still != frame.rgb, axis=2)
    assert changed_wipe.sum() > 4 * changed_still.sum()
    shadow = np.column_stack((circle[:, :2], np.full(200, table_m)))
    uv, _ = project_points(shadow, frame.camera)
    for u, v in uv[10:190:20].astype(int):
        assert changed_wipe[v, u], "the line passes through the shadow's pixels"
    far_from_plate = np.abs(np.arange(frame.rgb.shape[1]) - uv[:, 0].mean()) > 60
    assert not changed_wipe[:, far_from_plate].any(), "nothing is drawn elsewhere"


def test_the_human_judge_gets_the_pictures_as_files(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    picture = [rng.integers(0, 256, (24, 32, 3), dtype=np.uint8) for _ in range(5)]
    request = JudgeRequest(
        "wipe the plate",
        "WIPE(plate)",
        "before",
        "after",
        picture[0],
        picture[1],
        "ran to its end",
        MotionEvidence((picture[2], picture[3]), picture[4]),
    )
    shown = io.StringIO()
    judge = HumanJudge(
        io.StringIO("\n"), Console(file=shown, width=400), image_dir=tmp_path / "judge"
    )
    assert judge.judge(request).success
    folder = tmp_path / "judge" / "0001-WIPE-plate"
    names = ["before", "after", "during-1", "during-2", "trace"]
    assert sorted(p.stem for p in folder.iterdir()) == sorted(names)
    assert all(str(folder / f"{name}.png") in shown.getvalue() for name in names)
