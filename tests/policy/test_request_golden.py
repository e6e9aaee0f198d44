"""What the decomposer, the generator and the judge are told, read from the run's transcript.

Each scene is a suite task run through Algorithm 1 in MuJoCo with real perception; a scripted
model server plays all three roles, and the requests are read back from ``transcript.jsonl``,
as the model layer sent them. ``scene_requests`` returns a scene's rendered requests, so that
more statements (the held object's geometry, the robot's facts, the table targets) can be
asserted on the same five scenes.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from vlm_servers import Step, VLMServer, plan_reply

from langmp.agent.loop import History
from langmp.config import PolicySpec
from langmp.constants import CARTESIAN_DOFS
from langmp.dmp import CartesianDMP
from langmp.models.transcript import read_events
from langmp.perception import perceive
from langmp.policy.generator import SequenceRequest
from langmp.policy.rule_based.generator import RuleBasedGenerator
from langmp.policy.subtask import parse_subtask
from langmp.run.policies import build_policies
from langmp.run.task import run_task_episode
from langmp.run.wiring import run_agent
from langmp.sim import SimRobot
from langmp.tasks.suite import get_task

HOVER_DURATION_S = 5.0
"""Slow enough for the safety envelope from the home pose."""


@dataclass(frozen=True)
class Request:
    """One request as the transcript holds it: its role, the system text and the user text (the
    image labels included, one part per line)."""

    purpose: str
    system: str
    user: str


@dataclass(frozen=True)
class SceneRequests:
    """Every first-round request of one scene's run, in order, and the run's summary."""

    requests: tuple[Request, ...]
    summary: dict[str, Any]

    def of(self, purpose: str) -> tuple[str, ...]:
        return tuple(r.user for r in self.requests if r.purpose == purpose)

    @property
    def decomposer(self) -> tuple[str, ...]:
        return self.of("decomposer")

    @property
    def generator(self) -> tuple[str, ...]:
        return self.of("generator")

    @property
    def judge(self) -> tuple[str, ...]:
        return self.of("judge")


def _subtask(text: str) -> str:
    return json.dumps({"reasoning": "the next step", "subtask": text})


def _verdict(success: bool, feedback: str = "") -> str:
    return json.dumps({"reasoning": "compared", "success": success, "feedback": feedback})


def _hover(dz_m: float = 0.15) -> str:
    """A straight, slow motion to ``dz_m`` above the goal, the gripper left as it is."""
    data: dict[str, object] = {"reasoning": "go above it"}
    for dof in CARTESIAN_DOFS:
        data[f"{dof}_weights"] = [0.0] * CartesianDMP().n_basis
    data.update(dz_m=dz_m, dyaw_rad=0.0, duration_s=HOVER_DURATION_S)
    return json.dumps(data)


def _first_grasp(task_name: str, seed: int) -> str:
    """The rule-based planner's first DMP of the task (its grasp), as a model's reply."""
    task = get_task(task_name)
    with SimRobot(task.scene(seed)) as robot:
        observation = robot.observe()
        scene = perceive(observation.frames["front"], observation.end_effector)
    plans = RuleBasedGenerator().generate_sequence(SequenceRequest(task.instruction, scene, "", ""))
    return plan_reply(plans[0])


def _user_text(request: dict[str, Any]) -> str:
    return "\n".join(
        part["text"]
        for message in request["messages"]
        if message["role"] == "user"
        for part in message["parts"]
        if "text" in part
    )


def scene_requests(
    task_name: str,
    replies: Sequence[str],
    out: Path,
    seed: int = 0,
    prompts: int = 3,
    decomposer_free: bool = False,
    judged: bool = True,
) -> SceneRequests:
    """Run ``task_name`` with a scripted model answering ``replies`` in order (decomposer,
    generator and judge), and read the requests it was sent back from the transcript."""
    with VLMServer() as server:
        server.script(*(Step(text) for text in replies))
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        spec = PolicySpec.parse(
            model,
            model,
            f"vlm:{model}" if judged else "none",
            prompts=prompts,
            decomposer_free=decomposer_free,
        )
        run_task_episode(
            get_task(task_name), spec, seed, out, video_fps=None, command=[], plots=False
        )
        left = server.remaining_steps()
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert summary["error"] is None, summary["error"]
    assert left == 0, f"{left} scripted replies were never asked for"
    requests = tuple(
        Request(e["purpose"], e["request"]["system"], _user_text(e["request"]))
        for e in read_events(out / "transcript.jsonl")
        if e["event"] == "request" and e["correction"] == 0
    )
    return SceneRequests(requests, summary)


# --- the five scenes ------------------------------------------------------------------------

PUSH_FEEDBACK = "the bottle did not move; start behind it"
GRASP_FEEDBACK = tuple(f"the fingers closed above the banana ({k})" for k in range(1, 5))


def _held_scene(out: Path) -> SceneRequests:
    """The apple grasped (the rule-based planner's grasp, accepted), then placed in the bowl."""
    replies = [
        _subtask("GRASP(apple)"),
        _first_grasp("apple-in-bowl", 0),
        _verdict(True),
        _subtask("PLACE(apple) TO (bowl)"),
        _hover(),
        _verdict(True),
        _subtask("done"),
    ]
    return scene_requests("apple-in-bowl", replies, out)


def _exhausted_scene(out: Path) -> SceneRequests:
    """GRASP(banana) rejected on all four attempts (exhausted), then PUSH(apple) accepted."""
    replies: list[str] = []
    for feedback in GRASP_FEEDBACK:
        replies += [_subtask("GRASP(banana)"), _hover(), _verdict(False, feedback)]
    replies += [_subtask("PUSH(apple)"), _hover(), _verdict(True), _subtask("done")]
    return scene_requests("banana-on-plate", replies, out)


def _place_target_scene(out: Path) -> SceneRequests:
    """A subtask with a target: the bottle pushed to the orange, rejected once, and on the retry
    the decomposer replaces it with a grasp of the bottle."""
    replies = [
        _subtask("PUSH(bottle) TO (orange)"),
        _hover(),
        _verdict(False, PUSH_FEEDBACK),
        _subtask("GRASP(bottle)"),
        _hover(),
        _verdict(True),
        _subtask("done"),
    ]
    return scene_requests("push-bottle-to-orange", replies, out)


def _articulated_scene(out: Path) -> SceneRequests:
    """An articulated object: the capped bottle, whose cap is on a hinge."""
    replies = [_subtask("OPEN(capped bottle)"), _hover(), _verdict(True), _subtask("done")]
    return scene_requests("open-bottle-cap", replies, out)


def _dynamic_scene(out: Path) -> SceneRequests:
    """A dynamic obstacle: the bottle appears once the banana is lifted (Table III's T1)."""
    replies = [
        _subtask("GRASP(banana)"),
        _first_grasp("banana-on-plate-obstacle-appears", 0),
        _verdict(True),
        _subtask("LIFT(banana)"),
        _hover(),
        _verdict(True),
        _subtask("done"),
    ]
    return scene_requests("banana-on-plate-obstacle-appears", replies, out)


SCENES: dict[str, Callable[[Path], SceneRequests]] = {
    "held": _held_scene,
    "exhausted": _exhausted_scene,
    "place-target": _place_target_scene,
    "articulated": _articulated_scene,
    "dynamic": _dynamic_scene,
}


@pytest.fixture(scope="module")
def scenes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, SceneRequests]:
    """Every scene's requests, each run once for all the tests of this module."""
    root = tmp_path_factory.mktemp("golden")
    return {name: make(root / name) for name, make in SCENES.items()}


