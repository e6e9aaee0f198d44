"""Tool calling in each provider's native wire format, against the local server: the call goes
out as the provider declares tools, the result comes back as the provider expects it, the
transcript holds both, a replay repeats them, and the manual provider lets a person call."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from model_cases import GOOD, PROVIDER_KINDS, Grasp, make_model
from vlm_servers import THOUGHT_SIGNATURE, Received, Step, VLMServer

from langmp.errors import InvalidInputError, ReplyValidationError
from langmp.models import ModelRequest, RetryPolicy, Tool, ToolSpec, Transcript, load_model
from langmp.models.transcript import read_events

MEASURE = ToolSpec(
    name="measure",
    description="The height of an object above the table, in meters.",
    parameters={
        "type": "object",
        "properties": {"object_name": {"type": "string"}},
        "required": ["object_name"],
    },
)


class Measure:
    """A tool that remembers its calls; an unknown object is the model's mistake to fix."""

    def __init__(self) -> None:
        self.calls: list[dict[str, Any]] = []

    def __call__(self, arguments: dict[str, Any]) -> str:
        self.calls.append(arguments)
        if arguments.get("object_name") != "red_cube":
            raise InvalidInputError(f"no object {arguments.get('object_name')!r}; try red_cube")
        return "red_cube: top at 0.048 m"


def grasp_request(tool: Measure, max_tool_calls: int = 3) -> ModelRequest[Grasp]:
    return ModelRequest(
        system="You set grasp parameters.",
        user=("Grasp the red cube.",),
        output_schema=Grasp,
        purpose="generator",
        tools=(Tool(MEASURE, tool),),
        max_tool_calls=max_tool_calls,
    )


def declared_tools(kind: str, body: dict[str, Any]) -> list[str]:
    """The tool names each wire format declares (the answer tool of Anthropic included)."""
    if kind == "openai":
        return [t["function"]["name"] for t in body["tools"]]
    if kind == "gemini":
        return [d["name"] for t in body["tools"] for d in t["functionDeclarations"]]
    return [t["name"] for t in body["tools"]]


def results_sent(kind: str, received: Received) -> list[tuple[str, str]]:
    """(call id or name, result text) of every tool result in a request, in the native format."""
    body = received.body
    if kind == "openai":
        return [(m["tool_call_id"], m["content"]) for m in body["messages"] if m["role"] == "tool"]
    if kind == "gemini":
        return [
            (p["functionResponse"]["name"], json.dumps(p["functionResponse"]["response"]))
            for c in body["contents"]
            for p in c["parts"]
            if "functionResponse" in p
        ]
    return [
        (b["tool_use_id"], b["content"])
        for m in body["messages"]
        if isinstance(m["content"], list)
        for b in m["content"]
        if b.get("type") == "tool_result"
    ]


def calls_echoed(kind: str, received: Received) -> list[dict[str, Any]]:
    """The model's earlier calls as the request repeats them on the assistant turn."""
    body = received.body
    if kind == "openai":
        return [c for m in body["messages"] for c in m.get("tool_calls") or []]
    if kind == "gemini":
        return [p for c in body["contents"] for p in c["parts"] if "functionCall" in p]
    return [
        b
        for m in body["messages"]
        if isinstance(m["content"], list)
        for b in m["content"]
        if b.get("type") == "tool_use"
    ]


@pytest.mark.parametrize("kind", PROVIDER_KINDS)
def test_a_tool_call_then_the_answer(
    kind: str, server: VLMServer, fast_retry: RetryPolicy, transcript_path: Path
) -> None:
    server.script(Step(tool_calls=(("measure", {"object_name": "red_cube"}),)), Step(text=GOOD))
    tool = Measure()
    transcript = Transcript(transcript_path)
    with transcript, make_model(kind, server, retry=fast_retry, transcript=transcript) as model:
        reply = model.complete(grasp_request(tool))
    assert reply.value.object_name == "red_cube"
    assert (reply.tool_calls, reply.corrections, reply.attempts) == (1, 0, 2)
    assert tool.calls == [{"object_name": "red_cube"}]
    first, second = server.received
    assert "measure" in declared_tools(kind, first.body)
    (result,) = results_sent(kind, second)
    assert "top at 0.048 m" in result[1]
    assert result[0] == {"openai": "call_0", "gemini": "measure", "anthropic": "toolu_0"}[kind]
    (echo,) = calls_echoed(kind, second)
    if kind == "gemini":
        assert echo["thoughtSignature"] == THOUGHT_SIGNATURE, "Gemini 3 needs it back"
    events = list(read_events(transcript_path))
    assert [e["event"] for e in events] == [
        "request", "response", "tool_call", "request", "response", "reply",
    ]  # fmt: skip
    assert events[1]["tool_calls"][0]["name"] == "measure"
    assert json.loads(events[2]["arguments"]) == {"object_name": "red_cube"}
    assert events[2]["result"] == "red_cube: top at 0.048 m"
    assert events[3]["request"]["messages"][2]["tool_results"][0]["content"].endswith("0.048 m")
    assert events[5]["tool_calls"] == 1

    replay = load_model(f"replay:{transcript_path}")
    again = Measure()
    assert replay.complete(grasp_request(again)).value == reply.value
    assert again.calls == tool.calls, "the replay runs the tool again and matches its result"


