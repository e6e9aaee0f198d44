"""The task suite, the methods registry and Table I's layout, on crafted records."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest
from eval_records import RuleBasedJudged, episode_record

from langmp.config.options import MethodOptions
from langmp.errors import InvalidInputError, UnknownNameError
from langmp.eval.episode import EpisodeJob
from langmp.eval.harness import EvalSpec
from langmp.eval.tables import Provenance, Table, write_tables
from langmp.methods.registry import (
    get_method,
    parse_methods,
)
from langmp.tasks.suite import Tag, get_task, select_tasks, tasks
from langmp.tasks.table_one import ROWS

PAPER_TICKS = (
    "P", "P", "P", "P", "P", "P", "OP", "P", "SP", "", "O", "", "S", "", "O", "", "", "S", "P",
    "OP", "P", "P", "P", "S", "P", "P", "P", "P", "S", "S", "S",
)  # fmt: skip
"""Table I's ticks per row: S semantic understanding, O obstacle awareness, P spatial reasoning."""


def test_the_suite_holds_table_one_in_the_papers_order() -> None:
    assert [t.paper_row for t in tasks()] == list(ROWS)
    letters = {Tag.SEMANTIC: "S", Tag.OBSTACLE: "O", Tag.SPATIAL: "P"}
    ticks = ["".join(letters[t] for t in Tag if t in task.tags) for task in tasks()]
    assert ticks == list(PAPER_TICKS)
    assert len({t.name for t in tasks()}) == len(ROWS) == 31
    for task in tasks():
        assert task.instruction == task.paper_row.removesuffix(" (obstacles included)")
        assert (Tag.OBSTACLE in task.tags) == task.paper_row.endswith("(obstacles included)")
        assert task.checker_line
    banana = get_task("banana-plate-obstacle")
    assert banana.tags == {Tag.OBSTACLE, Tag.SPATIAL}
    assert banana.scene(3) == banana.scene(3) != banana.scene(4)
    scene = banana.scene(3)
    assert banana.make_checker(scene) is not banana.make_checker(scene)


def test_every_task_draws_a_different_scene_per_seed_with_its_objects_in_it() -> None:
    for task in tasks():
        scenes = [task.scene(seed) for seed in range(5)]
        assert len({s for s in scenes}) == 5, task.name
        for scene in scenes:
            names = {o.name for o in scene.objects}
            assert set(task.objects(scene)) <= names, task.name


@pytest.mark.parametrize(
    ("selection", "names"),
    [
        ("obstacle", [t.name for t in tasks() if Tag.OBSTACLE in t.tags]),
        ("obstacle awareness", [t.name for t in tasks() if Tag.OBSTACLE in t.tags]),
        ("semantic", [t.name for t in tasks() if Tag.SEMANTIC in t.tags]),
        ("wipe-plate, banana-on-plate,wipe-plate", ["wipe-plate", "banana-on-plate"]),
    ],
)
def test_task_selection(selection: str, names: list[str]) -> None:
    assert [t.name for t in select_tasks(selection)] == names
    assert select_tasks("all") == tasks()


def test_an_unknown_task_names_the_known_ones() -> None:
    with pytest.raises(UnknownNameError, match=r"'banana-on-plat'.*banana-on-plate"):
        select_tasks("banana-on-plat,wipe-plate")


def test_methods_and_what_they_need() -> None:
    assert [m.name for m in parse_methods("lmp,lmp-jf,lmp-df,lmp-jf-df,rule-based")] == [
        "lmp",
        "lmp-jf",
        "lmp-df",
        "lmp-jf-df",
        "rule-based",
    ]
    with pytest.raises(InvalidInputError, match="needs a model"):
        get_method("lmp-jf").spec(MethodOptions.parse())
    with pytest.raises(InvalidInputError, match="lmp-jf"):
        get_method("lmp").spec(MethodOptions.parse("openai:gpt-5"))
    spec = get_method("lmp-df").spec(MethodOptions.parse("openai:gpt-5", "vlm:openai:gpt-5"))
    assert spec.decomposer is None and spec.generator.model == "openai:gpt-5"
    assert spec.judge.model == "openai:gpt-5" and spec.ablation == "D/F"
    jf = get_method("lmp-jf").spec(MethodOptions.parse("openai:gpt-5", "vlm:openai:gpt-5"))
    assert not jf.judge.enabled and jf.decomposer is not None
    with pytest.raises(UnknownNameError, match="rule-based"):
        parse_methods("lmp,octo")


