"""Model strings, keys, extras, and the manual provider with a person played by the test."""

from __future__ import annotations

import io
import json
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from model_cases import GOOD, Grasp

from langmp.errors import (
    InvalidInputError,
    MissingAPIKeyError,
    MissingExtraError,
    ProviderTimeoutError,
    UnknownNameError,
)
from langmp.models import ImagePart, ModelRequest, load_model, parse_model_string
from langmp.models.images import decode_image

NO_KEYS: dict[str, str] = {}


def test_parse_model_strings() -> None:
    assert parse_model_string("openai:gpt-5.2").model == "gpt-5.2"
    spec = parse_model_string("openai-compatible:http://localhost:8000/v1#qwen2.5-vl-7b")
    assert (spec.provider, spec.base_url, spec.model) == (
        "openai-compatible",
        "http://localhost:8000/v1",
        "qwen2.5-vl-7b",
    )
    assert parse_model_string("gemini:gemini-robotics-er-1.5-preview").provider == "gemini"
    assert parse_model_string("replay:runs/a/transcript.jsonl").model == "runs/a/transcript.jsonl"


def test_unknown_provider_lists_the_known_ones() -> None:
    with pytest.raises(UnknownNameError) as caught:
        load_model("mistral:pixtral", env=NO_KEYS)
    message = str(caught.value)
    assert "'mistral'" in message
    for name in ("openai", "openai-compatible", "gemini", "anthropic", "replay", "manual"):
        assert name in message


@pytest.mark.parametrize(
    "text", ["gpt-5.2", "openai:", "openai-compatible:http://localhost:8000/v1"]
)
def test_malformed_model_strings(text: str) -> None:
    with pytest.raises(InvalidInputError, match="openai-compatible:http://localhost:8000/v1#"):
        load_model(text, env=NO_KEYS)


@pytest.mark.parametrize(
    ("model", "variables"),
    [
        ("openai:gpt-5.2", "OPENAI_API_KEY"),
        ("gemini:gemini-robotics-er-1.5-preview", "GEMINI_API_KEY or GOOGLE_API_KEY"),
        ("anthropic:claude-sonnet-4-5", "ANTHROPIC_API_KEY"),
    ],
)
def test_missing_key_fails_at_construction(model: str, variables: str) -> None:
    with pytest.raises(MissingAPIKeyError, match=variables):
        load_model(model, env={"UNRELATED": "x", "OPENAI_API_KEY": ""})


def test_keys_come_from_the_environment() -> None:
    model = load_model("gemini:gemini-2.5-flash", env={"GOOGLE_API_KEY": "g-key"})
    assert model.name == "gemini:gemini-2.5-flash"
    compatible = load_model("openai-compatible:http://127.0.0.1:9/v1#m", env=NO_KEYS)
    assert compatible.backend._api_key == "EMPTY"  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    ("model", "sdk", "module", "extra"),
    [
        ("openai:gpt-5.2", "openai", "langmp.models.openai_compatible", "langmp[openai]"),
        ("gemini:gemini-2.5-pro", "google.genai", "langmp.models.gemini", "langmp[gemini]"),
        ("anthropic:claude-x", "anthropic", "langmp.models.anthropic", "langmp[anthropic]"),
    ],
)
def test_missing_sdk_names_the_extra(
    model: str, sdk: str, module: str, extra: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, sdk, None)  # makes `import sdk` fail like an absent package
    monkeypatch.delitem(sys.modules, module, raising=False)
    keys = {"OPENAI_API_KEY": "k", "GEMINI_API_KEY": "k", "ANTHROPIC_API_KEY": "k"}
    with pytest.raises(MissingExtraError, match=rf"pip install '{extra}'".replace("[", r"\[")):
        load_model(model, env=keys)


def grasp_request() -> ModelRequest[Grasp]:
    pixels = np.full((8, 12, 3), 200, dtype=np.uint8)
    pixels[2:5, 3:7] = (255, 0, 0)
    return ModelRequest(
        system="You judge grasps.",
        user=("Where is the red cube?", ImagePart(pixels, label="front")),
        output_schema=Grasp,
        purpose="judge",
    )


def answer_when_asked(folder: Path, replies: list[str], timeout_s: float = 5.0) -> threading.Thread:
    """A person: waits for each request folder and writes the next reply file into it."""

    def act() -> None:
        deadline = time.monotonic() + timeout_s
        for number, reply in enumerate(replies, start=1):
            while time.monotonic() < deadline:
                found = sorted(folder.glob(f"{number:04d}-*/request.md"))
                if found:
                    (found[0].parent / "reply.json").write_text(reply)
                    break
                time.sleep(0.01)

    thread = threading.Thread(target=act, daemon=True)
    thread.start()
    return thread


def test_manual_provider_folder_mode(tmp_path: Path) -> None:
    folder = tmp_path / "manual"
    bad = '{"object_name": "red_cube"}'
    person = answer_when_asked(folder, [bad, GOOD])
    model = load_model(f"manual:{folder}", poll_interval_s=0.02, timeout_s=5.0)
    reply = model.complete(grasp_request())
    person.join(timeout=5)
    assert reply.value.object_name == "red_cube"
    assert reply.corrections == 1
    first, second = sorted(p for p in folder.iterdir() if p.is_dir())
    request_md = (first / "request.md").read_text()
    assert "You judge grasps." in request_md
    assert "![image_0.png](image_0.png)" in request_md
    assert json.loads((first / "schema.json").read_text())["title"] == "Grasp"
    image = decode_image((first / "image_0.png").read_bytes())
    assert tuple(image[3, 4]) == (255, 0, 0)
    assert "height_m: Field required" in (second / "request.md").read_text()


def test_manual_provider_times_out(tmp_path: Path) -> None:
    model = load_model(f"manual:{tmp_path / 'm'}", poll_interval_s=0.02, timeout_s=0.2)
    started = time.monotonic()
    with pytest.raises(ProviderTimeoutError, match=r"reply\.json"):
        model.complete(grasp_request())
    assert time.monotonic() - started < 1.0


def test_manual_provider_console_mode(tmp_path: Path) -> None:
    typed = io.StringIO(f"{GOOD}\n.\n")
    shown = io.StringIO()
    model = load_model(
        "manual:-", input_stream=typed, output_stream=shown, image_dir=tmp_path / "console"
    )
    reply = model.complete(grasp_request())
    assert reply.value.height_m == pytest.approx(0.12)
    assert "Where is the red cube?" in shown.getvalue()
    assert (tmp_path / "console" / "0001" / "image_0.png").is_file()
