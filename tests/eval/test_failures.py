"""Each failure-mode rule on a crafted episode record, and the order in which they apply."""

from __future__ import annotations

import dataclasses

from langmp.eval.failures import RULES, FailureMode, assign_failure
from langmp.run.evidence import AttemptEvidence, EpisodeEvidence

TRUE = {"banana": (0.57, 0.20), "plate": (0.54, -0.18), "bottle": (0.55, 0.02)}


def _episode(**changes: object) -> EpisodeEvidence:
    """A banana-on-plate episode whose records are all fine, and whose check failed."""
    base = EpisodeEvidence(
        task_objects=("banana", "plate"),
        scene_objects=("banana", "bottle", "plate"),
        labels={"banana": "banana", "bottle": "bottle", "plate": "plate"},
        true_xy_m=TRUE,
        seen_xy_m=dict(TRUE),
        subtasks=("GRASP(banana)", "PLACE(banana) TO (plate)"),
        attempts=(
            AttemptEvidence("GRASP(banana)", "banana", (0.571, 0.199), (("banana", "panda_hand"),)),
            AttemptEvidence("PLACE(banana) TO (plate)", "plate", (0.54, -0.17), ()),
        ),
        finished=True,
        success=False,
        check="banana is 0.120 m from the plate's center (needs <= 0.090)",
    )
    return dataclasses.replace(base, **changes)  # type: ignore[arg-type]


def _mode(evidence: EpisodeEvidence) -> tuple[FailureMode, str]:
    assignment = assign_failure(evidence)
    assert assignment is not None
    return assignment.mode, assignment.rule


def test_a_success_has_no_failure_mode() -> None:
    assert assign_failure(_episode(success=True)) is None


def test_perception_an_object_seen_far_from_its_true_position() -> None:
    seen = dict(TRUE, banana=(0.57, 0.26))
    mode, rule = _mode(_episode(seen_xy_m=seen))
    assert (mode, rule) == (FailureMode.PERCEPTION, "perception")
    assignment = assign_failure(_episode(seen_xy_m=seen))
    assert assignment is not None and "0.060 m" in assignment.reason


def test_perception_a_task_object_not_detected() -> None:
    seen = {"plate": TRUE["plate"], "bottle": TRUE["bottle"]}
    assert _mode(_episode(seen_xy_m=seen))[0] is FailureMode.PERCEPTION


def test_perception_small_errors_are_not_blamed() -> None:
    seen = dict(TRUE, banana=(0.58, 0.21))  # 1.4 cm off
    assert _mode(_episode(seen_xy_m=seen))[0] is not FailureMode.PERCEPTION


def test_task_planning_a_subtask_on_the_wrong_object() -> None:
    subtasks = ("GRASP(bottle)", "PLACE(bottle) TO (plate)")
    mode, rule = _mode(_episode(subtasks=subtasks))
    assert (mode, rule) == (FailureMode.TASK_PLANNING, "wrong-object-subtask")


def test_task_planning_done_before_every_task_object_had_a_subtask() -> None:
    assert _mode(_episode(subtasks=("GRASP(banana)",)))[0] is FailureMode.TASK_PLANNING


def test_task_planning_reads_labels_as_well_as_names() -> None:
    labels = {"banana": "fruit", "bottle": "bottle", "plate": "plate"}
    subtasks = ("GRASP(fruit)", "PLACE(fruit) TO (plate)")
    assert _mode(_episode(labels=labels, subtasks=subtasks))[1] != "wrong-object-subtask"


def test_collision_the_arm_touched_an_obstacle() -> None:
    attempts = (
        AttemptEvidence("GRASP(banana)", "banana", (0.571, 0.199)),
        AttemptEvidence(
            "PLACE(banana) TO (plate)", "plate", (0.54, -0.17), (("bottle", "panda_link7"),)
        ),
    )
    mode, rule = _mode(_episode(attempts=attempts))
    assert (mode, rule) == (FailureMode.EXECUTION, "collision")


def test_collision_the_checker_saw_a_touch() -> None:
    evidence = _episode(check_metrics={"bottle_touches": 2.0})
    assert _mode(evidence) == (FailureMode.EXECUTION, "collision")


def test_an_obstacle_resting_on_the_table_is_no_collision() -> None:
    attempts = (AttemptEvidence("GRASP(banana)", "banana", (0.571, 0.199), (("bottle", "table"),)),)
    assert _mode(_episode(attempts=attempts))[1] != "collision"


def test_dmp_generation_a_motion_that_misses_its_target() -> None:
    attempts = (
        AttemptEvidence("GRASP(banana)", "banana", (0.571, 0.199)),
        AttemptEvidence("PLACE(banana) TO (plate)", "plate", (0.54, -0.05)),
    )
    mode, rule = _mode(_episode(attempts=attempts))
    assert (mode, rule) == (FailureMode.DMP_GENERATION, "missed-target")


def test_dmp_generation_every_motion_refused_as_unsafe() -> None:
    attempts = (AttemptEvidence("GRASP(banana)", "banana", None, (), unsafe=True),)
    evidence = _episode(attempts=attempts, finished=False, error="unsafe")
    assert _mode(evidence) == (FailureMode.DMP_GENERATION, "missed-target")


def test_execution_the_motions_reached_their_targets_but_the_check_failed() -> None:
    assert _mode(_episode()) == (FailureMode.EXECUTION, "execution")


def test_other_a_provider_error() -> None:
    evidence = _episode(
        finished=False, error="openai: 503 after 4 attempts", attempts=(), subtasks=()
    )
    assert _mode(evidence) == (FailureMode.OTHER, "other")


def test_rules_apply_in_order_perception_first() -> None:
    """Bad perception explains what follows it: a wrong subtask and a miss are its symptoms."""
    evidence = _episode(
        seen_xy_m=dict(TRUE, plate=(0.54, -0.05)),
        attempts=(AttemptEvidence("PLACE(banana) TO (plate)", "plate", (0.54, -0.05)),),
    )
    assert _mode(evidence)[0] is FailureMode.PERCEPTION
    assert RULES[0].name == "perception" and RULES[-1].mode is FailureMode.OTHER


def test_evidence_round_trips_through_json() -> None:
    evidence = _episode(check_metrics={"offset_m": 0.12})
    assert EpisodeEvidence.from_json(evidence.to_json()) == evidence


def test_a_run_stopped_by_a_bound_names_the_bound() -> None:
    """Its motions may have missed too, but it did not end by itself: the bound says why."""
    evidence = _episode(
        finished=False,
        stopped_by="max_exhaustions_per_subtask",
        error="stopped: GRASP(banana) was exhausted 2 times",
        attempts=(AttemptEvidence("GRASP(banana)", "banana", (0.40, 0.40)),),
    )
    assignment = assign_failure(evidence)
    assert assignment is not None
    assert (assignment.mode, assignment.rule) == (FailureMode.OTHER, "bound")
    assert "max_exhaustions_per_subtask" in assignment.reason
    assert EpisodeEvidence.from_json(evidence.to_json()) == evidence
    old = {k: v for k, v in evidence.to_json().items() if k != "stopped_by"}
    assert EpisodeEvidence.from_json(old).stopped_by is None  # results.jsonl from before