# --- what every request says ----------------------------------------------------------------

_FEEDBACK_LINE = re.compile(r"^- (?P<subtask>.+?), attempt (?P<attempt>\d+): (?P<text>.*)$")


def _section(text: str, heading: str, end: str) -> str:
    """The lines of ``text`` after ``heading``'s line (which ends "restored):") up to ``end``."""
    start = text.index("restored):", text.index(heading)) + len("restored):")
    return text[start : text.index(end, start)].strip()


def _feedback_lines(section: str) -> list[tuple[str, int, str]]:
    lines = [line for line in section.splitlines() if line.strip()]
    if lines in (["none"], ["No feedback yet."]):
        return []
    parsed = [_FEEDBACK_LINE.match(line) for line in lines]
    assert all(parsed), f"unlabeled feedback: {lines}"
    return [(m["subtask"], int(m["attempt"]), m["text"]) for m in parsed if m]


def _current_subtask(generator_text: str) -> str:
    return generator_text.split("Current subtask: ", 1)[1].splitlines()[0]


def _retried(decomposer_text: str) -> str:
    return decomposer_text.split("Subtask being retried: ", 1)[1].splitlines()[0]


DECOMPOSER_FEEDBACK = ("Feedback on its earlier attempts", "What is the next subtask?")
GENERATOR_FEEDBACK = ("Feedback on earlier attempts at the current subtask", "Give the DMP")