def test_manual_models_get_one_request_folder_per_episode(tmp_path: Path) -> None:
    method = get_method("lmp")
    options = MethodOptions.parse("manual:/answers", "human:/judging")
    folders = set()
    for task in ("banana-on-plate", "wipe-plate"):
        for seed in (0, 1):
            job = EpisodeJob(task, method, seed, options, tmp_path)
            o = job.options.for_episode(job.folder)
            assert o.model == f"manual:/answers/{job.folder}"
            assert o.judge.flag() == f"human:/judging/{job.folder}"
            folders.add(o.model)
    assert len(folders) == 4
    with pytest.raises(InvalidInputError, match="console"):
        EvalSpec(
            tasks(), (method,), MethodOptions.parse("manual:-", "human"), 1, tmp_path, workers=2
        )


def test_the_simulator_judge_serves_the_judged_methods_only() -> None:
    options = MethodOptions.parse("openai:gpt-5", "sim")
    assert get_method("lmp").spec(options).judge.kind == "sim"
    assert get_method("lmp-df").spec(options).judge.kind == "sim"
    assert not get_method("lmp-jf").spec(options).judge.enabled
    assert not get_method("rule-based").spec(options).judge.enabled


def test_table_one_layout_and_numbers_agree_across_files(tmp_path: Path) -> None:
    lmp = RuleBasedJudged("lmp-test", "LMP", "", True, True)
    planner = get_method("rule-based")
    records = (
        episode_record("banana-on-plate", "lmp-test", 0, True, 0),
        episode_record("banana-on-plate", "lmp-test", 1, False, 2),
        episode_record("banana-plate-obstacle", "lmp-test", 0, True, 1),
        episode_record("banana-plate-obstacle", "lmp-test", 1, True, 0),
        episode_record("banana-on-plate", "rule-based", 0, True, 0),
        episode_record("banana-on-plate", "rule-based", 1, True, 0),
        episode_record("banana-plate-obstacle", "rule-based", 0, False, 0),
        episode_record("banana-plate-obstacle", "rule-based", 1, False, 0),
    )
    provenance = Provenance(
        ("lmp-test", "rule-based"), "m", "vlm:m", 2, "0..1", "abc123", True, "1 (v1)", "today"
    )
    chosen = (get_task("banana-on-plate"), get_task("banana-plate-obstacle"))
    table = Table(chosen, (lmp, planner), records, provenance)
    write_tables(table, tmp_path)
    markdown = (tmp_path / "table.md").read_text()
    rows = [line for line in markdown.splitlines() if line.startswith("| ")]
    assert rows[0].split(" | ")[-2:] == ["LMP", "rule-based |"]
    assert rows[1] == "| banana-on-plate |  |  | ✓ | 50 (1.0) | 100 (-) |"
    assert rows[2] == "| banana-plate-obstacle |  | ✓ | ✓ | 100 (0.5) | 0 (-) |"
    assert rows[3] == "| **overall** |  |  |  | 75 (0.8) | 50 (-) |"
    assert rows[4].startswith("| **obstacle awareness (1 tasks)** |") and "100 (0.5)" in rows[4]
    assert "git abc123 (dirty" in markdown and "prompts: set 1 (v1)" in markdown
    assert "seeds 0..1" in markdown and "judge: vlm:m" in markdown
    summary = json.loads((tmp_path / "summary.json").read_text())
    overall = next(r for r in summary["table"] if r["row"] == "overall")
    assert overall["methods"]["lmp-test"]["success_rate_pct"] == 75.0
    assert summary["failure_modes"]["rule-based"]["perception"] == 2
    assert summary["failure_assignments"][0]["reason"] == "the banana was not seen"
    lines = (tmp_path / "table.csv").read_text().splitlines()
    assert lines[0].startswith("# methods:")
    rows_csv = list(csv.DictReader(io.StringIO("\n".join(x for x in lines if x[0] != "#"))))
    row = next(r for r in rows_csv if r["row"] == "overall" and r["method"] == "rule-based")
    assert (row["episodes"], row["successes"], row["success_rate_pct"]) == ("4", "2", "50.0")
