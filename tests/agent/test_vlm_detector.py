"""``--detector vlm:MODEL``: the agent perceives through the VLM labeler (a real local HTTP
server plays the model and points at the objects), and summary.json says so."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from vlm_servers import Step, VLMServer, images_sent, texts_sent

from langmp.agent.config import AgentConfig
from langmp.camera import project_points
from langmp.config import PolicySpec
from langmp.run import run_scene
from langmp.run.policies import detector_vocabulary
from langmp.sim import SimRobot
from langmp.sim.builtin_scenes import get_scene
from langmp.sim.objects import LIBRARY


def _points(names_labels: dict[str, str]) -> dict[str, list[int]]:
    """[y, x] in 0..1000 of each object's true center in the first front frame (the model's
    answer), checked against the segmentation render so each point lies on its object."""
    spec = get_scene("pick-and-place", 0)
    robot = SimRobot(spec)
    frame = robot.render("front")
    truth = robot.ground_truth_object_poses()
    k = frame.camera.intrinsics
    ids = {o.name: i for i, o in enumerate(spec.objects)}
    sizes = {o.name: o.resolved_size_m for o in spec.objects}
    points = {}
    for name in names_labels:
        center = truth[name].position_m + np.array([0.0, 0.0, sizes[name][2] / 2])
        uv, _ = project_points(center[None, :], frame.camera)
        assert frame.segmentation is not None
        assert frame.segmentation[int(uv[0, 1]), int(uv[0, 0])] == ids[name]
        points[name] = [round(uv[0, 1] / k.height_px * 1000), round(uv[0, 0] / k.width_px * 1000)]
    robot.close()
    return points


def test_the_agent_perceives_through_the_vlm_labeler(tmp_path: Path) -> None:
    labels = {"cube": "box", "plate": "plate"}
    points = _points(labels)
    first_look = [{"label": labels[n], "point": points[n]} for n in labels]
    with VLMServer() as server:
        server.script(
            Step(json.dumps({"objects": first_look})),
            Step(json.dumps({"reasoning": "grasp the box", "subtask": "GRASP(box)"})),
            # the second look: the model only reports the plate (the cube is in the hand)
            Step(json.dumps({"objects": [{"label": "plate", "point": points["plate"]}]})),
            Step(json.dumps({"reasoning": "it is held", "subtask": "done"})),
        )
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        outcome = run_scene(
            "pick up the cube",
            "pick-and-place",
            seed=0,
            spec=PolicySpec.parse(model, "rule-based", "off", f"vlm:{model}"),
            out=tmp_path / "run",
            config=AgentConfig(),  # asks for a judge, but "off" names none: judge-free
            video_fps=None,
            plots=False,
        )
        received = list(server.received)
        assert server.remaining_steps() == 0
    assert outcome.result.finished, outcome.result.error
    summary = json.loads(outcome.folder.summary_path.read_text())
    assert summary["ablation"] == "J/F" and summary["judge"] == "none (J/F)"
    assert summary["detector"] == (
        f"vlm:openai-compatible:test-vlm (VLM labeler, vocabulary: {len(LIBRARY)} labels)"
    )
    # the labeler is asked with the image and the object library's labels, not the scene's
    assert detector_vocabulary() == tuple(sorted(LIBRARY))
    perception = "\n".join(texts_sent(received[0]))
    assert "Use only these labels: " + ", ".join(sorted(LIBRARY)) + "." in perception
    assert images_sent(received[0]) and images_sent(received[2])
    # the grasp went where the labeler's points (back-projected through depth) put the cube
    (grasp,) = summary["subtasks"][0]["attempts"]
    true_cube = SimRobot(get_scene("pick-and-place", 0)).ground_truth_object_poses()["cube"]
    assert np.linalg.norm(np.array(grasp["goal"][:2]) - true_cube.position_m[:2]) < 0.02
    looks = outcome.folder.scenes_path.read_text().split("\n## ")[1:]
    assert "Objects (2)" in looks[0] and "- box: there is a box" in looks[0]
    # the labeler saw only the plate; the box it no longer saw is in the closed hand
    assert "Objects (2)" in looks[1] and "- plate:" in looks[1]
    assert "holding the box" in looks[1] and "held in the gripper" in looks[1]