@pytest.mark.parametrize("name", SCENES)
def test_feedback_is_labeled_by_its_own_subtask_and_attempt(
    scenes: dict[str, SceneRequests], name: str
) -> None:
    """Under "this subtask" only that subtask's attempts, numbered from 1 in order."""
    requests = scenes[name]
    for text in requests.generator:
        lines = _feedback_lines(_section(text, *GENERATOR_FEEDBACK))
        assert {s for s, _, _ in lines} <= {_current_subtask(text)}
        assert [a for _, a, _ in lines] == list(range(1, len(lines) + 1))
    for text in requests.decomposer:
        lines = _feedback_lines(_section(text, *DECOMPOSER_FEEDBACK))
        retried = _retried(text)
        assert (retried == "none") == (not lines)
        assert {s for s, _, _ in lines} <= {retried}
        assert [a for _, a, _ in lines] == list(range(1, len(lines) + 1))


@pytest.mark.parametrize("name", SCENES)
def test_the_judge_is_asked_about_the_subtask_just_generated(
    scenes: dict[str, SceneRequests], name: str
) -> None:
    requests = scenes[name]
    generated = [_current_subtask(t) for t in requests.generator]
    judged = [
        t.split("Subtask the robot just executed: ", 1)[1].splitlines()[0] for t in requests.judge
    ]
    assert judged == generated
    for text in requests.judge:
        assert "attempt 1:" not in text and "Feedback on" not in text  # a judge sees no feedback


@pytest.mark.parametrize("name", SCENES)
def test_completed_subtasks_are_the_accepted_ones(
    scenes: dict[str, SceneRequests], name: str
) -> None:
    """Each request lists as completed exactly the subtasks the judge had accepted by then."""
    requests = scenes[name]
    verdicts = [
        (record["subtask"], attempt["verdict"])
        for record in requests.summary["subtasks"]
        for attempt in record["attempts"]
    ]
    accepted: list[str] = []
    for request in requests.requests:
        done = ", ".join(accepted) or "none"
        if request.purpose == "decomposer":
            heading = "Subtasks already completed (the judge accepted them), in order: "
            assert heading + done + "\n" in request.user
        elif request.purpose == "generator":
            assert f"Subtasks already completed: {done}\n" in request.user
        else:
            subtask, verdict = verdicts.pop(0)
            if verdict == "accepted":
                accepted.append(subtask)
    assert not verdicts  # one judge request per attempt


# --- each scene's own statements -------------------------------------------------------------


def test_an_exhausted_subtask_is_shown_as_not_done_with_its_last_feedback(
    scenes: dict[str, SceneRequests],
) -> None:
    requests = scenes["exhausted"]
    exhausted = (
        "- GRASP(banana): not done; the judge rejected all 4 attempts; its feedback on "
        f"attempt 4: {GRASP_FEEDBACK[3]}"
    )
    decomposer, generator = requests.decomposer, requests.generator
    assert len(decomposer) == 6 and len(generator) == 5
    # the retries: the feedback so far, each under GRASP(banana) and its attempt
    for retry in range(1, 4):
        lines = _feedback_lines(_section(decomposer[retry], *DECOMPOSER_FEEDBACK))
        expected = [("GRASP(banana)", k + 1, GRASP_FEEDBACK[k]) for k in range(retry)]
        assert lines == expected
        assert f"- GRASP(banana), attempt {retry}: {GRASP_FEEDBACK[retry - 1]}" in generator[retry]
    # after the exhaustion: not completed, not being retried, shown with its last feedback
    for text in (decomposer[4], generator[4], decomposer[5]):
        assert exhausted in text
        for feedback in GRASP_FEEDBACK[:3]:
            assert feedback not in text
    assert "in order: none\n" in decomposer[4] and "Subtask being retried: none" in decomposer[4]
    assert _current_subtask(generator[4]) == "PUSH(apple)"
    assert "Subtasks already completed: none\n" in generator[4]
    assert "restored):\nNo feedback yet." in generator[4]
    assert "in order: PUSH(apple)\n" in decomposer[5]
    assert requests.summary["exhausted"] == ["GRASP(banana)"]


def names_held(text: str, name: str) -> bool:
    """Whether the scene description says the gripper holds ``name``."""
    return re.search(rf"\bhold\w*\W+(?:\w+\W+){{0,3}}{re.escape(name)}\b", text) is not None


