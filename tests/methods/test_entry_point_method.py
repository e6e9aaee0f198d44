"""A new method with a loop of its own needs no change inside langmp: a package that lists it
under the ``langmp.methods`` entry point runs in ``langmp eval`` and ``langmp run --method``."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _install_plugin(site: Path) -> None:
    """What ``pip install`` of a one-module package leaves: the module and its dist-info."""
    shutil.copy(HERE / "plugin_method.py", site / "plugin_method.py")
    info = site / "look_once-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: look-once\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[langmp.methods]\nlook-once = plugin_method:method\n")


def _langmp(site: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), *sys.path])}
    return subprocess.run(
        [sys.executable, "-m", "langmp.cli.main", *args],
        cwd=cwd, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip


def test_an_entry_point_method_runs_its_own_loop(tmp_path: Path) -> None:
    site = tmp_path / "site"
    site.mkdir()
    _install_plugin(site)
    out = tmp_path / "eval"
    done = _langmp(
        site, "eval", "--methods", "look-once,rule-based", "--tasks", "banana-on-plate",
        "--trials", "1", "--no-video", "--no-progress", "--out", str(out), cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    records = {
        r["method"]: r for r in map(json.loads, (out / "results.jsonl").read_text().splitlines())
    }
    assert set(records) == {"look-once", "rule-based"}
    assert records["look-once"]["success"] is False and records["rule-based"]["success"] is True
    run = out / records["look-once"]["run_folder"]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["ablation"] == "look-once" and summary["decomposer"] == "none"
    events = [json.loads(line) for line in (run / "transcript.jsonl").read_text().splitlines()]
    looked = [e for e in events if e.get("event") == "look-once.looked"]
    assert looked and looked[0]["task"] == "put the banana on the plate"
    assert json.loads((run / "spec.json").read_text())["method"] == "look-once"
    assert "look once" in (out / "table.md").read_text()

    single = _langmp(
        site, "run", "--task", "banana-on-plate", "--method", "look-once", "--no-video",
        "--out", str(tmp_path / "single"), cwd=tmp_path,
    )  # fmt: skip
    assert single.returncode == 1, single.stdout + single.stderr
    assert "task failed" in single.stdout
