"""An evaluation folder keeps its settings: a rerun with others is refused before anything runs."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from langmp.errors import InvalidInputError
from langmp.eval.harness import check_settings


def test_a_folder_is_resumed_only_with_its_own_settings(tmp_path: Path) -> None:
    out = tmp_path / "eval"
    check_settings(out, {"model": None, "video_fps": 12.0})
    assert json.loads((out / "eval.json").read_text("utf-8")) == {"model": None, "video_fps": 12.0}
    check_settings(out, {"model": None, "video_fps": 12.0})
    with pytest.raises(InvalidInputError, match=r"model None \(now 'openai:gpt-5'\)"):
        check_settings(out, {"model": "openai:gpt-5", "video_fps": 12.0})
    assert json.loads((out / "eval.json").read_text("utf-8"))["model"] is None