def test_the_held_object_is_named_after_the_grasp(scenes: dict[str, SceneRequests]) -> None:
    requests = scenes["held"]
    assert requests.summary["subtasks"][0]["status"] == "accepted"
    first_decomposer, second_decomposer = requests.decomposer[:2]
    first_generator, second_generator = requests.generator
    assert not names_held(first_decomposer, "apple") and not names_held(first_generator, "apple")
    assert names_held(second_decomposer, "apple") and names_held(second_generator, "apple")
    assert _current_subtask(second_generator) == "PLACE(apple) TO (bowl)"
    assert "Subtasks already completed: GRASP(apple)\n" in second_generator


def test_a_place_target_anchors_the_goal_at_the_target(scenes: dict[str, SceneRequests]) -> None:
    requests = scenes["place-target"]
    generator = requests.generator[0]
    assert _current_subtask(generator) == "PUSH(bottle) TO (orange)"
    assert (
        "the goal is anchored at the second object, orange; bottle is the object being moved"
        in generator
    )


def test_a_replaced_subtasks_feedback_stays_with_it(scenes: dict[str, SceneRequests]) -> None:
    """The retry's decomposer is told why PUSH failed, under PUSH; GRASP's generator request
    and the next decomposer request are not."""
    requests = scenes["place-target"]
    first, retry, after = requests.decomposer
    assert "Subtask being retried: none" in first
    assert f"- PUSH(bottle) TO (orange), attempt 1: {PUSH_FEEDBACK}\n" in retry
    assert _current_subtask(requests.generator[1]) == "GRASP(bottle)"
    for text in (requests.generator[1], after):
        assert PUSH_FEEDBACK not in text
    assert [s["status"] for s in requests.summary["subtasks"]] == ["replaced", "accepted"]


def test_an_articulated_object_is_in_every_request(scenes: dict[str, SceneRequests]) -> None:
    requests = scenes["articulated"]
    assert requests.decomposer and requests.generator and requests.judge
    for request in requests.requests:
        assert "capped bottle" in request.user


def test_a_dynamic_obstacle_is_seen_after_it_appears(scenes: dict[str, SceneRequests]) -> None:
    requests = scenes["dynamic"]
    before_grasp, before_lift, after_lift = requests.decomposer
    assert "- bottle:" not in before_grasp and "- bottle:" not in before_lift
    assert "in order: GRASP(banana), LIFT(banana)\n" in after_lift
    assert "- bottle:" in after_lift
    assert "- bottle:" in requests.judge[-1].split("Scene after the subtask:", 1)[1]
    assert requests.summary["scene_script"]


def test_earlier_prompt_sets_render_as_they_did(tmp_path: Path) -> None:
    """Prompt set 2 (issue 29) sends decomposer v2 and generator v1: the exhausted subtask
    in the decomposer's words of then, and the generator's feedback numbered, not labeled."""
    replies: list[str] = []
    for feedback in GRASP_FEEDBACK[:2]:
        replies += [_subtask("GRASP(banana)"), _hover(), _verdict(False, feedback)]
    replies += [_subtask("GRASP(banana)"), _hover(), _verdict(True), _subtask("done")]
    requests = scene_requests("banana-on-plate", replies, tmp_path, prompts=2)
    decomposer, generator = requests.decomposer, requests.generator
    assert f"on GRASP(banana):\n- {GRASP_FEEDBACK[0]}\n- {GRASP_FEEDBACK[1]}" in decomposer[2]
    assert f"restored):\n1. {GRASP_FEEDBACK[0]}\n2. {GRASP_FEEDBACK[1]}\n" in generator[2]
    assert "Subtasks exhausted" not in generator[2]
    assert requests.summary["prompts"] == 2


def test_decomposer_free_feedback_is_labeled_by_the_whole_task(tmp_path: Path) -> None:
    """D/F: one sequence for the whole task, rejected once; the retry's request labels the
    feedback as the whole task's first attempt."""
    hover = json.loads(_hover())
    step = {"label": "GRASP(banana)", "goal_object": "banana"} | {
        k: v for k, v in hover.items() if k != "reasoning"
    }
    sequence = json.dumps({"reasoning": "one motion", "steps": [step]})
    replies = [sequence, _verdict(False, GRASP_FEEDBACK[0]), sequence, _verdict(True)]
    requests = scene_requests("banana-on-plate", replies, tmp_path, decomposer_free=True)
    first, retry = requests.of("generator-sequence")
    assert (
        "at the whole task (each attempt was undone and the scene restored):\nNo feedback" in first
    )
    assert f"restored):\n- the whole task, attempt 1: {GRASP_FEEDBACK[0]}\n" in retry