@pytest.mark.parametrize("kind", PROVIDER_KINDS)
def test_a_wrong_call_comes_back_as_an_error(
    kind: str, server: VLMServer, fast_retry: RetryPolicy
) -> None:
    server.script(Step(tool_calls=(("measure", {"object_name": "box"}),)), Step(text=GOOD))
    with make_model(kind, server, retry=fast_retry) as model:
        reply = model.complete(grasp_request(Measure()))
    assert reply.corrections == 0, "a tool's own error is an answer, not a correction"
    (result,) = results_sent(kind, server.received[1])
    assert "no object 'box'; try red_cube" in result[1]
    if kind == "anthropic":
        block = server.received[1].body["messages"][-1]["content"][0]
        assert block["is_error"] is True
    if kind == "gemini":
        assert "error" in json.loads(result[1])


@pytest.mark.parametrize("kind", PROVIDER_KINDS)
def test_calls_past_the_budget_are_refused(
    kind: str, server: VLMServer, fast_retry: RetryPolicy
) -> None:
    call = Step(tool_calls=(("measure", {"object_name": "red_cube"}),))
    server.script(call, call, Step(text=GOOD))
    tool = Measure()
    with make_model(kind, server, retry=fast_retry) as model:
        reply = model.complete(grasp_request(tool, max_tool_calls=1))
    assert len(tool.calls) == 1
    assert (reply.tool_calls, reply.corrections) == (2, 1)
    assert "allowed are used up" in reply.rejected[0]
    (_, refused) = results_sent(kind, server.received[2])[-1]
    assert "answer now" in refused


def test_a_model_that_only_calls_runs_out_of_corrections(
    server: VLMServer, fast_retry: RetryPolicy
) -> None:
    call = Step(tool_calls=(("measure", {"object_name": "red_cube"}),))
    server.script(call, call, call)
    model = make_model("openai", server, retry=fast_retry, max_corrections=1)
    with model, pytest.raises(ReplyValidationError, match=r"measure\("):
        model.complete(grasp_request(Measure(), max_tool_calls=1))
    assert len(server.received) == 3


def test_a_request_needs_a_budget_for_its_tools() -> None:
    with pytest.raises(InvalidInputError, match="max_tool_calls=0"):
        ModelRequest("s", ("u",), Grasp, tools=(Tool(MEASURE, Measure()),))


def test_manual_provider_shows_the_tool_and_takes_a_call(tmp_path: Path) -> None:
    folder = tmp_path / "manual"
    model = load_model(f"manual:{folder}", poll_interval_s=0.02, timeout_s=5.0)
    tool = Measure()
    seen: list[str] = []

    def person() -> None:
        for reply in (
            {"tool_calls": [{"name": "measure", "arguments": {"object_name": "red_cube"}}]},
            json.loads(GOOD),
        ):
            while len(seen) == len(list(folder.glob("*/request.md"))):
                time.sleep(0.01)
            newest = sorted(folder.glob("*/request.md"))[-1]
            seen.append(newest.read_text())
            (newest.parent / "reply.json").write_text(json.dumps(reply))

    thread = threading.Thread(target=person)
    thread.start()
    reply = model.complete(grasp_request(tool))
    thread.join()
    assert reply.value.object_name == "red_cube"
    assert tool.calls == [{"object_name": "red_cube"}]
    assert "## measure" in seen[0] and '{"tool_calls": [' in seen[0]
    assert "Tool result of measure" in seen[1] and "top at 0.048 m" in seen[1]