def test_a_chains_earlier_subtasks_are_said_to_be_for_earlier_tasks(tmp_path: Path) -> None:
    """The second task of a chain: both the decomposer and the generator are told what the
    earlier task completed, as the earlier task's, apart from this task's."""
    task = get_task("banana-on-plate")
    earlier = History((parse_subtask("PUSH(apple)"),))
    with VLMServer() as server:
        server.script(
            *(
                Step(t)
                for t in (_subtask("GRASP(banana)"), _hover(), _verdict(True), _subtask("done"))
            )
        )
        model = f"openai-compatible:{server.url}/v1#test-vlm"
        policies = build_policies(PolicySpec.parse(model, model, f"vlm:{model}"))
        with SimRobot(task.scene(0)) as robot:
            run_agent(robot, task.instruction, policies, out=tmp_path, plots=False, history=earlier)
        policies.close()
    events = read_events(tmp_path / "transcript.jsonl")
    texts = [(e["purpose"], _user_text(e["request"])) for e in events if e["event"] == "request"]
    said = "(before this task, for earlier tasks in this scene: PUSH(apple))"
    decomposer = [t for p, t in texts if p == "decomposer"]
    (generator,) = [t for p, t in texts if p == "generator"]
    assert f"in order: none {said}\n" in decomposer[0]
    assert f"in order: GRASP(banana) {said}\n" in decomposer[1]
    assert f"Subtasks already completed: none {said}\n" in generator


def test_judge_free_completed_subtasks_are_not_said_to_be_accepted(tmp_path: Path) -> None:
    replies = [_subtask("GRASP(banana)"), _hover(), _subtask("done")]
    requests = scene_requests("banana-on-plate", replies, tmp_path, judged=False)
    after = requests.decomposer[1]
    assert "Subtasks already completed (no judge checked them), in order: GRASP(banana)\n" in after
    assert "the judge accepted" not in after and not requests.judge


def test_scenes_are_real_runs(scenes: dict[str, SceneRequests]) -> None:
    """Each scene ran in MuJoCo with the prompt set of today, judged by the scripted model."""
    for requests in scenes.values():
        assert requests.summary["prompts"] == 3
        assert requests.summary["detector"]
        assert all(a["executed"] for s in requests.summary["subtasks"] for a in s["attempts"])


# --- what the other parts of issue 22 put in the requests -----------------------------------


def test_a_held_object_has_one_held_line_in_every_request_after_the_grasp(
    scenes: dict[str, SceneRequests],
) -> None:
    """Once the apple is held, each decomposer and generator request describes it once, with
    its geometry under the hand, and never says the gripper holds nothing."""
    requests = scenes["held"]
    after_grasp = (requests.decomposer[1], requests.generator[1])
    for text in after_grasp:
        assert text.count("Held apple: its bottom is ") == 1
        assert "holding nothing" not in text
    assert "Held apple" not in requests.decomposer[0]


def test_the_generator_is_told_the_robots_geometry(scenes: dict[str, SceneRequests]) -> None:
    """s_G quotes the hand, the fingers, the trailing links, the no-touch rule and the drawing
    contact, from the simulated Panda's description."""
    system = next(r.system for r in scenes["held"].requests if r.purpose == "generator")
    for statement in (
        "The hand's body is a box",
        "Each finger is 1.2 cm thick",
        "link 6:",
        "Every other object and obstacle must stay untouched",
        "A drawing contact",
        "commanded* closure",
    ):
        assert statement in system, statement


def test_the_decomposer_may_name_the_table_and_its_places(
    scenes: dict[str, SceneRequests],
) -> None:
    system = next(r.system for r in scenes["held"].requests if r.purpose == "decomposer")
    for name in ('"table" (its center)', '"table far-left corner"', "DRAW(table)"):
        assert name in system, name


def test_an_articulated_objects_moving_part_is_described(
    scenes: dict[str, SceneRequests],
) -> None:
    """The cap's rise is in every request, and what the camera cannot see is said, not guessed."""
    for request in scenes["articulated"].requests:
        if request.purpose == "judge":
            continue
        assert "capped bottle (cap): its top has risen 0.000 m" in request.user
        assert "how far the cap has turned is not visible to the camera" in request.user
